"""``mrdamper fmu``: the damper as a native FMI 2.0 FMU (model exchange
and co-simulation, C sources and binaries for linux64, win64 and
darwin64), checked as a host sees it, through FMPy alone: its model
description validated and read, model exchange integrated by CVode and
co-simulations driven step by step, each against the independent flat
equations (tests/flat_models.py), and the FMU run where neither mrdamper
nor a compiler can be found."""

import json
import os
import subprocess
import sys
import zipfile

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from cli_runner import mrdamper, mrdamper_here
from flat_models import flat_force, flat_force_located

from mrdamper.blocks.sources import sine_excitation
from mrdamper.diagrams.bouc_wen import bouc_wen_damper
from mrdamper.diagrams.modified_bouc_wen import modified_bouc_wen_damper
from mrdamper.diagrams.recorded import driven_damper
from mrdamper.constants import spencer1997
from mrdamper.constants.thesis import TABLE_3_1
from mrdamper.engine.runs import MODELS
from mrdamper.engine.simulation import Scenario, simulate

DAMPERS = {"bw": bouc_wen_damper, "mbw": modified_bouc_wen_damper}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """The FMUs ``mrdamper fmu`` writes: model -> path."""
    folder = tmp_path_factory.mktemp("fmu")
    made = {}
    for model in ("bw", "mbw"):
        path = folder / f"{model}.fmu"
        done = mrdamper("fmu", "--model", model, "--out", str(path))
        assert done.returncode == 0, done.stderr
        made[model] = path
    return made


