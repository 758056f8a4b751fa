"""The simulation entry point: convergence, reversals, failures."""

from dataclasses import replace

import numpy as np
import pytest

from mrdamper.engine.runs import MODELS
from mrdamper.studies import scenarios
from mrdamper.engine.simulation import (DEFAULT_SOLVER, Scenario,
                                        SimulationError, Solver,
                                        discontinuities, simulate)
from mrdamper.constants.validation import ParameterError
from flat_models import flat_force


#: What tightening the default solver 100-fold may move, as
#: docs/conventions.md states it: a Table 4.1 peak, and the force anywhere
#: on its trace (N), on each backend.
CONVERGED_WITHIN_N = {"python": {"peak": 1e-12, "trace": 5e-7},
                      "compiled": {"peak": 1e-9, "trace": 5e-8}}


@pytest.mark.parametrize("backend", sorted(CONVERGED_WITHIN_N))
def test_tightening_the_default_solver_moves_no_table_4_1_peak(backend):
    tight = DEFAULT_SOLVER.tightened()
    assert tight.rtol < DEFAULT_SOLVER.rtol and tight.max_step < DEFAULT_SOLVER.max_step
    bound = CONVERGED_WITHIN_N[backend]
    for scenario in scenarios.TABLE_4_1.values():
        scenario = replace(scenario, backend=backend)
        base = simulate(MODELS["bw"](), scenario)
        again = simulate(MODELS["bw"](), replace(scenario, solver=tight))
        assert abs(base.outputs["F"].max() - again.outputs["F"].max()) \
            <= bound["peak"]
        assert np.max(np.abs(base.outputs["F"] - again.outputs["F"])) \
            <= bound["trace"]


@pytest.mark.parametrize("method", ["LSODA", "BDF"])
def test_no_solver_steps_over_a_reversal(method):
    """Even with no step bound, the restarts at the velocity reversals keep
    z on the right branch: the whole trace matches the flat reference."""
    scenario = Scenario("unbounded", model="bw", inputs={"i": 2.0},
                        solver=Solver(method, 1e-8, 1e-8, np.inf))
    assert len(discontinuities(MODELS["bw"](), scenario).times) == 3
    r = simulate(MODELS["bw"](), scenario)
    reference = flat_force("bw", 2.0, 1.0, 1.0, r.time)
    assert np.max(np.abs(r.outputs["F"] - reference)) < 1.0
    assert r.outputs["z"][-1] == pytest.approx(-2.7123, abs=1e-3)


def test_edges_join_the_declared_restarts():
    scenario = Scenario("edges", edges=(0.5, 2.0, 20.0), duration=3.0)
    found = discontinuities(MODELS["bw"](), scenario)
    assert list(found.times) == pytest.approx([0.5, np.pi / 2, 2.0])
    assert found.crossings == ()


def test_output_times_are_the_requested_grid():
    scenario = Scenario("grid", duration=2.5, samples_per_second=400)
    r = simulate(MODELS["bw"](), scenario)
    assert np.array_equal(r.time, np.linspace(0, 2.5, 1001))
    assert r.outputs.shape == (len(MODELS["bw"]().output_labels), 1001)


def test_a_diverging_run_is_an_error_naming_the_scenario():
    """dx/dt = x^2 from x = 1 blows up at t = 1: an error, never a result."""
    import control as ct
    blowup = ct.nlsys(lambda t, x, u, p: x ** 2, None, inputs=0,
                      outputs=["x"], states=["x"], name="blowup")
    scenario = Scenario("runaway", inputs={}, duration=2.0)
    with pytest.raises(SimulationError, match="runaway"):
        simulate(blowup, scenario, initial_state=[1.0])


def test_a_parameter_out_of_range_is_refused_before_running():
    scenario = Scenario("bad eta", inputs={"i": 1.0}, duration=1.0,
                        params={"eta": -2000.0})
    with pytest.raises(ParameterError, match="eta") as err:
        simulate(MODELS["bw"](), scenario)
    assert err.value.name == "eta" and "> 0" in err.value.allowed


def test_diagrams_refuse_parameters_out_of_range():
    from mrdamper.diagrams.force_tracking import force_tracking_loop
    from mrdamper.engine.runs import DAMPERS
    with pytest.raises(ParameterError, match="beta \\+ gamma"):
        MODELS["mbw"](params={"beta": -200.0})
    with pytest.raises(ParameterError, match="i_min"):
        force_tracking_loop(DAMPERS["bw"](), "sine", params={"i_min": 6.0})


def test_unknown_input_is_refused():
    with pytest.raises(ValueError, match="current"):
        simulate(MODELS["bw"](), Scenario("bad", inputs={"current": 1.0}))



def test_chattering_is_many_crossings_within_the_window_not_in_all():
    """As many crossings of one signal as a rule of CHATTER_RULES counts
    within its window is chattering; as many or more spread at 200 a
    second (a quarter car on a rough road), or one fewer, or the same
    number shared between two signals, is not."""
    from mrdamper.engine.restarts import CHATTER_RULES
    from mrdamper.engine.simulation import ZeroCrossings

    def after(times, signals=1):
        probe = ZeroCrossings(None, [0.0] * signals,
                              [f"s{k} through 0" for k in range(signals)])
        for k, t in enumerate(times):
            probe.crossed(k % signals, t, 1.0)
        return probe.chattering() is not None

    for n, window in CHATTER_RULES:
        assert after(np.linspace(5.0, 5.0 + 0.5 * window, n))
        assert after(np.full(n, 5.0))
        assert not after(np.linspace(5.0, 5.0 + 0.5 * window, n - 1))
        assert not after(np.linspace(5.0, 5.0 + 0.5 * window, n),
                         signals=2)
    assert not after(np.arange(3 * CHATTER_RULES[-1][0]) / 200.0)