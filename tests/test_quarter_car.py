"""The quarter car (issue 13): its blocks and diagram against a linear
quarter car written out by hand here, the semi-active laws, the energy
balance, the located reversals of the damper's stroke rate, and the ride
metrics integrated over the run against a dense run's samples and across
the two backends."""

import numpy as np
import pytest
import control as ct
from scipy import integrate

from mrdamper.blocks.control import (clipped_current, groundhook_force,
                                     hybrid_force, on_off_current,
                                     skyhook_force)
from mrdamper.blocks.static_maps import viscous_damper
from mrdamper.diagrams.quarter_car import quarter_car_subsystems
from mrdamper.studies.roads import Road
from mrdamper.engine.simulation import Solver, signal_values
from mrdamper.studies.suspension import (Ride, linear_quarter_car, lqr_gains,
                                         run_ride)
from mrdamper.constants.vehicle import (CONTROLLERS, LQR_LIMITS,
                                        PASSIVE_DAMPING_N_S_PER_M, QUARTER_CAR)

MS, MU, KS, KT = (QUARTER_CAR[k] for k in ("ms", "mu", "ks", "kt"))
C = PASSIVE_DAMPING_N_S_PER_M


def hand_written_car(c=C):
    """The linear quarter car with a viscous damper c, in q = (x, zs_dot,
    zu - zr, zu_dot), driven by the road velocity: A, G and the outputs
    (zs_ddot, x, tyre_load) = Cq q."""
    A = np.array([
        [0.0, 1.0, 0.0, -1.0],
        [-KS / MS, -c / MS, 0.0, c / MS],
        [0.0, 0.0, 0.0, 1.0],
        [KS / MU, c / MU, -KT / MU, -c / MU]])
    G = np.array([[0.0], [0.0], [-1.0], [0.0]])
    Cq = np.array([A[1], [1.0, 0, 0, 0], [0, 0, -KT, 0]])
    return A, G, Cq


def road_transfer(f, c=C):
    """Zs/Zr, Zu/Zr of the linear quarter car, closed form."""
    s = 2j * np.pi * np.asarray(f)
    delta = ((MS * s**2 + c * s + KS) * (MU * s**2 + c * s + KS + KT)
             - (c * s + KS) ** 2)
    return KT * (c * s + KS) / delta, KT * (MS * s**2 + c * s + KS) / delta


def test_the_diagram_linearized_is_the_closed_form_quarter_car():
    car = ct.interconnect(
        quarter_car_subsystems() + [viscous_damper()], inplist=["zr"],
        inputs=["zr"], outlist=["zs", "zu", "zs_ddot", "tyre_load"],
        outputs=["zs", "zu", "zs_ddot", "tyre_load"],
        ignore_outputs=["stroke.x"],
        params={**QUARTER_CAR, "c": C})
    linear = ct.linearize(car, np.zeros(4), [0.0])
    f = np.logspace(-1, 2, 40)
    response = ct.frequency_response(linear, 2 * np.pi * f)
    H = np.asarray(response.complex).reshape(4, len(f))
    zs, zu = road_transfer(f)
    s = 2j * np.pi * f
    for got, want in ((H[0], zs), (H[1], zu), (H[2], s**2 * zs),
                      (H[3], KT * (1 - zu))):
        np.testing.assert_allclose(got, want, rtol=1e-7)


def test_the_lqr_gain_is_the_one_designed_on_the_hand_written_car():
    A, G, Cq = hand_written_car(c=0.0)
    B = np.array([[0.0], [-1 / MS], [0.0], [1 / MU]])
    D = np.array([[-1 / MS], [0.0], [0.0]])
    W = np.diag([1 / LQR_LIMITS["body_acceleration"] ** 2,
                 1 / LQR_LIMITS["suspension_travel"] ** 2,
                 1 / LQR_LIMITS["tyre_load"] ** 2])
    K, _, _ = ct.lqr(A, B, Cq.T @ W @ Cq, D.T @ W @ D
                     + 1 / LQR_LIMITS["force"] ** 2, Cq.T @ W @ D)
    got = lqr_gains()
    np.testing.assert_allclose(
        [got[k] for k in ("k_travel", "k_body", "k_tyre", "k_wheel")],
        np.ravel(K), rtol=1e-6)
    a, b, g, c, d = linear_quarter_car()
    np.testing.assert_allclose(a, A, atol=1e-9)
    np.testing.assert_allclose(b, B, atol=1e-12)
    np.testing.assert_allclose(g, G)