def cosimulate(path, times, inputs, params=None):
    """Outputs F, z, u of the FMU at ``times``, the host setting
    ``inputs`` (name -> samples at ``times``) at each communication point
    and stepping to the next; ``params`` set before initialisation."""
    description = read_model_description(str(path))
    refs = {v.name: v.valueReference for v in description.modelVariables}
    fmu = FMU2Slave(guid=description.guid,
                    unzipDirectory=extract(str(path)),
                    modelIdentifier=description.coSimulation.modelIdentifier,
                    instanceName="test")
    fmu.instantiate()
    fmu.setupExperiment(startTime=times[0])
    for name, value in (params or {}).items():
        fmu.setReal([refs[name]], [value])
    names = list(inputs)

    def set_inputs(k):
        fmu.setReal([refs[n] for n in names], [inputs[n][k] for n in names])

    set_inputs(0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    wanted = [refs[n] for n in ("F", "z", "u")]
    rows = [fmu.getReal(wanted)]
    for k in range(len(times) - 1):
        fmu.doStep(currentCommunicationPoint=times[k],
                   communicationStepSize=times[k + 1] - times[k])
        set_inputs(k + 1)
        rows.append(fmu.getReal(wanted))
    fmu.terminate()
    fmu.freeInstance()
    return np.array(rows).T


def thesis_inputs(times, current=2.0):
    """The thesis's run sampled: x = sin t (m), xdot = cos t, ``current``."""
    return {"x": np.sin(times), "xdot": np.cos(times),
            "i": np.full(len(times), current)}


@pytest.mark.parametrize("model", ["bw", "mbw"])
def test_fmpy_finds_nothing_to_fault_in_the_model_description(fmus, model):
    assert validate_fmu(str(fmus[model])) == []


@pytest.mark.parametrize("model", ["bw", "mbw"])
def test_variables_carry_their_units_and_table_3_1_as_start(fmus, model):
    description = read_model_description(str(fmus[model]))
    variables = {v.name: v for v in description.modelVariables}
    causal = {c: sorted(n for n, v in variables.items() if v.causality == c)
              for c in ("input", "output", "parameter")}
    assert causal["input"] == ["i", "x", "xdot"]
    assert causal["output"] == ["F", "u", "z"]
    assert causal["parameter"] == sorted(TABLE_3_1[model])
    for name, value in TABLE_3_1[model].items():
        assert float(variables[name].start) == value, name
    units = {n: v.unit for n, v in variables.items()}
    assert (units["x"], units["xdot"], units["i"], units["F"],
            units["u"]) == ("m", "m/s", "A", "N", "A")
    assert units["eta"] == "1/s" and units["c0b"] == "N s/m/A"
    assert units["z"] is None and units["n"] is None
    defined = {u.name: u for u in description.unitDefinitions}
    newton = defined["N"].baseUnit
    assert (newton.kg, newton.m, newton.s, newton.A) == (1, 1, -2, 0)
    per_amp = defined["N s/m/A"].baseUnit
    assert (per_amp.kg, per_amp.m, per_amp.s, per_amp.A) == (1, 0, -1, -1)
    initial = [description.modelVariables.index(variables[n])
               for n in ("F", "z", "u")]
    derivatives = [description.modelVariables.index(d.variable)
                   for d in description.derivatives]
    assert len(derivatives) == description.numberOfContinuousStates == (
        2 if model == "bw" else 3)
    assert sorted(description.modelVariables.index(u.variable)
                  for u in description.initialUnknowns) == sorted(
        initial + derivatives)
    assert description.numberOfEventIndicators >= 1    # the reversal


def test_a_parameter_file_gives_the_start_values_and_the_command_unit(
        tmp_path):
    params = tmp_path / "fit.json"
    params.write_text(json.dumps({"model": "bw",
                                  "params": {"c0a": 99.5, "eta": 80.0}}))
    out = tmp_path / "fit.fmu"
    done = mrdamper("fmu", "--params", str(params), "--out", str(out))
    assert done.returncode == 0, done.stderr
    variables = {v.name: v for v in
                 read_model_description(str(out)).modelVariables}
    assert float(variables["c0a"].start) == 99.5
    assert float(variables["eta"].start) == 80.0
    assert float(variables["c0b"].start) == TABLE_3_1["bw"]["c0b"]
    published = tmp_path / "spencer.fmu"
    done = mrdamper("fmu", "--params", spencer1997.NAME, "--out",
                    str(published))
    assert done.returncode == 0, done.stderr
    description = read_model_description(str(published))
    variables = {v.name: v for v in description.modelVariables}
    assert variables["i"].unit == "V" and variables["u"].unit == "V"
    assert variables["c0b"].unit == "N s/m/V"
    for name, value in spencer1997.MODIFIED_BOUC_WEN.items():
        assert float(variables[name].start) == value, name
    assert validate_fmu(str(published)) == []


@pytest.mark.parametrize("model", ["bw", "mbw"])
def test_model_exchange_under_cvode_is_the_flat_equations(fmus, model):
    """The thesis's run (x = sin t, 2 A) over 2 s, model exchange
    integrated by FMPy's CVode at rtol 1e-8 (the inputs set at every
    evaluation: mrdamper.files.fmu.model_exchange), against
    the flat equations at 1e-12: within 0.05 N (measured 5e-5 N for bw),
    through the velocity reversal at pi / 2."""
    from mrdamper.files.fmu import model_exchange
    times, (F,) = model_exchange(fmus[model], {
        "x": np.sin, "xdot": np.cos, "i": lambda t: 2.0}, 2.0, rtol=1e-8)
    reference = flat_force(model, 2.0, 1.0, 1.0, times)
    assert np.max(np.abs(F - reference)) < 0.05
    assert np.ptp(reference) > 500.0             # a real run, not a rest


@pytest.mark.parametrize("model", ["bw", "mbw"])
def test_cosimulation_at_1_ms_is_the_flat_equations(fmus, model):
    """The same run co-simulated at 1 ms steps (inputs set at each
    communication point): within 1 N of the flat equations."""
    times = np.linspace(0.0, 2.0, 2001)
    ours = cosimulate(fmus[model], times, thesis_inputs(times))
    reference = flat_force(model, 2.0, 1.0, 1.0, times)
    assert np.max(np.abs(ours[0] - reference)) < 1.0


def test_a_stepped_current_is_followed_at_its_communication_point(fmus):
    """A current stepped 0 -> 2 -> 5 A at communication points (10 ms):
    held, so u rises after each step as the filter of Eq 2.4, and F is the
    flat equations' under the same steps within 1 N."""
    times = np.linspace(0.0, 3.0, 301)
    inputs = thesis_inputs(times)
    inputs["i"] = np.select([times < 1.0, times < 2.0], [0.0, 2.0], 5.0)
    ours = cosimulate(fmus["mbw"], times, inputs)
    eta = TABLE_3_1["mbw"]["eta"]
    k = int(np.searchsorted(times, 1.05))        # 50 ms after the step
    expected = 2.0 * (1 - np.exp(-eta * (times[k] - 1.0)))
    assert ours[2][k] == pytest.approx(expected, rel=1e-6)
    reference, _ = flat_force_located(
        "mbw", times, lambda t: (np.sin(t), np.cos(t)),
        lambda t: 0.0 if t < 1.0 else 2.0 if t < 2.0 else 5.0, [1.0, 2.0])
    assert np.max(np.abs(ours[0] - reference)) < 1.0


def test_the_cosimulation_error_falls_faster_than_the_step(fmus):
    """Against the flat equations, halving the communication step divides
    the error by more than 2 (measured 2.3 and 3.0 from 31 ms; held
    inputs only halve it), and at 31 ms it is below 0.5 N (held inputs:
    about 160 N): the motion inputs are extrapolated over a step."""
    errors = []
    for count in (201, 401, 801):
        times = np.linspace(0.0, 2 * np.pi, count)
        ours = cosimulate(fmus["bw"], times, thesis_inputs(times))
        errors.append(np.max(np.abs(
            ours[0] - flat_force("bw", 2.0, 1.0, 1.0, times))))
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert errors[0] < 0.5 and all(r > 2.0 for r in ratios), (errors,
                                                              ratios)


def test_the_output_at_t_0_is_the_initial_output(fmus):
    """At rest (z = 0, u = 0) with x(0) = 0 and xdot(0) = 1 m/s, Eq 2.1
    gives F = c0a xdot + k0a (x - x0) = c0a, as FMPy's own loop reads it."""
    times = np.linspace(0.0, 0.1, 11)
    signals = np.array(list(zip(times, *thesis_inputs(times).values())),
                       dtype=[("time", float), ("x", float),
                              ("xdot", float), ("i", float)])
    result = fmpy.simulate_fmu(str(fmus["bw"]), stop_time=0.1,
                               output_interval=0.01, input=signals,
                               output=["F", "z", "u"])
    table = TABLE_3_1["bw"]
    assert result["F"][0] == pytest.approx(table["c0a"] - table["k0a"]
                                           * table["x0"], rel=1e-12)
    assert result["z"][0] == 0.0 and result["u"][0] == 0.0
    assert result["F"][-1] > 300.0


@pytest.mark.parametrize("args, message", [
    (["--model", "bw", "--out", "damper.zip"], "expected a file name ending"),
    (["--model", "tanh", "--out", "d.fmu"], "invalid choice: 'tanh'"),
    (["--model", "bw", "--out", "missing/d.fmu"], "does not exist"),
    (["--params", "missing.json", "--out", "d.fmu"], "missing.json"),
    (["--model", "bw", "--platforms", "win32", "--out", "d.fmu"],
     "win32: no toolchain here builds it; this machine builds linux64"),
])
def test_bad_requests_are_one_line_and_write_nothing(tmp_path, args,
                                                     message):
    done = mrdamper_here("fmu", *args, cwd=tmp_path)
    err = done.stderr
    assert done.returncode == 2
    assert message in err and len(err.strip().splitlines()) == 1, err
    assert not list(tmp_path.glob("*.fmu")) and not list(
        tmp_path.glob("*.zip"))


MAGIC = {"linux64": (b"\x7fELF", ".so"), "win64": (b"MZ", ".dll"),
         "darwin64": (b"\xcf\xfa\xed\xfe", ".dylib")}


def test_the_fmu_holds_its_c_sources_and_a_binary_per_platform(fmus):
    """sources/ (the interface, the printed diagram, the FMI headers) and
    a binary for linux64, win64 and darwin64, each of its platform's
    format and exporting the FMI functions, none naming Python."""
    with zipfile.ZipFile(fmus["mbw"]) as archive:
        names = set(archive.namelist())
        assert {"modelDescription.xml", "sources/fmi2.c", "sources/model.c",
                "sources/fmi2Functions.h"} <= names
        model_c = archive.read("sources/model.c").decode()
        for platform, (magic, suffix) in MAGIC.items():
            binary = archive.read(f"binaries/{platform}/mrdamper_mbw{suffix}")
            assert binary.startswith(magic), platform
            assert b"fmi2DoStep" in binary and b"fmi2GetDerivatives" in binary
            assert b"python" not in binary.lower(), platform
    assert "k_hysteresis_rate" in model_c and "import" not in model_c


def test_the_fmu_runs_where_there_is_no_mrdamper_and_no_compiler(fmus,
                                                                 tmp_path):
    """A host with FMPy alone: mrdamper, pythonfmu and numba cannot be
    imported and no compiler is on PATH; FMPy validates the FMU, and its
    co-simulation gives the force this process gets from it."""
    code = (
        "import sys, json\n"
        "for name in ('mrdamper', 'pythonfmu', 'numba', 'ziglang'):\n"
        "    sys.modules[name] = None\n"
        "import numpy as np, fmpy\n"
        "from fmpy.validation import validate_fmu\n"
        "t = np.linspace(0, 1, 1001)\n"
        "table = np.array(list(zip(t, np.sin(t), np.cos(t), 2 + 0 * t)),\n"
        "    dtype=[('time', float), ('x', float), ('xdot', float),\n"
        "           ('i', float)])\n"
        "r = fmpy.simulate_fmu(sys.argv[1], stop_time=1.0, step_size=1e-3,\n"
        "    output_interval=1e-3, input=table, output=['F'])\n"
        "print(json.dumps([validate_fmu(sys.argv[1]), r['F'].tolist()]))\n")
    bare = str(tmp_path / "bin")
    os.mkdir(bare)
    done = subprocess.run([sys.executable, "-c", code, str(fmus["bw"])],
                          capture_output=True, text=True, timeout=300,
                          cwd=tmp_path, env={"PATH": bare,
                                             "HOME": str(tmp_path)})
    assert done.returncode == 0, done.stderr
    problems, force = json.loads(done.stdout)
    assert problems == []
    t = np.linspace(0, 1, 1001)
    reference = flat_force("bw", 2.0, 1.0, 1.0, t)
    assert len(force) == 1001
    assert np.max(np.abs(np.array(force) - reference)) < 1.0


def test_a_path_that_cannot_be_written_is_refused_before_any_build(tmp_path):
    """A folder that is a file: one line naming --out, nothing built."""
    (tmp_path / "notes.txt").write_text("a file")
    done = mrdamper_here("fmu", "--model", "bw", "--out",
                         str(tmp_path / "notes.txt" / "d.fmu"), cwd=tmp_path)
    assert done.returncode == 2
    assert "argument --out" in done.stderr and len(
        done.stderr.strip().splitlines()) == 1, done.stderr
    assert not list(tmp_path.rglob("*.fmu"))


def users_structure(damper=None):
    """The example's two-storey building (a ``ct.ss`` with feedthrough)
    with the Bouc-Wen damper between the ground and floor 1."""
    import control as ct
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).parents[1]
                           / "examples"))
    from shear_building import shear_building
    return ct.interconnect(
        [shear_building(), damper or bouc_wen_damper()],
        connections=[["building.F", "bouc_wen_damper.F"],
                     ["bouc_wen_damper.x", "building.q1"],
                     ["bouc_wen_damper.xdot", "building.v1"]],
        inplist=["building.ag", "bouc_wen_damper.i"], inputs=["ag", "i"],
        outlist=["building.q1", "bouc_wen_damper.F"], outputs=["q1", "F"],
        check_unused=False, name="structure")


