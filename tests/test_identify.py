"""Parameter identification (``mrdamper identify``): the playback of
recorded signals, recovery of known parameter sets that are not Table 3.1's
from traces made by the independent flat equations of ``flat_models``, the
command line's handling of bad CSV and parameter files, and the JSON round
trip through ``mrdamper simulate --params``."""

import numpy as np
import pytest

from blocks.sources import sampled_reversals, sampled_signals, sampled_steps
from diagrams.recorded import recorded_damper
from flat_models import flat_force
from mrdamper.simulation import Scenario, simulate


# -- playback of recorded signals --------------------------------------------

def _play(block, times):
    """The block's outputs at ``times``, one scalar call each (as a solver
    makes them) and one vectorised call."""
    scalar = np.array([block.outfcn(t, None, None, {}) for t in times]).T
    vector = block.outfcn(np.asarray(times), None, None, {})
    return scalar, vector


def test_linear_playback_joins_the_samples_and_holds_the_ends():
    t = np.array([0.0, 0.5, 1.0, 2.0, 3.0])
    v = np.array([1.0, 3.0, -1.0, 0.0, 2.0])
    block = sampled_signals(t, [v], ["i"])
    query = [-1.0, 0.0, 0.25, 0.5, 0.75, 1.5, 2.999, 3.0, 7.0]
    expected = [1.0, 1.0, 2.0, 3.0, 1.0, -0.5, 1.998, 2.0, 2.0]
    scalar, vector = _play(block, query)
    assert np.allclose(scalar[0], expected, atol=1e-12)
    assert np.allclose(vector[0], expected, atol=1e-12)


def test_cubic_playback_reproduces_a_cubic_exactly():
    t = np.linspace(0.0, 2.0, 21)
    cubic = lambda s: 1.0 - 2.0 * s + 0.5 * s ** 2 + 0.3 * s ** 3
    block = sampled_signals(t, [cubic(t), 4.0 * np.ones_like(t)],
                            ["x", "i"], cubic=("x",))
    query = np.linspace(0.0, 2.0, 137)
    scalar, vector = _play(block, query)
    for out in (scalar, vector):
        assert np.allclose(out[0], cubic(query), rtol=0, atol=1e-12)
        assert np.allclose(out[1], 4.0, rtol=0, atol=1e-12)
    assert block.output_labels == ["x", "i"]


def test_reversals_are_the_zeros_of_the_played_velocity():
    t = np.linspace(0.0, 10.0, 10001)
    v = np.cos(1.3 * t)
    analytic = (np.pi / 2 + np.pi * np.arange(5)) / 1.3
    analytic = analytic[analytic < 10.0]
    assert np.allclose(sampled_reversals(t, v, cubic=True), analytic,
                       atol=1e-9)
    linear = sampled_reversals(t, v)
    assert np.allclose(linear, analytic, atol=1e-6)
    # the linear interpolant is exactly zero there
    assert np.allclose(np.interp(linear, t, v), 0.0, atol=1e-15)


def test_steps_are_the_kinks_of_a_stepped_current_only():
    t = np.arange(0, 101) / 100.0
    i = np.where(t < 0.305, 0.0, 2.0)
    assert list(sampled_steps(t, i)) == [0.30, 0.31]
    fine = np.arange(0, 1001) / 1000.0      # 1000 samples a period
    assert len(sampled_steps(fine, 2.5 + 2.5 * np.sin(2 * np.pi * fine))) == 0
    assert len(sampled_steps(t, np.full_like(t, 3.0))) == 0


@pytest.mark.parametrize("model", ["bw", "mbw"])
def test_recorded_damper_matches_the_flat_equations(model):
    """Samples of x = X sin(omega t) played into the damper give the force
    the flat equations give for the sine itself."""
    X, omega, current, duration = 0.02, 7.0, 2.0, 3.0
    t = np.linspace(0.0, duration, 3001)
    diagram = recorded_damper(model, t, {
        "i": np.full_like(t, current), "x": X * np.sin(omega * t),
        "xdot": X * omega * np.cos(omega * t)})
    reversals = sampled_reversals(t, X * omega * np.cos(omega * t), cubic=True)
    scenario = Scenario("recorded", inputs={}, duration=duration,
                        samples_per_second=1000, edges=tuple(reversals))
    response = simulate(diagram, scenario)
    reference = flat_force(model, current, X, omega, t)
    assert np.allclose(response.outputs["F"], reference, rtol=0,
                       atol=1e-5 * np.abs(reference).max())
    assert np.allclose(response.outputs["x"], X * np.sin(omega * t),
                       atol=1e-12)
