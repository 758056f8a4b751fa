"""The user's own diagram (issue 33): ``mrdamper.simulate`` against
python-control's own responses; the user's leaves compiled, or run in
Python with one line saying why; no false algebraic loop; bad input
refused before the run."""

import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import control as ct

import mrdamper
from mrdamper.engine import responses
from mrdamper.engine.fastpath import AlgebraicLoopError, flatten
from mrdamper.engine.userleaves import PythonLeaf

# the worked example's building, ground motion and damper (examples/)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
from shear_building import (DT, ground_motion, passive,  # noqa: E402
                            shear_building)


def relative_error(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


# -- linear: the engine against python-control's exact responses -------------

def test_a_building_under_ground_motion_is_forced_response():
    building = shear_building()
    T, ag = ground_motion(2.0)
    U = np.vstack([ag, np.zeros_like(ag)])
    response = mrdamper.simulate(building, T, U, backend="compiled")
    exact = ct.forced_response(building, T, U)
    assert response.backend == "compiled"
    assert response.output_labels == building.output_labels
    assert response.outputs.shape == (6, len(T))
    for row in range(6):           # displacements and the fed-through a1, a2
        assert relative_error(response.outputs[row],
                              exact.outputs[row]) < 1e-7
    assert np.array_equal(response.inputs, U)
    assert np.max(np.abs(response.states - exact.states)) < 1e-7 * np.max(
        np.abs(exact.states))


def test_held_inputs_are_the_zero_order_hold_discretisation():
    building = shear_building()
    T, ag = ground_motion(1.0)
    U = np.vstack([ag, np.zeros_like(ag)])
    held = mrdamper.simulate(building, T, U, hold="zoh", backend="compiled")
    discrete = ct.forced_response(ct.c2d(building, DT, "zoh"), T, U)
    assert relative_error(held.outputs[:4], discrete.outputs[:4]) < 1e-7
    joined = mrdamper.simulate(building, T, U, backend="compiled")
    assert relative_error(joined.outputs[:4], discrete.outputs[:4]) > 1e-3


def test_a_transfer_function_runs_as_its_realisation():
    lag = ct.tf([4.0], [1.0, 0.8, 4.0], inputs="r", outputs="y", name="lag")
    T = np.linspace(0.0, 6.0, 601)
    U = np.sign(np.sin(2.0 * T))
    response = mrdamper.simulate(lag, T, U, backend="compiled")
    exact = ct.forced_response(lag, T, U)
    assert relative_error(response.outputs, exact.outputs) < 1e-7


# -- the project's damper inside the user's building --------------------------

def test_the_damper_between_ground_and_floor_1_matches_python_control():
    structure = passive(shear_building())
    T, ag = ground_motion(1.5)
    U = np.vstack([ag, np.full_like(ag, 1.0)])
    response = mrdamper.simulate(structure, T, U, backend="compiled")
    assert response.backend == "compiled"
    reference = ct.input_output_response(
        structure, T, U, solve_ivp_method="LSODA",
        solve_ivp_kwargs={"rtol": 1e-8, "atol": 1e-10})
    for peak in (lambda r: np.max(np.abs(r.outputs[0])),          # floor 1
                 lambda r: np.max(np.abs(r.outputs[1] - r.outputs[0])),
                 lambda r: np.max(np.abs(r.outputs["F"]))):        # force
        assert peak(response) == pytest.approx(peak(reference), rel=1e-3)
    assert relative_error(response.outputs["F"],
                          reference.outputs["F"]) < 1e-3


def test_the_false_algebraic_loop_is_gone_and_a_true_one_refused():
    """The building feeds its force input through to its accelerations
    only (D), so the loop through the damper (x, xdot out, F back) holds
    no feed-through pair; fed back from a1 through a gain it does."""
    structure = passive(shear_building())
    compiled = flatten(structure)
    paths = [compiled.leaves[k].path for k in compiled.order]
    assert paths.index("building") < paths.index("bouc_wen_damper.force")
    gain = ct.nlsys(None, lambda t, x, u, p: -50.0 * u, inputs=["a1"],
                    outputs=["F"], name="feedback")
    loop = ct.interconnect([shear_building(), gain], inplist=["building.ag"],
                           inputs=["ag"], outlist=["building.q1"],
                           outputs=["q1"], check_unused=False)
    with pytest.raises(AlgebraicLoopError, match="building"):
        flatten(loop)


# -- the user's nonlinear leaves -----------------------------------------------

def oscillator_update(t, x, u, params):
    return np.array([x[1], -params["k"] * x[0] - params.get("c", 0.0) * x[1]
                     + u[0]])


def state_feedback(t, x, u, params):
    return -params["K"] @ u


def test_a_compilable_nonlinear_leaf_compiles_with_an_array_gain():
    """An oscillator under an LQR-like state feedback, u = -K x, K an
    array parameter given at simulation time: compiled (no Python leaf),
    equal to the closed loop's state-space response."""
    plant = ct.nlsys(oscillator_update, None, inputs=["f"],
                     outputs=["x", "v"], states=["x", "v"],
                     params={"k": 4.0, "c": 0.1}, name="plant")
    control = ct.nlsys(None, state_feedback, inputs=["x", "v"],
                       outputs=["g"], params={"K": np.zeros(2)},
                       name="control")
    loop = ct.interconnect([plant, control],
                           connections=[["plant.f", "control.g"],
                                        ["control.x", "plant.x"],
                                        ["control.v", "plant.v"]],
                           inplist=[], outlist=["plant.x"], outputs=["x"])
    K = np.array([3.0, 1.5])
    T = np.linspace(0.0, 5.0, 501)
    with warnings.catch_warnings():
        warnings.simplefilter("error", PythonLeaf)
        response = mrdamper.simulate(loop, T, 0.0, X0=[1.0, 0.0],
                                     params={"K": K}, backend="compiled")
    assert response.backend == "compiled"
    A = np.array([[0.0, 1.0], [-4.0 - K[0], -0.1 - K[1]]])
    exact = ct.initial_response(ct.ss(A, np.zeros((2, 1)), [[1.0, 0.0]], 0),
                                T, [1.0, 0.0])
    assert relative_error(response.outputs, exact.outputs) < 1e-7


def log_update(t, x, u, params):
    import math                     # numba cannot compile an import
    return [-math.exp(0.0) * x[0] + u[0]]


def test_a_leaf_numba_cannot_compile_runs_in_python_saying_why():
    lag = ct.nlsys(log_update, None, inputs=["r"], outputs=["y"],
                   states=["y"], name="python_lag")
    T = np.linspace(0.0, 3.0, 301)
    U = np.cos(T)
    with pytest.warns(PythonLeaf) as caught:
        response = mrdamper.simulate(lag, T, U, backend="compiled")
    message = str(caught[0].message)
    assert "python_lag" in message and "update" in message
    assert "import" in message.lower() and "\n" not in message
    assert response.backend == "compiled"
    exact = ct.forced_response(ct.ss(-1.0, 1.0, 1.0, 0.0), T, U)
    assert relative_error(response.outputs, exact.outputs) < 1e-7


def test_an_output_that_reads_its_state_only_closes_no_loop():
    """A dynamic leaf whose outfcn reads x only: its feedthrough, probed,
    is none, so a feedback around it runs."""
    lag = ct.nlsys(lambda t, x, u, p: -x + u, lambda t, x, u, p: 2.0 * x,
                   inputs=["e"], outputs=["y"], states=["s"], name="lag")
    gain = ct.nlsys(None, lambda t, x, u, p: -0.5 * u, inputs=["y"],
                    outputs=["e"], name="gain")
    loop = ct.interconnect([lag, gain], inplist=[], outlist=["lag.y"],
                           outputs=["y"])
    T = np.linspace(0.0, 2.0, 201)
    response = mrdamper.simulate(loop, T, 0.0, X0=1.0, backend="compiled")
    assert relative_error(response.outputs, 2.0 * np.exp(-2.0 * T)) < 1e-8


# -- bad input -----------------------------------------------------------------

@pytest.fixture
def no_integration(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("integrated before the input was checked")
    monkeypatch.setattr(responses, "scenario_chunks", refuse)


def _raising_output(t, x, u, params):
    raise RuntimeError("a sensor model that is not finished")


@pytest.mark.parametrize("arguments, message", [
    ({"U": np.zeros((2, 10))}, r"U must be .* \(2, 201\)"),
    ({"U": np.zeros(201)}, r"U must be .*got shape \(201,\)"),
    ({"T": np.r_[0.0, 0.2, 0.1, 0.3]}, r"T must be strictly increasing"),
    ({"params": {"stiffness": 1.0}}, r"params: 'stiffness' is a parameter "
                                     r"of no block"),
    ({"X0": [0.0, 1.0]}, r"X0 must be .* 4 initial states"),
    ({"hold": "cubic"}, r"hold must be one of linear, zoh"),
])
def test_bad_input_is_refused_before_the_run(no_integration, arguments,
                                             message):
    call = {"T": np.linspace(0.0, 1.0, 201), "U": 0.0, **arguments}
    with pytest.raises(ValueError, match=message):
        mrdamper.simulate(shear_building(), **call)


def test_a_leaf_raising_on_its_first_call_is_named(no_integration):
    sensor = ct.nlsys(None, _raising_output, inputs=["q1"], outputs=["m"],
                      name="sensor")
    system = ct.interconnect([shear_building(), sensor],
                             inplist=["building.ag", "building.F"],
                             inputs=["ag", "F"], outlist=["sensor.m"],
                             outputs=["m"], check_unused=False)
    with pytest.raises(ValueError, match=r"sensor: its output function "
                                         r"raises on the first call"):
        mrdamper.simulate(system, np.linspace(0.0, 1.0, 11))


# -- import ---------------------------------------------------------------------

def test_import_mrdamper_stays_light():
    code = ("import sys, mrdamper; "
            "print(any(m.startswith(('mrdamper.engine', 'numba', 'scipy'))"
            " for m in sys.modules)); "
            "print(mrdamper.simulate.__module__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True,
                         text=True, check=True).stdout.split()
    assert out == ["False", "mrdamper.engine.responses"]


def test_the_documented_damper_outputs_are_what_the_page_says(tmp_path):
    """docs/python-api.md's first example, pasted with each commented
    ``output_labels`` line printed: F alone, then the named signals, then
    every one."""
    import re
    from pathlib import Path
    page = (Path(__file__).resolve().parents[1] / "docs" / "python-api.md"
            ).read_text(encoding="utf-8")
    section = page[page.index("## The dampers as blocks"):]
    code = re.search(r"```python\n(.*?)```", section, flags=re.S).group(1)
    printed = re.sub(r"^(\S.*output_labels)(\s+#.*)$", r"print(\1)\2", code,
                     flags=re.M)
    done = subprocess.run([sys.executable, "-c", printed], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[:3] == [
        "['F']", "['F', 'z']", "['F', 'u', 'z', 'alpha', 'c0', 'k0']"]


def test_the_documented_example_runs(tmp_path):
    """docs/python-api.md's example of a user's diagram, as pasted."""
    import re
    from pathlib import Path
    page = (Path(__file__).resolve().parents[1] / "docs" / "python-api.md"
            ).read_text(encoding="utf-8")
    section = page[page.index("## Your own diagram"):]
    code = re.search(r"```python\n(.*?)```", section, flags=re.S).group(1)
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    backend, force = done.stdout.split()
    assert backend == "compiled" and float(force) > 0.0


# -- the worked example (examples/shear_building.py, docs/structures.md) -----

def test_the_worked_example_runs_as_a_user_runs_it(tmp_path):
    """The script on a short record: its four runs printed, the damper's
    force growing from 0 A to 5 A and lowering floor 1's peak drift, and
    the clipped-optimal run logged to Rerun."""
    script = Path(__file__).resolve().parents[1] / "examples" / \
        "shear_building.py"
    done = subprocess.run([sys.executable, str(script), "--duration", "1.5",
                           "--rrd", str(tmp_path / "run.rrd")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rows = {line[:16].strip(): line[16:].split()
            for line in done.stdout.splitlines()[1:5]}
    assert list(rows) == ["no damper", "passive 0 A", "passive 5 A",
                          "clipped-optimal"], done.stdout
    drift = {k: float(v[0]) for k, v in rows.items()}
    force = {k: float(v[3]) for k, v in rows.items()}
    assert force["no damper"] == 0 < force["passive 0 A"] < force[
        "passive 5 A"]
    assert drift["passive 5 A"] < drift["passive 0 A"] < drift["no damper"]
    assert (tmp_path / "run.rrd").stat().st_size > 10_000
    bad = subprocess.run([sys.executable, str(script), "--duration", "-1"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "--duration" in bad.stderr


def test_the_clipped_optimal_building_matches_python_control():
    """The example's clipped-optimal structure (the user's LQR as a static
    ct.ss, the project's clipped law and damper) on the engine against
    input_output_response (LSODA, rtol 1e-8) on peak drift and force."""
    from shear_building import clipped_optimal_structure
    structure = clipped_optimal_structure()
    T, ag = ground_motion(1.0)
    response = mrdamper.simulate(structure, T, ag, backend="compiled")
    assert response.backend == "compiled"
    reference = ct.input_output_response(
        structure, T, ag, solve_ivp_method="LSODA",
        solve_ivp_kwargs={"rtol": 1e-8, "atol": 1e-10})
    for name in ("q1", "F"):
        assert np.max(np.abs(response.outputs[name])) == pytest.approx(
            np.max(np.abs(reference.outputs[name])), rel=1e-3), name
