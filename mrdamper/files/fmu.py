"""A third-party FMU read and run under a run's inputs through FMPy
(``compare --reference model.fmu``, :func:`read_fmu`, :func:`run_fmu`).
The project's own FMU is written by :mod:`mrdamper.files.fmu_export`.
"""

import os
import zipfile
from dataclasses import dataclass

import numpy as np

from mrdamper.constants.errors import InputError, one_line
from mrdamper.constants.units import SIGNALS


# -- a third-party FMU as a reference -----------------------------------------


class FmuError(InputError):
    """An FMU that cannot be run here, or not under the run: one line
    naming the file."""


@dataclass(frozen=True)
class ModelFmu:
    """An FMU read by :func:`read_fmu`: its real ``inputs`` and
    ``outputs`` (name -> unit, ``""`` for none) and the interface it is
    run through (``"ModelExchange"`` where it has one, else
    ``"CoSimulation"``)."""
    path: str
    inputs: dict
    outputs: dict
    interface: str


def is_fmu(path):
    """Whether ``path`` names an FMU: a ``.fmu`` file, or a zip archive
    with a model description."""
    path = os.fspath(path)
    if path.lower().endswith(".fmu"):
        return True
    try:
        with zipfile.ZipFile(path) as archive:
            return "modelDescription.xml" in archive.namelist()
    except (OSError, zipfile.BadZipFile):
        return False


def _unit(variable):
    return (variable.unit or (variable.declaredType.unit
                              if variable.declaredType is not None else None)
            or "")


def read_fmu(path):
    """Check that the FMU at ``path`` can be run here and read its real
    inputs and outputs.

    Raises
    ------
    FmuError
        A file that is not a zip archive or has no model description, a
        model description that does not parse, an FMU with no binary for
        this platform, or with neither interface, or without real outputs.
    """
    import fmpy
    from fmpy import read_model_description, supported_platforms
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FmuError(f"{path}: no such file")
    if not zipfile.is_zipfile(path):
        raise FmuError(f"{path}: not an FMU: not a zip archive (an FMU is a "
                       f"zip holding modelDescription.xml)")
    with zipfile.ZipFile(path) as archive:
        if "modelDescription.xml" not in archive.namelist():
            raise FmuError(f"{path}: not an FMU: the archive holds no "
                           f"modelDescription.xml")
    try:
        description = read_model_description(path, validate=False)
    except Exception as err:            # lxml's and FMPy's own errors
        raise FmuError(f"{path}: its modelDescription.xml does not parse: "
                       f"{one_line(err)}") from None
    found = supported_platforms(path)
    platforms = [p for p in found if p != "c-code"]
    if fmpy.platform not in platforms:
        carried = ", ".join(platforms) or "no binary"
        if "c-code" in found:
            carried += (", and C sources: compile them first, with "
                        "fmpy.util.compile_platform_binary")
        raise FmuError(f"{path}: built for another platform: no binary for "
                       f"{fmpy.platform} (it has {carried})")
    # model exchange where there is one: the inputs then follow the run's
    # between its samples and CVode integrates at the run's tolerance,
    # without a co-simulation's hold over each step
    interface = ("ModelExchange" if description.modelExchange is not None
                 else "CoSimulation" if description.coSimulation is not None
                 else None)
    if interface is None:
        raise FmuError(f"{path}: neither co-simulation nor model exchange")
    real = [v for v in description.modelVariables
            if v.type in ("Real", "Float64", "Float32")]
    inputs = {v.name: _unit(v) for v in real if v.causality == "input"}
    outputs = {v.name: _unit(v) for v in real if v.causality == "output"}
    if not outputs:
        raise FmuError(f"{path}: the FMU has no real outputs to compare")
    return ModelFmu(path, inputs, outputs, interface)


def fmu_drive(fmu, names, needed, mapping):
    """Which signal of the run drives each FMU input: FMU input -> (our
    name, factor to divide by). By ``mapping`` (our name -> FMU name)
    where given, else by name, case-insensitively.

    Parameters
    ----------
    names : list of str
        The run's signals.
    needed : list of str
        The run's inputs the FMU must take (the damper's x, xdot, i).

    Raises
    ------
    FmuError
        An input the run needs that the FMU does not take, or an FMU input
        no signal of the run supplies.
    """
    from mrdamper.files.comparison import unit_factor
    by_theirs = {theirs.lower(): ours for ours, theirs in mapping.items()}
    lower = {n.lower(): n for n in names}
    drive = {}
    for theirs, unit in fmu.inputs.items():
        ours = by_theirs.get(theirs.lower()) or lower.get(theirs.lower())
        if ours is None:
            raise FmuError(f"{fmu.path}: its input {theirs!r} is no signal of "
                           f"the run ({', '.join(names)}); name the one that "
                           f"drives it with --map OURS={theirs}")
        try:
            factor = unit_factor(unit, SIGNALS.get(ours, ("", ""))[1],
                                 f"{fmu.path}: input {theirs!r}")
        except InputError as err:
            raise FmuError(str(err)) from None
        drive[theirs] = (ours, 1.0 if factor is None else factor)
    driven = {ours for ours, _ in drive.values()}
    missing = [n for n in needed if n not in driven]
    if missing:
        raise FmuError(
            f"{fmu.path}: the FMU has no input for the run's {missing[0]} "
            f"(its inputs: {', '.join(fmu.inputs) or 'none'}); name it with "
            f"--map {missing[0]}=NAME")
    return drive