def _stationary_rms(c=C, road_class="C", speed=20.0):
    """RMS of (zs_ddot, x, tyre_load) on a white road velocity, from the
    Lyapunov equation of the hand-written car."""
    from mrdamper.constants.iso8608 import GD_N0, N0
    A, G, Cq = hand_written_car(c)
    W = 4 * np.pi**2 * GD_N0[road_class] * N0**2 * speed   # one-sided
    P = ct.lyap(A, G @ G.T * W / 2)
    return np.sqrt(np.diag(Cq @ P @ Cq.T))


def _band_rms(c=C, road_class="C", speed=20.0):
    """The same over the road's band only (the generated road has no
    power outside it): the integral of |H|^2 times the road's PSD."""
    from mrdamper.constants.iso8608 import N_HIGH, N_LOW, temporal_psd
    f = np.logspace(np.log10(N_LOW * speed), np.log10(N_HIGH * speed), 20001)
    zs, zu = road_transfer(f, c)
    s = 2j * np.pi * f
    psd = temporal_psd(f, road_class, speed)
    return np.sqrt([integrate.trapezoid(np.abs(h) ** 2 * psd, f) for h in
                    (s**2 * zs, zs - zu, KT * (1 - zu))])


def test_random_road_rms_matches_the_closed_form_linear_car():
    """The simulated RMS of a linear damper on a 100 s class C road at
    20 m/s against the band-limited closed form, within three standard
    errors of a sample RMS (batch means), which are 1-3 % here. The white
    road's Lyapunov values differ from the band's by less than 2 % (0.02 %
    for the acceleration and travel, 1.6 % for the tyre load, which has
    power beyond the band's 56.6 Hz)."""
    from mrdamper.studies.ridemetrics import rms, rms_standard_error
    road = Road(kind="random", road_class="C", speed=20.0, seed=4,
                duration=100.0)
    ride = Ride(road, damper="linear", damping=C,
                solver=Solver(rtol=1e-8, atol=1e-10))
    response = run_ride(ride)
    t = response.time
    band, white = _band_rms(), _stationary_rms()
    np.testing.assert_allclose(band, white, rtol=0.02)
    for k, name in enumerate(("zs_ddot", "x", "tyre_load")):
        values = signal_values(response, name)
        error = rms_standard_error(values, t[1] - t[0])
        assert abs(rms(values) - band[k]) < 3 * error, (
            name, rms(values), band[k], error)
        assert error < 0.05 * band[k]


def test_energy_dissipated_is_road_work_minus_stored_energy():
    road = Road(kind="random", road_class="D", speed=20.0, seed=1,
                duration=2.0)
    ride = Ride(road, damper="bw", current=2.0, samples_per_second=20_000)
    r = run_ride(ride)
    v = {s: signal_values(r, s) for s in
         ("zr", "zr_dot", "zs", "zs_dot", "zu", "zu_dot", "x", "xdot", "F")}
    t = r.time
    dissipated = integrate.simpson(v["F"] * v["xdot"], x=t)
    road_work = integrate.simpson(KT * (v["zr"] - v["zu"]) * v["zr_dot"],
                                  x=t)
    energy = (0.5 * MS * v["zs_dot"] ** 2 + 0.5 * MU * v["zu_dot"] ** 2
              + 0.5 * KS * v["x"] ** 2 + 0.5 * KT * (v["zu"] - v["zr"]) ** 2)
    assert dissipated > 0
    assert abs(dissipated - (road_work - (energy[-1] - energy[0]))) < (
        1e-6 * abs(road_work))


def test_stroke_reversals_are_located_not_stepped_over():
    """A passive Bouc-Wen damper on a rough road against the same run
    stepped at most 20 us without located crossings."""
    road = Road(kind="random", road_class="E", speed=20.0, seed=2,
                duration=1.0)
    ride = Ride(road, damper="bw", current=5.0)
    located = run_ride(ride)
    xdot = signal_values(located, "xdot")
    assert np.count_nonzero(np.diff(np.sign(xdot))) >= 5
    from mrdamper.engine.simulation import simulate
    from mrdamper.studies.suspension import initial_state
    from dataclasses import replace
    diagram = ride.diagram()
    fine = simulate(diagram, replace(
        ride.scenario(), locate_crossings=False,
        solver=Solver(max_step=2e-5)), initial_state(diagram, road))
    np.testing.assert_allclose(signal_values(located, "F"),
                               signal_values(fine, "F"), atol=1e-5)


LAWS = np.random.default_rng(5)


