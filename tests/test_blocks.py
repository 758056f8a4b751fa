"""Each block against an analytic solution or its equation."""

import numpy as np
import pytest
import control as ct

from mrdamper.blocks.dynamics import (current_filter, hysteresis,
                                      hysteresis_bound, internal_displacement)
from mrdamper.blocks.sources import sine_excitation, velocity_reversals
from mrdamper.blocks.static_maps import (bouc_wen_force, relative_velocity,
                                         scheduled_coefficient, spencer_force)
from mrdamper.engine.runs import MODELS
from mrdamper.engine.simulation import Scenario, simulate
from mrdamper.constants.thesis import BOUC_WEN, MODIFIED_BOUC_WEN

TIGHT = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-12}


def respond(system, times, inputs, x0, params=None):
    return ct.input_output_response(
        system, times, inputs, x0, params=params or {},
        solve_ivp_method=TIGHT["method"],
        solve_ivp_kwargs={"rtol": TIGHT["rtol"], "atol": TIGHT["atol"]})


@pytest.mark.parametrize("eta, step", [(100.0, 1.0), (100.0, 5.0), (7.5, 2.0)])
def test_current_filter_step_is_a_first_order_lag(eta, step):
    times = np.linspace(0.0, 0.5, 501)
    r = respond(current_filter(), times, np.full_like(times, step), [0.0],
                {"eta": eta})
    assert np.allclose(r.outputs["u"], step * (1 - np.exp(-eta * times)),
                       rtol=0, atol=1e-9 * step)


@pytest.mark.parametrize("params", [BOUC_WEN, MODIFIED_BOUC_WEN])
def test_hysteresis_loading_branch_is_tanh(params):
    """gamma = beta, n = 2, xdot = v > 0 from z = 0:
    z = z_max tanh(sqrt(A (beta + gamma)) x), x = v t."""
    v = 0.7
    times = np.linspace(0.0, 0.03, 1501)
    r = respond(hysteresis(), times, np.full_like(times, v), [0.0], params)
    A, b, g = params["A"], params["beta"], params["gamma"]
    expected = np.sqrt(A / (b + g)) * np.tanh(np.sqrt(A * (b + g)) * v * times)
    assert np.allclose(r.outputs["z"], expected, rtol=0, atol=1e-9)
    assert r.outputs["z"][-1] == pytest.approx(hysteresis_bound(params), rel=1e-6)


@pytest.mark.parametrize("params", [BOUC_WEN, MODIFIED_BOUC_WEN])
def test_hysteresis_reversal_slope_is_A(params):
    """Unloading (xdot < 0, z > 0) with gamma = beta: dz/dx = A exactly."""
    v, z0 = -0.4, hysteresis_bound(params)
    times = np.linspace(0.0, 0.8 * z0 / (params["A"] * -v), 200)
    r = respond(hysteresis(), times, np.full_like(times, v), [z0], params)
    assert np.allclose(r.outputs["z"], z0 + params["A"] * v * times,
                       rtol=0, atol=1e-9)


def test_hysteresis_input_name_is_chosen_by_the_diagram():
    assert hysteresis().input_labels == ["xdot"]
    assert hysteresis("xdot_rel").input_labels == ["xdot_rel"]


@pytest.mark.parametrize("model", ["bw", "mbw"])
@pytest.mark.parametrize("current", [0.0, 5.0])
def test_z_never_exceeds_z_max_from_rest(model, current):
    scenario = Scenario("bound", model=model, inputs={"i": current},
                        params={"X": 0.5, "omega": 4.0}, duration=6.0)
    r = simulate(MODELS[model](), scenario)
    bound = hysteresis_bound({"bw": BOUC_WEN, "mbw": MODIFIED_BOUC_WEN}[model])
    assert np.max(np.abs(r.outputs["z"])) <= bound * (1 + 1e-9)
    assert np.max(np.abs(r.outputs["z"])) >= 0.99 * bound   # it does load


def test_hysteresis_bound_values():
    assert hysteresis_bound(BOUC_WEN) == pytest.approx(2.7123, abs=1e-4)
    assert hysteresis_bound(MODIFIED_BOUC_WEN) == pytest.approx(1.8373, abs=1e-4)


def test_scheduled_coefficient_is_linear_in_u():
    block = scheduled_coefficient("alpha", "alpha_a", "alpha_b")
    for u in (0.0, 0.3, 5.0):
        out = block.output(0.0, [], [u], params=BOUC_WEN)
        assert out[0] == pytest.approx(26.0 + 29.1 * u)
    assert block.output_labels == ["alpha"] and block.input_labels == ["u"]


def test_sine_excitation():
    block = sine_excitation()
    t = 0.7
    x, xdot = block.output(t, [], [], params={"X": 0.2, "omega": 3.0})
    assert (x, xdot) == pytest.approx((0.2 * np.sin(2.1), 0.6 * np.cos(2.1)))


def test_velocity_reversals_are_the_zeros_of_the_velocity():
    times = velocity_reversals(2.5, 10.0)
    assert np.allclose(np.cos(2.5 * times), 0.0, atol=1e-12)
    assert len(times) == int((10.0 * 2.5 / np.pi) + 0.5)
    with pytest.raises(ValueError, match="omega"):
        velocity_reversals(0.0, 1.0)


def test_bouc_wen_force_is_eq_2_1():
    block = bouc_wen_force()
    alpha, c0, k0, z, x, xdot = 30.0, 120.0, 0.002, 1.3, 0.4, -0.2
    F = block.output(0, [], [alpha, c0, k0, z, x, xdot], params={"x0": 0.1})
    assert F[0] == pytest.approx(alpha * z + c0 * xdot + k0 * (x - 0.1))


def test_spencer_force_equals_the_printed_eq_2_5_sum():
    """With ydot from Eq 2.7, c1 ydot + k1 (x - x0) equals
    alpha z + c0 (xdot - ydot) + k0 (x - y) + k1 (x - x0)."""
    rng = np.random.default_rng(1)
    y_block, f_block = internal_displacement(), spencer_force()
    p = dict(MODIFIED_BOUC_WEN)
    for _ in range(20):
        z, x, xdot, y = rng.normal(size=4)
        alpha, c0, c1 = 40 + 10 * rng.random(), 110 + rng.random(), 8000.0
        y_out, ydot = y_block.output(0, [y], [z, x, xdot, alpha, c0, c1], p)
        F = f_block.output(0, [], [c1, ydot, x], p)[0]
        printed = (alpha * z + c0 * (xdot - ydot) + p["k0"] * (x - y)
                   + p["k1"] * (x - p["x0"]))
        assert F == pytest.approx(printed, rel=1e-12, abs=1e-12)
        assert y_out == y


def test_relative_velocity():
    out = relative_velocity().output(0, [], [0.5, 0.2])
    assert out[0] == pytest.approx(0.3)
