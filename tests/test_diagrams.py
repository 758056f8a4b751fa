"""Both damper diagrams against the independent flat equations."""

import numpy as np
import pytest

from mrdamper.diagrams.bouc_wen import OUTPUTS as BW_OUTPUTS
from mrdamper.diagrams.bouc_wen import bouc_wen_damper
from mrdamper.diagrams.modified_bouc_wen import modified_bouc_wen_damper
from mrdamper.diagrams.reviewed import reviewed_damper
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


DEFAULT_BUILDERS = {"bw": bouc_wen_damper, "mbw": modified_bouc_wen_damper,
                    "tanh": lambda: reviewed_damper("tanh")}


@pytest.mark.parametrize("model", sorted(DEFAULT_BUILDERS))
def test_a_damper_outputs_f_alone_unless_asked(model):
    """As a python-control user builds it, a damper gives F alone, so
    wiring it into their own system warns of no unused output; its other
    signals come on request, ``"all"`` or by name."""
    damper = DEFAULT_BUILDERS[model]()
    assert damper.output_labels == ["F"]
    assert DAMPERS[model]().output_labels[0] == "F"
    assert len(DAMPERS[model]().output_labels) > 1
    if model == "bw":
        assert bouc_wen_damper(outputs=["z", "F"]).output_labels == ["z", "F"]
        assert bouc_wen_damper(outputs="all").output_labels == BW_OUTPUTS
    with pytest.raises(ValueError, match=r"outputs: 'q' is not .* F, u"):
        if model == "tanh":
            reviewed_damper("tanh", outputs=["F", "q"])
        elif model == "bw":
            bouc_wen_damper(outputs=["F", "q"])
        else:
            modified_bouc_wen_damper(outputs=["F", "q"])


@pytest.mark.parametrize("model", ["bw", "mbw"])
def test_a_users_sine_source_drives_the_default_damper(model):
    """The F-only damper wired to a user's own ``ct.nlsys`` source with
    warnings as errors (no "Unused output"), run by ``mrdamper.simulate``:
    the force of the flat equations under the same sine."""
    import warnings
    import control as ct
    import mrdamper
    X, w = 0.02, 10.0
    source = ct.nlsys(None, lambda t, x, u, params: np.array(
        [X * np.sin(w * t), X * w * np.cos(w * t)]), inputs=0,
        outputs=["x", "xdot"], name="my_sine")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        diagram = ct.interconnect([source, DEFAULT_BUILDERS[model]()],
                                  inplist=["i"], inputs=["i"],
                                  outlist=["F"], outputs=["F"])
    times = np.linspace(0.0, 2.0, 401)
    response = mrdamper.simulate(diagram, times, U=1.5)
    reference = flat_force(model, 1.5, X, w, times)
    assert np.max(np.abs(response.outputs - reference)) <= 1e-5 * np.max(
        np.abs(reference))