def test_the_laws_ask_only_for_forces_the_damper_can_give():
    for _ in range(2000):
        zs_dot, zu_dot, F, Fc = (LAWS.normal(size=4)
                                 * [0.5, 1.0, 500, 500]).tolist()
        xdot = zs_dot - zu_dot
        sky = skyhook_force(zs_dot, xdot, 2000.0)
        ground = groundhook_force(zu_dot, xdot, 2000.0)
        for force in (sky, ground, hybrid_force(zs_dot, zu_dot, xdot, 2000.0,
                                                2000.0, 0.3)):
            assert force * xdot >= 0
        assert (sky != 0) == (zs_dot * xdot > 0)
        assert (ground != 0) == (zu_dot * xdot < 0)
        assert on_off_current(zs_dot, xdot, 0.5, 4.0) == (
            4.0 if zs_dot * xdot > 0 else 0.5)
        i, _ = clipped_current(Fc, F, 0.5, 4.0, 10.0)
        assert 0.5 <= i <= 4.0
        assert (i > 0.5) == ((Fc - F) * F > 0)


@pytest.mark.parametrize("controller", [c for c in CONTROLLERS
                                        if c != "passive"])
def test_commanded_current_stays_within_its_limits(controller):
    road = Road(kind="random", road_class="D", speed=20.0, seed=3,
                duration=1.0)
    ride = Ride(road, controller=controller,
                gains={"i_min": 0.5, "i_max": 4.0})
    r = run_ride(ride)
    i = signal_values(r, "i")
    assert i.min() >= 0.5 - 1e-12 and i.max() <= 4.0 + 1e-12
    assert i.max() > 0.5          # the law did ask for current
    if controller in ("skyhook", "groundhook", "hybrid"):
        Fc, xdot = signal_values(r, "Fc"), signal_values(r, "xdot")
        assert np.all(Fc * xdot >= -1e-9)


def _dense_reference(response, duration):
    """The ride metrics of a run from its own output samples, by plain
    numpy and SciPy: Simpson's rule over the samples for each RMS (the Wk
    filter by ``control.forced_response`` on them), the largest sample of
    |x| refined by the parabola through it and its two neighbours."""
    from mrdamper.blocks.weighting import wk_weighting
    t = response.time
    v = {s: signal_values(response, s) for s in ("zs_ddot", "x",
                                                 "tyre_load")}
    weighted = ct.forced_response(wk_weighting(), t, v["zs_ddot"]).outputs

    def rms(y):
        return float(np.sqrt(integrate.simpson(y * y, x=t) / duration))
    x = np.abs(v["x"])
    j = int(np.argmax(x))
    y0, y1, y2 = x[j - 1:j + 2]
    offset = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    return {"body_acceleration_rms": rms(v["zs_ddot"]),
            "body_acceleration_wk_rms": rms(weighted),
            "suspension_travel_rms": rms(v["x"]),
            "suspension_travel_max": float(y1 - 0.25 * (y0 - y2) * offset),
            "sampled_travel_max": float(x[j]),
            "tyre_load_rms": rms(v["tyre_load"])}


def test_ride_metrics_are_the_integrals_over_the_run():
    """The bump under the passive damper, its metrics integrated over the
    solver's steps (mrdamper.studies.runstatistics), against the same run
    sampled at 20 kHz and integrated by Simpson's rule: each RMS within
    1e-9 (measured 4e-11 and less), the Wk-weighted one within 1e-6 (the
    reference's own error, its input linear between samples, is about
    1e-7), the largest travel at least the largest sample and within 1e-8
    of the parabola through the samples around it (measured 3e-11). The
    sample means of the default 1000 samples per second, as the metrics
    were before, miss by 1e-4 (N + 1 samples for N intervals) and the
    sampled largest travel by 8e-5: far outside these tolerances."""
    from mrdamper.studies.suspension import (metrics_from, metrics_of,
                                             ride_statistics)
    ride = Ride(Road(kind="bump", speed=20.0), samples_per_second=20_000)
    diagram = ride.diagram()
    statistics = ride_statistics(ride, diagram)
    dense = run_ride(ride, diagram=diagram, statistics=statistics)
    metrics = metrics_of(ride, statistics)
    reference = _dense_reference(dense, ride.duration)
    tolerance = {"body_acceleration_rms": 1e-9,
                 "body_acceleration_wk_rms": 1e-6,
                 "suspension_travel_rms": 1e-9,
                 "suspension_travel_max": 1e-8, "tyre_load_rms": 1e-9}
    for name, rel in tolerance.items():
        assert metrics[name] == pytest.approx(reference[name], rel=rel), name
    assert metrics["suspension_travel_max"] >= reference["sampled_travel_max"]
    default = ride.with_(samples_per_second=None)
    sampled = run_ride(default)
    old = metrics_from(default, sampled.time,
                       *(signal_values(sampled, s)
                         for s in ("zs_ddot", "x", "tyre_load")))
    for name, rel in tolerance.items():
        assert abs(old[name] / reference[name] - 1) > 30 * rel, name