def run_fmu(fmu, times, signals, drive, tolerance=None):
    """The FMU's outputs (a list of :class:`mrdamper.files.comparison.Signal`
    in the FMU's units) over ``times`` (uniform, from the run), its inputs
    the run's ``signals`` (name -> values at ``times``) as ``drive``
    (:func:`fmu_drive`) says, through FMPy (a co-simulation's inputs held
    over each communication step of the run's output interval; a model
    exchange FMU integrated by FMPy's CVode at relative ``tolerance``,
    its inputs interpolated linearly). What FMPy prints (a warning for
    each input of another type left at its start value) is kept off the
    command's output."""
    import contextlib
    import io
    from fmpy import simulate_fmu
    from mrdamper.files.comparison import Signal
    times = np.asarray(times, dtype=float)
    columns = [("time", times)] + [
        (theirs, np.asarray(signals[ours], dtype=float) / factor)
        for theirs, (ours, factor) in drive.items()]
    table = np.zeros(len(times), dtype=[(n, float) for n, _ in columns])
    for name, values in columns:
        table[name] = values
    step = float(times[1] - times[0])
    if fmu.interface == "ModelExchange":
        functions = {theirs: (lambda t, v=values: np.interp(t, times, v))
                     for theirs, values in columns[1:]}
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                when, rows = model_exchange(
                    fmu.path, functions, float(times[-1] - times[0]),
                    rtol=tolerance or 1e-8, interval=step,
                    outputs=list(fmu.outputs))
        except Exception as err:            # the FMU's own failure
            raise FmuError(f"{fmu.path}: the FMU failed under the run's "
                           f"inputs: {one_line(err)}") from None
        return [Signal(name, when + times[0], rows[k], unit,
                       f"{fmu.path}:{name}")
                for k, (name, unit) in enumerate(fmu.outputs.items())]
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            result = simulate_fmu(fmu.path, start_time=float(times[0]),
                                  stop_time=float(times[-1]),
                                  relative_tolerance=tolerance,
                                  output_interval=step, step_size=step,
                                  fmi_type=fmu.interface,
                                  input=table if drive else None,
                                  output=list(fmu.outputs), validate=False)
    except Exception as err:            # the FMU's own failure
        raise FmuError(f"{fmu.path}: the FMU failed under the run's inputs: "
                       f"{one_line(err)}") from None
    return [Signal(name, np.asarray(result["time"], dtype=float),
                   np.asarray(result[name], dtype=float), unit,
                   f"{fmu.path}:{name}")
            for name, unit in fmu.outputs.items()]


def model_exchange(path, inputs, stop, rtol=1e-8, interval=1e-3,
                   outputs=("F",), params=None):
    """Outputs of the model exchange FMU at ``path`` at every ``interval``
    over [0, ``stop``], its inputs ``inputs`` (name -> function of t) set
    at every time CVode asks for derivatives or roots, integrated by FMPy's
    CVode at relative tolerance ``rtol`` (absolute ``rtol`` times each
    state's nominal, FMPy's choice); every state event handled as FMI 2.0
    asks (event mode, new discrete states, continuous mode, the solver
    restarted). FMPy's own ``simulate_fmu`` sets a model exchange FMU's
    inputs only where CVode evaluates the root functions and at the output
    points, so its derivatives see stale inputs in between (with an event
    indicator on an input, CVode then stalls at the reversal). Returns the
    times and the outputs (one row each)."""
    import shutil
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Model
    from fmpy.sundials import CVodeSolver
    description = read_model_description(path)
    refs = {v.name: v.valueReference for v in description.modelVariables}
    unzipped = extract(path)
    try:
        fmu = FMU2Model(guid=description.guid, unzipDirectory=unzipped,
                        modelIdentifier=description.modelExchange
                        .modelIdentifier, instanceName="host")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        if params:
            fmu.setReal([refs[k] for k in params], list(params.values()))
        in_refs = [refs[name] for name in inputs]
        functions = list(inputs.values())

        def apply(t):
            fmu.setReal(in_refs, [float(f(t)) for f in functions])

        def set_time(t):
            fmu.setTime(t)
            apply(t)

        apply(0.0)          # fmi2SetTime is for event and continuous modes
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.newDiscreteStates()
        fmu.enterContinuousTimeMode()
        nx = description.numberOfContinuousStates
        nz = description.numberOfEventIndicators
        solver = CVodeSolver(
            set_time=set_time, startTime=0.0, maxStep=stop / 50.0,
            relativeTolerance=rtol, nx=nx, nz=nz,
            get_x=fmu.getContinuousStates, set_x=fmu.setContinuousStates,
            get_dx=fmu.getDerivatives, get_z=fmu.getEventIndicators,
            get_nominals=fmu.getNominalsOfContinuousStates, input=_NoInput())
        out_refs = [refs[name] for name in outputs]
        times = np.arange(0.0, stop + 0.5 * interval, interval)
        rows = [fmu.getReal(out_refs)]
        time = 0.0
        for goal in times[1:]:
            while time < goal and not np.isclose(time, goal, rtol=0,
                                                 atol=1e-12):
                event, _, time = solver.step(time, goal)
                set_time(time)
                if event:
                    fmu.enterEventMode()
                    fmu.newDiscreteStates()
                    fmu.enterContinuousTimeMode()
                    solver.reset(time)
            rows.append(fmu.getReal(out_refs))
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    return times, np.array(rows).T


class _NoInput:
    """FMPy's solver applies its ``input`` in the root function; the inputs
    here are applied by ``set_time`` instead."""

    def apply(self, *args, **kwargs):
        return None