def test_a_users_building_with_the_damper_is_an_fmu(tmp_path):
    """mrdamper.fmu of the user's StateSpace building with the damper:
    validated by FMPy, and its model exchange (CVode, rtol 1e-8) under a
    ground motion of 1.5 Hz at 1 A over 1 s is
    control.input_output_response's (LSODA, rtol 1e-9) to 1e-5 of the peak
    drift and 1e-4 of the peak force (measured 7.7e-6 and 1.9e-5)."""
    import control as ct
    import mrdamper
    from mrdamper.files.fmu import model_exchange
    structure = users_structure()
    path = tmp_path / "structure.fmu"
    assert mrdamper.fmu(structure, path, platforms=["linux64"]) == [
        "linux64"]
    assert validate_fmu(str(path)) == []

    def ground(t):
        return 3.0 * np.sin(2 * np.pi * 1.5 * t)

    times, (q1, F) = model_exchange(path, {"ag": ground, "i": lambda t: 1.0},
                                    1.0, rtol=1e-8, outputs=("q1", "F"))
    reference = ct.input_output_response(        # 12 s; the FMU takes 0.1 s
        structure, times, [ground(times), np.ones_like(times)],
        solve_ivp_method="LSODA",
        solve_ivp_kwargs={"rtol": 1e-9, "atol": 1e-12})
    drift, force = reference.outputs
    assert np.max(np.abs(q1 - drift)) < 1e-5 * np.max(np.abs(drift))
    assert np.max(np.abs(F - force)) < 1e-4 * np.max(np.abs(force))
    assert np.max(np.abs(force)) > 50.0


