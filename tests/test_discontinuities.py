"""Discontinuities declared by the blocks, gathered by the diagram, and
located or known in advance: a damper under motions that are not the
thesis's sine and a stepped current, against the independent flat
equations whose reversals the flat solver finds by its own events."""

import numpy as np
import pytest

from mrdamper.blocks.sources import (steps, sum_of_sines_excitation,
                                     triangle_excitation, velocity_reversals)
from mrdamper.diagrams.bouc_wen import bouc_wen_damper
from mrdamper.diagrams.recorded import driven_damper
from mrdamper.engine.runs import MODELS
from mrdamper.engine.simulation import Scenario, discontinuities, simulate
from flat_models import flat_force_located

#: A stepped commanded current: (start s, level A).
STARTS, LEVELS = [0.0, 1.3, 2.7, 3.4], [0.5, 3.0, 1.0, 4.5]
DURATION = 4.5

#: x = sum of three sines (m, rad/s, rad): reversals at no closed form.
AMPLITUDES = [0.03, 0.012, 0.004]
OMEGAS = [2.1, 5.3, 13.0]
PHASES = [0.4, 1.9, 0.2]


def stepped(t):
    k = max(np.searchsorted(STARTS, t, side="right") - 1, 0)
    return LEVELS[k]


def sum_of_sines(t):
    a, w, p = (np.array(v) for v in (AMPLITUDES, OMEGAS, PHASES))
    return (float(np.sum(a * np.sin(w * t + p))),
            float(np.sum(a * w * np.cos(w * t + p))))


def triangle(X, w):
    def motion(t):
        return (X * 2 / np.pi * np.arcsin(np.sin(w * t)),
                X * w * 2 / np.pi * np.sign(np.cos(w * t)))
    return motion


def run(motion_block):
    diagram = driven_damper(bouc_wen_damper(), motion_block,
                            steps(STARTS, LEVELS))
    scenario = Scenario("driven", duration=DURATION, samples_per_second=1000)
    return diagram, scenario, simulate(diagram, scenario)


def test_sum_of_sines_reversals_are_located():
    diagram, scenario, response = run(
        sum_of_sines_excitation(AMPLITUDES, OMEGAS, PHASES))
    found = discontinuities(diagram, scenario)
    # The current's steps are known in advance; the reversals of a velocity
    # with no closed-form zeros are located.
    assert list(found.times) == STARTS[1:]
    assert [(c.path, c.signal, c.level) for c in found.crossings] == [
        ("bouc_wen_damper.hysteresis", "xdot", 0.0)]
    reference, reversals = flat_force_located(
        "bw", response.time, sum_of_sines, stepped, STARTS)
    assert len(reversals) >= 4               # the motion reverses often
    assert np.max(np.abs(response.outputs["F"] - reference)) <= 1e-6
    assert np.array_equal(response.outputs["i"],
                          [stepped(t) for t in response.time])


def test_triangle_reversals_are_known_in_advance():
    X, w = 0.05, 3.0
    diagram, scenario, response = run(
        triangle_excitation({"X": X, "omega": w}))
    found = discontinuities(diagram, scenario)
    expected = np.sort(np.concatenate([STARTS[1:],
                                       velocity_reversals(w, DURATION)]))
    np.testing.assert_allclose(found.times, expected, rtol=0, atol=1e-12)
    assert found.crossings == ()
    reference, reversals = flat_force_located(
        "bw", response.time, triangle(X, w), stepped, STARTS)
    np.testing.assert_allclose(reversals, velocity_reversals(w, DURATION),
                               rtol=0, atol=1e-9)
    assert np.max(np.abs(response.outputs["F"] - reference)) <= 1e-6


@pytest.mark.parametrize("model", ["bw", "mbw"])
def test_the_thesis_runs_restart_where_their_blocks_say(model):
    """x = sin(t) m: the Bouc-Wen hysteresis is fed the sine's velocity,
    whose reversals the sine knows; the modified model's hysteresis is fed
    xdot - ydot, which is located."""
    found = discontinuities(MODELS[model](), Scenario("sine"))
    if model == "bw":
        np.testing.assert_array_equal(found.times,
                                      velocity_reversals(1.0, 10.0))
        assert found.crossings == ()
    else:
        assert len(found.times) == 0
        assert [(c.path, c.signal) for c in found.crossings] == [
            ("hysteresis", "xdot_rel")]
