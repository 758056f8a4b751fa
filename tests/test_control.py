"""The controller of Eq 3.1: properties over random and dense inputs."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from mrdamper.blocks.control import (force_tracking_controller,
                                     switching_surfaces)
from mrdamper.blocks import Crossing

finite = st.floats(-1e6, 1e6, allow_nan=False)
gain = st.floats(-1e3, 1e3, allow_nan=False)
limits = st.tuples(st.floats(-10, 10), st.floats(0, 20)).map(
    lambda t: (t[0], t[0] + t[1]))


def controller(Fc, F, B, G, i_min, i_max):
    block = force_tracking_controller()
    return block.output(0.0, [], [Fc, F], params={
        "gain_b": B, "gain_g": G, "i_min": i_min, "i_max": i_max})[0]


@settings(max_examples=300, deadline=None)
@given(finite, finite, gain, gain, limits)
def test_output_is_always_within_the_limits(Fc, F, B, G, lim):
    i = controller(Fc, F, B, G, *lim)
    assert lim[0] <= i <= lim[1]


@settings(max_examples=300, deadline=None)
@given(finite, finite, st.floats(1e-9, 1e3), gain, st.floats(0, 20))
def test_zero_when_error_and_force_disagree(Fc, F, B, G, i_max):
    """With B > 0 and Imin = 0: the current is 0 whenever the bracket
    (Fc - G F) and sign(F) disagree (or F = 0)."""
    bracket = Fc - G * F
    if bracket * np.sign(F) <= 0:
        assert controller(Fc, F, B, G, 0.0, i_max) == 0.0


@settings(max_examples=300, deadline=None)
@given(finite, finite, gain, gain, limits)
def test_linear_law_inside_the_limits(Fc, F, B, G, lim):
    linear = B * (Fc - G * F) * np.sign(F)
    if lim[0] < linear < lim[1]:
        assert controller(Fc, F, B, G, *lim) == pytest.approx(linear, rel=1e-12)


def test_dense_grid_matches_the_three_cases_of_eq_3_1():
    """The block's own outputs over a grid, many times at once (as the
    compiled diagram evaluates them)."""
    Fc, F = np.meshgrid(np.linspace(-1000, 1000, 81), np.linspace(-1200, 1200, 97))
    B, G, lo, hi = 0.008, 0.3, 0.0, 5.0
    block = force_tracking_controller()
    p = {"gain_b": B, "gain_g": G, "i_min": lo, "i_max": hi}
    w = np.vstack([Fc.ravel(), F.ravel()])
    out = block.block.outputs_at(block, np.zeros(w.shape[1]),
                                 np.zeros((0, w.shape[1])), w, p)
    got = out[0].reshape(Fc.shape)
    assert np.array_equal(out[1], w[0] - G * w[1])
    raw = B * (Fc - G * F) * np.sign(F)
    expected = np.where(raw > hi, hi, np.where(raw < lo, lo, raw))
    assert np.array_equal(got, expected)
    assert np.any(got == hi) and np.any(got == lo) and np.any((got > lo) & (got < hi))


def test_sign_of_zero_force_is_zero():
    assert controller(500.0, 0.0, 0.01, 0.5, -1.0, 5.0) == 0.0
    assert controller(500.0, 0.0, 0.01, 0.5, 1.0, 5.0) == 1.0


def test_declared_switching_surfaces():
    """Eq 3.1 switches where F crosses 0 and where B (Fc - G F) meets the
    limits, i.e. the force error at 0, +-Imin/B, +-Imax/B."""
    assert switching_surfaces(0.01, 0.0, 5.0) == (
        Crossing("F", 0.0), Crossing("force_error", 0.0),
        Crossing("force_error", 500.0), Crossing("force_error", -500.0))
    assert switching_surfaces(0.0, 1.0, 5.0) == (
        Crossing("F", 0.0), Crossing("force_error", 0.0))
    block = force_tracking_controller()
    declared = block.block.crossings({"gain_b": -0.5, "i_min": 1.0,
                                      "i_max": 5.0})
    assert [c.level for c in declared] == [0.0, 0.0, 2.0, -2.0, 10.0, -10.0]
    # at each declared nonzero level the law B * error meets a limit
    for crossing in declared[2:]:
        assert abs(-0.5 * crossing.level) in (1.0, 5.0)