def test_a_diagram_that_cannot_be_an_fmu_is_refused_before_writing(
        tmp_path):
    """A user's NonlinearIOSystem leaf (named), a platform no toolchain
    builds (those it can listed) and a folder that does not exist: one
    ValueError each, and no file."""
    import control as ct
    import mrdamper
    law = ct.nlsys(lambda t, x, u, p: -x, lambda t, x, u, p: x, states=1,
                   inputs=0, outputs=["i"], name="my_law")
    damper = ct.interconnect(
        [law, bouc_wen_damper()], inplist=["bouc_wen_damper.x",
                                           "bouc_wen_damper.xdot"],
        inputs=["x", "xdot"], outlist=["bouc_wen_damper.F"], outputs=["F"])
    with pytest.raises(ValueError, match="my_law: a NonlinearIOSystem of "
                                         "your own"):
        mrdamper.fmu(damper, tmp_path / "a.fmu", platforms=["linux64"])
    with pytest.raises(ValueError, match="win32: no toolchain here builds "
                                         "it; this machine builds"):
        mrdamper.fmu(bouc_wen_damper(), tmp_path / "b.fmu",
                     platforms=["win32"])
    with pytest.raises(ValueError, match="does not exist"):
        mrdamper.fmu(bouc_wen_damper(), tmp_path / "no" / "c.fmu")
    assert not list(tmp_path.rglob("*.fmu"))