def test_the_two_backends_give_the_same_metrics():
    """A short run of road C (the window after the Wk settling, cut inside
    a step) and the bump, under skyhook: the Python backend (LSODA, rtol =
    atol = 1e-10) and the compiled one (RK45 at 1e-12) within 1e-6
    (measured 3e-8 and less), each saying which solver ran."""
    from mrdamper.engine.simulation import simulate
    from mrdamper.studies.suspension import (initial_state, metrics_of,
                                             ride_statistics)
    for road in (Road(kind="random", road_class="C", speed=20.0, seed=0,
                      duration=2.0), Road(kind="bump", speed=20.0)):
        ride = Ride(road, controller="skyhook")
        diagram = ride.diagram()
        found = {}
        for backend in ("python", "compiled"):
            statistics = ride_statistics(ride, diagram)
            simulate(diagram, ride.scenario(), initial_state(diagram, road),
                     backend=backend, observer=statistics)
            found[backend] = metrics_of(ride, statistics)
            assert statistics.backend == backend
        assert statistics.solver["method"] == "RK45"
        assert statistics.solver["rtol"] == statistics.solver["atol"] == 1e-12
        for name, value in found["python"].items():
            assert found["compiled"][name] == pytest.approx(value, rel=1e-6)


def test_a_run_the_model_cannot_finish_is_reported_and_the_study_goes_on():
    """A run that ends in a SimulationError (as the measured damper's
    published set does under skyhook on road C: a sliding mode of Eq 3.1
    at F = 0) is listed with its reason in ``failed_runs``, and left out
    of the runs and the controllers' table; the other runs stay."""
    from concurrent.futures import Future
    from mrdamper.engine.restarts import SimulationError
    from mrdamper.studies.ridestudy import quarter_car_study, run_name

    failing = run_name("C", "skyhook")

    class Immediate:
        def submit(self, function, ride):
            future = Future()
            if ride.name == failing:
                future.set_exception(SimulationError("a sliding mode"))
            else:
                future.set_result(({"metrics": {"ride": ride.name}},
                                   None, 0.0))
            return future
    entry, responses = quarter_car_study(Immediate(), duration=2.0)()
    assert entry["failed_runs"] == [{"road": "C", "variant": "skyhook",
                                     "name": failing,
                                     "error": "a sliding mode"}]
    names = [run["name"] for run in entry["runs"]]
    assert failing not in names and failing not in responses
    assert run_name("C", "passive 0 A") in names
    assert "skyhook" not in entry["controller_params"]
    assert "hybrid" in entry["controller_params"]


def test_the_measured_dampers_runs_start_when_its_fit_ends_not_at_collect():
    """The measured damper's runs go to the executor as soon as
    ``measured()`` returns (the car's fit ended), while the caller has
    not yet asked for the study's result; a failed fit is raised where
    the result is collected."""
    import threading
    from concurrent.futures import Future
    from mrdamper.studies.measured import car_damper
    from mrdamper.studies.ridestudy import quarter_car_study

    submitted, fitted = [], threading.Event()

    class Immediate:
        def submit(self, function, ride):
            submitted.append(ride.name)
            future = Future()
            future.set_result(({"metrics": {}}, None, 0.0))
            return future

    def measured():
        fitted.wait(timeout=60)
        return car_damper()
    collect = quarter_car_study(Immediate(), duration=2.0, measured=measured)
    plain = len(submitted)
    assert not any("measured" in name for name in submitted)
    fitted.set()
    for _ in range(600):                 # the thread submits them
        if len(submitted) > plain:
            break
        threading.Event().wait(0.01)
    more = submitted[plain:]
    assert more and all("measured" in name for name in more)
    entry, _ = collect()
    assert {run["name"] for run in entry["runs"]} == set(submitted)

    def failing():
        raise RuntimeError("the fit failed")
    with pytest.raises(RuntimeError, match="the fit failed"):
        quarter_car_study(Immediate(), duration=2.0, measured=failing)()
