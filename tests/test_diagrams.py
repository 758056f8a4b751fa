"""Both damper diagrams against the independent flat equations."""

import numpy as np
import pytest

from mrdamper.engine.runs import DAMPERS, MODELS
from mrdamper.engine.simulation import Scenario, simulate
from flat_models import flat_force

EXCITATIONS = [(1.0, 1.0, 10.0), (0.02, 10.0, 2.0), (0.3, 3.0, 4.0)]


@pytest.mark.parametrize("model", ["bw", "mbw"])
@pytest.mark.parametrize("current", [0.0, 1.5, 5.0])
@pytest.mark.parametrize("excitation", EXCITATIONS)
def test_diagram_matches_flat_equations(model, current, excitation):
    X, w, duration = excitation
    scenario = Scenario("check", model=model, inputs={"i": current},
                        params={"X": X, "omega": w}, duration=duration)
    response = simulate(MODELS[model](), scenario)
    reference = flat_force(model, current, X, w, response.time)
    error = np.max(np.abs(response.outputs["F"] - reference))
    assert error <= 1e-6 * np.max(np.abs(reference))


@pytest.mark.parametrize("model", ["bw", "mbw"])
def test_parameters_reach_the_blocks_without_rebuilding(model):
    """A changed parameter at simulation time changes the force as the
    flat equations say, on the same diagram object."""
    diagram = MODELS[model]()
    scenario = Scenario("check", model=model, inputs={"i": 1.0}, duration=4.0,
                        params={"alpha_b": 60.0, "eta": 20.0})
    response = simulate(diagram, scenario)
    reference = flat_force(model, 1.0, 1.0, 1.0, response.time,
                           params=scenario.params)
    assert np.max(np.abs(response.outputs["F"] - reference)) <= 1e-6 * np.max(
        np.abs(reference))
    default = simulate(diagram, Scenario("default", model=model,
                                         inputs={"i": 1.0}, duration=4.0))
    assert np.max(np.abs(default.outputs["F"] - response.outputs["F"])) > 1.0


@pytest.mark.parametrize("model", ["bw", "mbw"])
def test_damper_alone_has_the_named_ports(model):
    damper = DAMPERS[model]()
    assert damper.input_labels == ["i", "x", "xdot"]
    assert {"F", "u", "z"} <= set(damper.output_labels)
    full = MODELS[model]()
    assert full.input_labels == ["i"]
    assert {"F", "x", "xdot", "u", "z"} <= set(full.output_labels)
    if model == "mbw":
        assert "y" in full.output_labels