# --- compare --reference model.fmu -------------------------------------------


def edited_fmu(source, target, edit=None, drop=()):
    """A copy of the FMU ``source`` at ``target``, its model description
    passed through ``edit`` (text -> text) and the members ``drop`` names
    (prefixes) left out."""
    with zipfile.ZipFile(source) as old, zipfile.ZipFile(target, "w") as new:
        for item in old.infolist():
            if any(item.filename.startswith(d) for d in drop):
                continue
            data = old.read(item)
            if item.filename == "modelDescription.xml" and edit:
                data = edit(data.decode()).encode()
            new.writestr(item, data)
    return target


def renamed(text, old, new):
    return text.replace(f'name="{old}"', f'name="{new}"')


def test_compare_runs_an_fmu_under_the_run_s_inputs(fmus, tmp_path):
    """Our bw FMU against the bw run, x = sin t at 2 A, at the run's 1 ms
    (FMPy's own co-simulation loop): within 1 N."""
    done = mrdamper("compare", "--reference", str(fmus["bw"]), "--current",
                    "2", "--duration", "2", "--abs-tol", "F=8,z=0.08,u=1e-6",
                    "--out", str(tmp_path / "same"), "--json-only",
                    cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "inputs x <- x, xdot <- xdot, i <- i" in done.stderr
    found = json.loads((tmp_path / "same" / "compare.json").read_text())
    signals = {s["name"]: s for s in found["signals"]}
    assert sorted(signals) == ["F", "u", "z"]
    assert signals["F"]["max_abs_difference"] < 1.0


def test_compare_maps_the_fmu_s_inputs_and_outputs_by_name(fmus, tmp_path):
    fmu = edited_fmu(fmus["bw"], tmp_path / "named.fmu",
                     lambda t: renamed(renamed(t, "xdot", "speed"), "F",
                                       "force"))
    args = ["compare", "--reference", str(fmu), "--current", "2",
            "--duration", "0.5", "--signals", "F", "--abs-tol", "8",
            "--out", str(tmp_path / "out"), "--json-only"]
    refused = mrdamper_here(*args, cwd=tmp_path)
    assert refused.returncode == 2
    assert "its input 'speed' is no signal of the run" in refused.stderr
    assert "--map OURS=speed" in refused.stderr
    done = mrdamper(*args, "--map", "xdot=speed", "--map", "F=force",
                    cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "speed <- xdot" in done.stderr


def not_an_input(text, name):
    head, rest = text.split(f'name="{name}"', 1)
    return head + f'name="{name}"' + rest.replace('causality="input"',
                                                  'causality="local"', 1)


@pytest.mark.parametrize("make, message", [
    (lambda src, dst: (dst.write_text("not a zip"), dst)[1],
     "not an FMU: not a zip archive"),
    (lambda src, dst: edited_fmu(src, dst, lambda t: t[:len(t) // 2]),
     "its modelDescription.xml does not parse"),
    (lambda src, dst: edited_fmu(src, dst, lambda t: not_an_input(t, "xdot")),
     "the FMU has no input for the run's xdot (its inputs: x, i)"),
    (lambda src, dst: edited_fmu(src, dst, drop=("binaries/linux64",)),
     "built for another platform: no binary for linux64 (it has darwin64, "
     "win64, and C sources"),
])
def test_an_fmu_that_cannot_run_is_refused_in_one_line(fmus, tmp_path, make,
                                                       message):
    fmu = make(fmus["bw"], tmp_path / "bad.fmu")
    done = mrdamper_here("compare", "--reference", str(fmu), "--current",
                         "2", "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert message in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert not (tmp_path / "out").exists()


def test_a_parameter_set_before_initialisation_is_the_one_run(fmus):
    """c0a set through FMI to 200 N s/m: at t = 0 (z = 0, u = 0, xdot = 1)
    F = 200 N, and the run differs from Table 3.1's."""
    times = np.linspace(0.0, 0.5, 51)
    table = cosimulate(fmus["bw"], times, thesis_inputs(times))
    changed = cosimulate(fmus["bw"], times, thesis_inputs(times),
                         params={"c0a": 200.0})
    assert changed[0][0] == pytest.approx(200.0, rel=1e-12)
    assert table[0][0] == pytest.approx(TABLE_3_1["bw"]["c0a"], rel=1e-12)
    assert np.max(np.abs(changed[0] - table[0])) > 10.0


# --- a model-exchange FMU: tests/fixtures/viscous_damper ----------------------

VISCOUS = (__import__("pathlib").Path(__file__).parent / "fixtures"
           / "viscous_damper" / "ViscousDamper.fmu")


def viscous_force(t, current=2.0, c0a=105.4, c0b=131.6, eta=100.0):
    """The fixture's F (N) under x = sin t and a constant current from
    rest: u = i (1 - exp(-eta t)), F = (c0a + c0b u) cos t."""
    u = current * (1 - np.exp(-eta * t))
    return u, (c0a + c0b * u) * np.cos(t)


def test_a_model_exchange_fmu_is_integrated_at_the_run_s_tolerance():
    """The fixture through :func:`run_fmu` (model exchange, CVode at
    1e-10) against its closed form; its F, declared in kN, read as kN."""
    from mrdamper.files.fmu import fmu_drive, read_fmu, run_fmu
    fmu = read_fmu(VISCOUS)
    assert fmu.interface == "ModelExchange"
    assert fmu.outputs == {"u": "A", "F": "kN"}
    times = np.linspace(0.0, 1.0, 1001)
    drive = fmu_drive(fmu, ["x", "xdot", "i"], ["x", "xdot", "i"], {})
    found = {s.name: s for s in run_fmu(fmu, times, thesis_inputs(times),
                                        drive, tolerance=1e-10)}
    u, F = viscous_force(found["u"].t)
    assert np.max(np.abs(found["u"].values - u)) < 1e-7
    assert np.max(np.abs(1e3 * found["F"].values - F)) < 1e-4


def test_compare_with_a_model_exchange_fmu(tmp_path):
    """Our Bouc-Wen run's u is the fixture's (both Eq 2.4 at eta = 100):
    within tolerance; its F is not, and compare's largest difference is
    the one computed here from the closed form, the fixture's kN
    converted to N."""
    args = ["compare", "--reference", str(VISCOUS), "--current", "2",
            "--duration", "1", "--json-only"]
    done = mrdamper(*args, "--signals", "u", "--out", str(tmp_path / "u"),
                    cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "ModelExchange" in done.stderr
    done = mrdamper(*args, "--signals", "F", "--out", str(tmp_path / "F"),
                    cwd=tmp_path)
    assert done.returncode == 1, done.stdout + done.stderr
    (found,) = json.loads((tmp_path / "F" / "compare.json").read_text())[
        "signals"]
    run = simulate(MODELS["bw"](), Scenario(
        "bw", inputs={"i": 2.0}, duration=1.0, backend="python"))
    ours = run.outputs[list(run.output_labels).index("F")]
    expected = np.max(np.abs(ours - viscous_force(run.time)[1]))
    assert found["max_abs_difference"] == pytest.approx(expected, rel=1e-4)


def test_an_fmu_input_in_other_units_gets_the_run_s_signal_converted(
        tmp_path):
    """The fixture with x declared in mm and xdot in mm/s: the run's m and
    m/s are divided by 1e-3 on the way in; x declared in kN is refused."""
    from mrdamper.files.fmu import FmuError, fmu_drive, read_fmu

    def declared(text, name, unit):
        head, rest = text.split(f'name="{name}"', 1)
        old = rest.split('unit="', 1)[1].split('"', 1)[0]
        return head + f'name="{name}"' + rest.replace(
            f'unit="{old}"', f'unit="{unit}"', 1)

    mm = edited_fmu(VISCOUS, tmp_path / "mm.fmu", lambda t: declared(
        declared(t, "x", "mm"), "xdot", "mm/s"))
    drive = fmu_drive(read_fmu(mm), ["x", "xdot", "i"], ["x", "xdot", "i"],
                      {})
    assert drive == {"x": ("x", 1e-3), "xdot": ("xdot", 1e-3),
                     "i": ("i", 1.0)}
    force = edited_fmu(VISCOUS, tmp_path / "kN.fmu",
                       lambda t: declared(t, "x", "kN"))
    with pytest.raises(FmuError, match="input 'x'.*unit 'kN' is not a unit "
                                       "of the run's signal, which is in m"):
        fmu_drive(read_fmu(force), ["x", "xdot", "i"], ["x", "xdot", "i"],
                  {})


@pytest.mark.parametrize("model, fitted", [
    ("dahl", {"kx_a": 1500.0, "kw_b": 250.0, "rho": 450.0, "f0": -25.0}),
    ("tanh", {"ca": 1500.0, "alpha_b": 260.0, "f0": -60.0})])
def test_a_file_of_another_model_is_an_fmu_that_runs_as_simulate(
        tmp_path, model, fitted):
    """Every model exports: a file of the Dahl or the tanh model is an FMU
    whose inputs are its damper's, validated by FMPy, and co-simulated at
    1 ms under x = sin t, 1.5 A it gives the force of the same damper run
    continuously by simulate's Python backend within 1 N (the reference
    evaluates the blocks in Python, not the printed C)."""
    from mrdamper.constants.zoo import DEFAULTS
    from mrdamper.engine.runs import DAMPERS as ALL
    params = tmp_path / f"{model}.json"
    params.write_text(json.dumps({"model": model, "params": fitted}))
    out = tmp_path / f"{model}.fmu"
    done = mrdamper("fmu", "--params", str(params), "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert validate_fmu(str(out)) == []
    variables = {v.name: v for v in
                 read_model_description(str(out)).modelVariables}
    names = [s for s in ("x", "xdot", "i") if s in ALL[model]().input_labels]
    assert sorted(n for n, v in variables.items()
                  if v.causality == "input") == sorted(names)
    assert float(variables["f0"].start) == fitted["f0"]
    times = np.arange(0.0, 1.0 + 1e-9, 0.001)
    inputs = {n: thesis_inputs(times, 1.5)[n] for n in names}
    description = read_model_description(str(out))
    refs = {v.name: v.valueReference for v in description.modelVariables}
    fmu = FMU2Slave(guid=description.guid, unzipDirectory=extract(str(out)),
                    modelIdentifier=description.coSimulation.modelIdentifier,
                    instanceName="test")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([refs[n] for n in names], [inputs[n][0] for n in names])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    force = [fmu.getReal([refs["F"]])[0]]
    for k in range(len(times) - 1):
        fmu.doStep(currentCommunicationPoint=times[k],
                   communicationStepSize=times[k + 1] - times[k])
        fmu.setReal([refs[n] for n in names],
                    [inputs[n][k + 1] for n in names])
        force.append(fmu.getReal([refs["F"]])[0])
    fmu.terminate()
    fmu.freeInstance()
    response = simulate(
        driven_damper(ALL[model](), sine_excitation()),
        Scenario("continuous", duration=1.0, samples_per_second=1000,
                 backend="python", inputs={"i": 1.5},
                 params={**DEFAULTS[model], **fitted, "X": 1.0,
                         "omega": 1.0}))
    expected = response.outputs[list(response.output_labels).index("F")]
    assert np.max(np.abs(np.array(force) - expected)) < 1.0
    assert np.ptp(expected) > 100.0


