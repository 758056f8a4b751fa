"""Physical invariants over random valid parameters and excitations."""

import numpy as np
from hypothesis import HealthCheck, example, given, settings, strategies as st

from mrdamper.blocks.dynamics import hysteresis_bound
from mrdamper.engine.runs import MODELS
from mrdamper.engine.simulation import Scenario, simulate
from mrdamper.constants.thesis import BOUC_WEN, MODIFIED_BOUC_WEN
from mrdamper.constants.validation import validate_params

# derandomized: the same 25 examples every run, so that the suite's time
# does not depend on which random parameter set a run draws (one drew a
# parameter set that took minutes)
SETTINGS = settings(max_examples=25, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


@st.composite
def hysteresis_params(draw):
    gamma = draw(st.floats(10.0, 500.0))
    return {
        "gamma": gamma,
        "beta": draw(st.floats(-0.9 * gamma, 3.0 * gamma)),
        "A": draw(st.floats(100.0, 5000.0)),
        "n": draw(st.sampled_from([1.0, 1.5, 2.0, 3.0])),
        "eta": draw(st.floats(5.0, 300.0)),
    }


@st.composite
def bouc_wen_params(draw):
    p = dict(BOUC_WEN)
    p.update(draw(hysteresis_params()))
    # a damper with some hysteretic and viscous force at 0 A (a zero force
    # dissipates nothing, and a test of "> 0" would be vacuous there)
    for name in ("alpha_a", "c0a"):
        p[name] = draw(st.floats(1.0, 300.0))
    for name in ("alpha_b", "c0b"):
        p[name] = draw(st.floats(0.0, 300.0))
    for name in ("k0a", "k0b"):
        p[name] = draw(st.floats(0.0, 50.0))
    return validate_params(p)


excitation = st.tuples(st.floats(0.01, 1.0), st.floats(0.5, 8.0))


@SETTINGS
@given(bouc_wen_params(), excitation, st.floats(0.0, 5.0),
       st.floats(-1.5, 1.5))
@example({**BOUC_WEN, "alpha_a": 1.0, "alpha_b": 0.0, "c0a": 1.0,
          "c0b": 0.0, "k0a": 0.0, "k0b": 0.0, "gamma": 50.0, "beta": 141.0,
          "A": 100.0, "n": 2.0, "eta": 5.0}, (1.0, 1.0), 0.0, -1.5)
def test_z_never_exceeds_its_start_or_z_max(p, exc, current, z0_fraction):
    X, w = exc
    z_max = hysteresis_bound(p)
    z0 = z0_fraction * z_max
    # For beta > gamma, dz/dt = v (A - (beta - gamma) |z|^n) on the branch
    # where v z < 0: a start beyond (A / (beta - gamma))^(1/n) (possible
    # for beta > 2.6 gamma at 1.5 z_max, n = 2) diverges in finite time,
    # which Eq 2.2 does (and the simulation reports); the property is
    # claimed inside.
    if p["beta"] > p["gamma"]:
        runaway = (p["A"] / (p["beta"] - p["gamma"])) ** (1 / p["n"])
        z0 = float(np.clip(z0, -0.99 * runaway, 0.99 * runaway))
    scenario = Scenario("z", inputs={"i": current},
                        duration=2.5 * 2 * np.pi / w, samples_per_second=200,
                        params={**p, "X": X, "omega": w})
    r = simulate(MODELS["bw"](), scenario, initial_state=[0.0, z0])
    assert np.max(np.abs(r.outputs["z"])) <= max(abs(z0), z_max) * (1 + 1e-7)


def cycle_energy(model, p, X, w, current):
    """Energy (J) dissipated over the second full cycle of x = X sin(w t)."""
    period = 2 * np.pi / w
    scenario = Scenario("energy", model=model, inputs={"i": current},
                        duration=2 * period,
                        samples_per_second=int(4000 * w / (2 * np.pi)) + 400,
                        params={**p, "X": X, "omega": w})
    r = simulate(MODELS[model](), scenario)
    cycle = r.time >= period
    return np.trapezoid((r.outputs["F"] * r.outputs["xdot"])[cycle],
                        r.time[cycle])


@SETTINGS
@given(bouc_wen_params(), excitation, st.floats(0.0, 5.0))
def test_bouc_wen_dissipates_energy_over_a_cycle(p, exc, current):
    assert cycle_energy("bw", p, *exc, current) > 0


@SETTINGS
@given(hysteresis_params(), excitation, st.floats(0.0, 5.0))
def test_modified_bouc_wen_dissipates_energy_over_a_cycle(h, exc, current):
    p = validate_params({**MODIFIED_BOUC_WEN, **h})
    assert cycle_energy("mbw", p, *exc, current) > 0


@SETTINGS
@given(bouc_wen_params(), excitation, st.floats(0.0, 4.0), st.floats(0.1, 1.0))
def test_bouc_wen_peak_force_grows_with_current(p, exc, low, step):
    X, w = exc
    peaks = []
    for current in (low, low + step):
        scenario = Scenario("peak", inputs={"i": current},
                            duration=2 * 2 * np.pi / w,
                            samples_per_second=int(2000 * w) + 200,
                            params={**p, "X": X, "omega": w})
        peaks.append(simulate(MODELS["bw"](), scenario).outputs["F"].max())
    assert peaks[1] >= peaks[0] - 1e-9 * abs(peaks[0])
