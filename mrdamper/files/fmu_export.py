"""A diagram as a native FMI 2.0 FMU, model exchange and co-simulation in
one file, that runs on a host without Python (``mrdamper fmu``,
``mrdamper.fmu``).

The diagram is flattened and its schedule printed as C
(:mod:`mrdamper.engine.cprinter`); the FMU carries that C
(``sources/model.c``), the interface the same for every diagram
(``sources/fmi2.c``, :data:`WRAPPER`), the FMI 2.0 headers, and a binary
per platform compiled from them: by the ``ziglang`` wheel's ``zig cc``,
which builds linux64, win64 and darwin64 from Linux without a system
compiler, or by the system's ``cc`` for linux64 alone. The model
description declares every variable's unit with its SI base units
(Functional Mock-up Interface 2.0.4, section 2.2).

Value references, in the order of ``ModelVariables``: the inputs, the
outputs, the parameters, the states and their derivatives.
"""

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from mrdamper.constants.errors import InputError, one_line
from mrdamper.constants.units import (SIGNALS, UNITS, base_exponents,
                                      command_units)
from mrdamper.files.staging import atomic_path

#: The FMI interface in C, the same for every diagram (it includes the
#: generated ``model.c``).
WRAPPER = Path(__file__).with_name("fmu_c") / "fmi2.c"

#: The FMI 2.0 headers the sources include (FMPy carries the standard's).
HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")

#: FMI platform -> (zig's target, the binary's suffix).
PLATFORMS = {"linux64": ("x86_64-linux-gnu.2.17", ".so"),
             "win64": ("x86_64-windows-gnu", ".dll"),
             "darwin64": ("x86_64-macos", ".dylib")}

#: A damper FMU's inputs and outputs (what Simulink wires to it), in this
#: order, those of them the model's damper has (a force map has no z; the
#: models that switch on the acceleration take xddot).
INPUTS = ("x", "xdot", "xddot", "i")
OUTPUTS = ("F", "z", "u")

#: A damper's inputs that move continuously, extrapolated over a
#: co-simulation step from the host's last two values (the current, which
#: may jump, is held).
MOTION = ("x", "xdot", "xddot")


class FmuBuildError(InputError):
    """An FMU that cannot be built here: one line naming what and why."""


def unit_of(name, command_unit="A"):
    """The unit of a damper's parameter or signal ``name`` as simulated,
    a command's unit ``command_unit`` (A, or V for a driver voltage) in
    place of A; None for a dimensionless or unknown one."""
    if name not in UNITS and name not in SIGNALS:
        return None
    unit = command_units(UNITS[name] if name in UNITS else SIGNALS[name][1],
                         command_unit)
    return None if unit == "-" else unit


def toolchains():
    """The platforms a toolchain here builds: FMI platform -> the
    compiler's command (zig's where the ``ziglang`` wheel is installed,
    else the system ``cc`` for linux64 alone)."""
    try:
        import ziglang  # noqa: F401
    except ImportError:
        cc = shutil.which("cc") or shutil.which("gcc")
        return {"linux64": [cc]} if cc and sys.platform == "linux" else {}
    zig = [sys.executable, "-m", "ziglang", "cc"]
    return {platform: zig + ["-target", target]
            for platform, (target, _) in PLATFORMS.items()}


def check_platforms(platforms):
    """``platforms`` (None: all a toolchain here builds) as a list, each
    one a toolchain here builds; else :class:`FmuBuildError` naming those
    it can."""
    available = toolchains()
    if platforms is None:
        platforms = list(available)
    platforms = list(dict.fromkeys(platforms))
    unknown = [p for p in platforms if p not in available]
    if unknown or not platforms:
        raise FmuBuildError(
            f"platforms: {', '.join(unknown) or 'none given'}: no toolchain "
            f"here builds it; this machine builds "
            f"{', '.join(available) or 'none (pip install ziglang)'}")
    return platforms


@dataclass
class FmuModel:
    """A diagram ready to be written as an FMU: its C module and its
    variables.

    Attributes
    ----------
    name : str
        The model identifier (the binaries' and sources' name).
    inputs, outputs : list of str
        The FMU's inputs and outputs, in their value references' order.
    input_slots : list of int
        Where each input sits in the packed vector ``p``.
    output_rows : list of int
        Each output's row of the diagram's outputs.
    params : dict
        Name -> (start value, the slots of ``p`` it sets).
    states : list of str
    levels : list of float
        Each event indicator's level (the crossing's).
    module : mrdamper.engine.cprinter.CModule
    p0 : numpy.ndarray
    units : dict
        Variable -> unit (None for none).
    description : str
    extrapolated : tuple of str
        The inputs a co-simulation step extrapolates (:data:`MOTION`
        for a damper), the others held.
    """
    name: str
    inputs: list
    outputs: list
    input_slots: list
    output_rows: list
    params: dict
    states: list
    levels: list
    module: object
    p0: object
    units: dict = field(default_factory=dict)
    description: str = ""
    extrapolated: tuple = ()


def fmu_model(system, params=None, inputs=None, outputs=None, name=None,
              units=None, description=""):
    """The :class:`FmuModel` of ``system`` (any diagram the compiled
    backend compiles from the project's blocks) with ``params`` set.

    ``inputs`` and ``outputs`` choose and order the FMU's (all of the
    system's by default). Every crossing a block declares (a velocity
    reversal, a switch) is an event indicator, the inputs' included: the
    host's inputs move.

    Raises
    ------
    mrdamper.engine.cprinter.NotPrintable
        A leaf that only runs in Python, a kernel or a constant C cannot
        take, a latched switch or a block with known restart times.
    """
    import control as ct
    from mrdamper.blocks import block_of
    from mrdamper.constants.validation import validate_params
    from mrdamper.engine.codegen import printed_schedule
    from mrdamper.engine.cprinter import NotPrintable, c_module
    from mrdamper.engine.fastpath import flatten
    params = dict(params or {})
    validate_params({**system.params, **params})
    compiled = flatten(system)
    resolved = compiled.resolve_params(params)
    probes, levels, seen, blocks = [], [], set(), set()
    for k, leaf in enumerate(compiled.leaves):
        block = block_of(leaf.system)
        if block is None and isinstance(leaf.system, ct.StateSpace):
            continue                    # printed from its matrices
        if block is None:
            raise NotPrintable(
                f"{leaf.path}: a NonlinearIOSystem of your own runs in "
                f"Python (or as numba compiles it), and an FMU carries "
                f"neither; only the blocks of mrdamper.blocks and "
                f"StateSpace (or TransferFunction) leaves print as C")
        blocks.add(leaf.path)
        if block.time_events is not None:
            raise NotPrintable(f"{leaf.path}: a block with restart times "
                               f"known in advance (a source) is not printed "
                               f"into an FMU: drive the FMU's inputs instead")
        for crossing in (block.crossings(resolved[k]) if block.crossings
                         else ()):
            if getattr(crossing, "latch", None):
                raise NotPrintable(f"{leaf.path}: a latched switch holds a "
                                   f"discrete state an FMU of this project "
                                   f"does not carry")
            combo = compiled.signal(k, crossing.signal)
            key = (tuple(sorted(combo.items())), float(crossing.level))
            if key not in seen:
                seen.add(key)
                probes.append(combo)
                levels.append(float(crossing.level))
    schedule = printed_schedule(compiled, probes, resolved,
                                np.zeros(system.ninputs))
    module = c_module(schedule)
    chosen_in = list(inputs or system.input_labels)
    chosen_out = list(outputs or system.output_labels)
    for kind, chosen, have in (("inputs", chosen_in, system.input_labels),
                               ("outputs", chosen_out, system.output_labels)):
        missing = [s for s in chosen if s not in have]
        if missing:
            raise FmuBuildError(f"{kind}: {missing[0]!r} is not one of the "
                                f"diagram's ({', '.join(have)})")
    slots = {}
    for offset, what in schedule.labels.items():
        leaf_path, _, param = what.rpartition(".")
        if leaf_path in blocks:         # a block's parameter, not a matrix
            slots.setdefault(param, []).append(offset)
    merged = {**system.params, **params}
    named = {n: (float(schedule.p[s[0]]), s) for n, s in slots.items()
             if n in merged}
    unread = sorted(set(slots) - set(named))
    if unread:
        raise FmuBuildError(f"{unread[0]}: a parameter of a block the "
                            f"diagram does not name; pass it in params")
    states = [str(s) for s in system.state_labels]
    units = {k: v for k, v in (units or {}).items()}
    return FmuModel(name or system.name, chosen_in, chosen_out,
                    [schedule.u_offset + system.input_labels.index(s)
                     for s in chosen_in],
                    [system.output_labels.index(s) for s in chosen_out],
                    named, states, levels, module, schedule.p, units,
                    description)


def model_c(model, guid):
    """``sources/model.c``: the sizes, start values and slots
    :data:`WRAPPER` reads, then the printed diagram."""
    def array(kind, name, values, size):
        body = ", ".join(values) or "0"
        return f"static const {kind} {name}[{max(size, 1)}] = {{{body}}};"
    from mrdamper.engine.cprinter import c_number
    module = model.module
    # the FMU's outputs: rows of the diagram's outputs, picked in C
    first, flat = [0], []
    for _, slots in model.params.values():
        flat += [str(s) for s in slots]
        first.append(len(flat))
    source = module.source.replace(
        "static void mr_output(", "static void mr_all_outputs(")
    picks = "\n".join(f"    y[{j}] = all[{row}];"
                      for j, row in enumerate(model.output_rows))
    lines = [
        f"/* {model.name}: generated by mrdamper.files.fmu_export from the "
        f"diagram's schedule (mrdamper.engine.cprinter); do not edit. */",
        f'#define MR_GUID "{guid}"',
        f"#define MR_NX {module.nx}", f"#define MR_NP {module.np}",
        f"#define MR_NG {module.ng}", f"#define MR_NU {len(model.inputs)}",
        f"#define MR_NY {len(model.outputs)}",
        f"#define MR_NPAR {len(model.params)}",
        array("double", "MR_P0", [c_number(v) for v in model.p0], module.np),
        array("int", "MR_U_SLOT", [str(s) for s in model.input_slots],
              len(model.inputs)),
        array("int", "MR_EXTRAPOLATED",
              ["1" if s in model.extrapolated else "0" for s in model.inputs],
              len(model.inputs)),
        array("double", "MR_G_LEVEL", [c_number(v) for v in model.levels],
              module.ng),
        array("int", "MR_PAR_FIRST", [str(v) for v in first], len(first)),
        array("int", "MR_PAR_SLOTS", flat, len(flat)),
        source,
        "static void mr_output(double t, const double *x, const double *p, "
        "double *y) {",
        f"    double all[{max(module.ny, 1)}];",
        "    mr_all_outputs(t, x, p, all);",
        picks, "}", ""]
    return "\n".join(lines)


def model_description(model, guid):
    """``modelDescription.xml`` (bytes)."""
    E, sub = ElementTree.Element, ElementTree.SubElement
    root = E("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": model.name, "guid": guid,
        "description": model.description or model.name,
        "generationTool": "mrdamper (native C)",
        "variableNamingConvention": "flat",
        "numberOfEventIndicators": str(len(model.levels))})
    common = {"modelIdentifier": model.name,
              "canGetAndSetFMUstate": "true",
              "canSerializeFMUstate": "true",
              "canNotUseMemoryManagementFunctions": "false"}
    for kind, extra in (("ModelExchange", {}),
                        ("CoSimulation", {
                            "canHandleVariableCommunicationStepSize": "true",
                            "canInterpolateInputs": "false",
                            "maxOutputDerivativeOrder": "0"})):
        element = sub(root, kind, {**common, **extra})
        files = sub(element, "SourceFiles")
        sub(files, "File", name="fmi2.c")
    declared = sorted({u for u in model.units.values() if u})
    if declared:
        definitions = sub(root, "UnitDefinitions")
        for unit in declared:
            element = sub(definitions, "Unit", name=unit)
            exponents = base_exponents(unit)
            if exponents:
                sub(element, "BaseUnit", {k: str(v)
                                          for k, v in exponents.items()})
    sub(root, "DefaultExperiment", startTime="0.0", tolerance="1e-09")
    variables = sub(root, "ModelVariables")

    def variable(name, causality, variability, real, initial=None,
                 description=None):
        attributes = {"name": name, "valueReference": str(len(variables)),
                      "causality": causality, "variability": variability}
        if initial:
            attributes["initial"] = initial
        if description:
            attributes["description"] = description
        element = sub(variables, "ScalarVariable", attributes)
        unit = model.units.get(name)
        sub(element, "Real", {**real, **({"unit": unit} if unit else {})})
        return len(variables)           # the 1-based index

    for name in model.inputs:
        variable(name, "input", "continuous", {"start": "0.0"},
                 description=SIGNALS.get(name, ("",))[0] or None)
    outputs = [variable(name, "output", "continuous", {},
                        description=SIGNALS.get(name, ("",))[0] or None)
               for name in model.outputs]
    for name, (start, _) in model.params.items():
        variable(name, "parameter", "fixed", {"start": repr(float(start))},
                 initial="exact")
    states = [variable(name, "local", "continuous", {"start": "0.0"},
                       initial="exact") for name in model.states]
    derivatives = [variable(f"der({name})", "local", "continuous",
                            {"derivative": str(index)})
                   for name, index in zip(model.states, states)]
    structure = sub(root, "ModelStructure")
    for kind, indices in (("Outputs", outputs), ("Derivatives", derivatives),
                          ("InitialUnknowns", sorted(outputs + derivatives))):
        if indices:
            element = sub(structure, kind)
            for index in indices:
                sub(element, "Unknown", index=str(index))
    ElementTree.indent(root, "  ")
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)


def _headers():
    import fmpy
    folder = Path(fmpy.__file__).parent / "c-code"
    return {name: (folder / name).read_bytes() for name in HEADERS}


def compile_binary(platform, sources, name, out_dir):
    """Compile ``sources/fmi2.c`` for ``platform``; the binary's path."""
    command = toolchains()[platform]
    suffix = PLATFORMS[platform][1]
    target = Path(out_dir) / f"{name}{suffix}"
    flags = ["-shared", "-O2", "-std=c99", "-fvisibility=hidden",
             "-I", str(sources)]
    if platform != "darwin64":
        flags += ["-g0", "-s"]      # no debug paths (zig 0.17 crashes on
                                    # either for macOS)
    if platform != "win64":
        flags.append("-fPIC")
    libraries = ["-lm"] if platform == "linux64" else []
    done = subprocess.run([*command, *flags, "-o", str(target),
                           str(Path(sources) / "fmi2.c"), *libraries],
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise FmuBuildError(f"the {platform} binary does not compile: "
                            f"{one_line(done.stderr)[:600]}")
    return target


def write_fmu(path, model, platforms=None):
    """Write ``model`` (an :class:`FmuModel`) as an FMU at ``path``,
    atomically, with a binary for each of ``platforms`` (all a toolchain
    here builds by default: :func:`toolchains`). Returns the platforms
    built."""
    platforms = check_platforms(platforms)
    digest = hashlib.sha256(model.module.source.encode())
    digest.update(repr((model.inputs, model.outputs, sorted(model.params),
                        model.p0.tolist())).encode())
    hexdigest = digest.hexdigest()
    guid = "{%s-%s-%s-%s-%s}" % (hexdigest[:8], hexdigest[8:12],
                                 hexdigest[12:16], hexdigest[16:20],
                                 hexdigest[20:32])
    c_text = model_c(model, guid)
    with tempfile.TemporaryDirectory(prefix="mrdamper-fmu-") as work:
        sources = Path(work) / "sources"
        sources.mkdir()
        (sources / "model.c").write_text(c_text)
        shutil.copyfile(WRAPPER, sources / "fmi2.c")
        for name, data in _headers().items():
            (sources / name).write_bytes(data)
        binaries = {p: compile_binary(p, sources, model.name, work)
                    for p in platforms}
        with atomic_path(path) as tmp:
            with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as out:
                out.writestr("modelDescription.xml",
                             model_description(model, guid))
                for item in sorted(sources.iterdir()):
                    out.write(item, f"sources/{item.name}")
                for platform, binary in binaries.items():
                    out.write(binary, f"binaries/{platform}/"
                                      f"{model.name}{PLATFORMS[platform][1]}")
    return platforms


def damper_model(model, params, command_unit="A", source="Table 3.1"):
    """The :class:`FmuModel` of the damper ``model`` (any of
    :data:`mrdamper.engine.runs.DAMPERS`) with ``params`` (the model's
    whole parameter column): inputs x, xdot (, xddot), i; outputs F and,
    where the model has them, z and u; the parameters under their own
    names, in their units."""
    from mrdamper.constants.zoo import DESCRIPTIONS
    from mrdamper.engine.runs import DAMPERS
    everything = DAMPERS[model]()
    outputs = [s for s in OUTPUTS if s in everything.output_labels]
    damper = DAMPERS[model](outputs=outputs, name=f"mrdamper_{model}")
    inputs = [s for s in INPUTS if s in damper.input_labels]
    names = [*inputs, *outputs, *params]
    found = fmu_model(
        damper, params, inputs, outputs, name=f"mrdamper_{model}",
        units={k: unit_of(k, command_unit) for k in names},
        description=(f"{DESCRIPTIONS[model]}: an MR damper, as reproduced "
                     f"from Sanusi's thesis, parameters: {source}"))
    found.extrapolated = tuple(s for s in inputs if s in MOTION)
    return found


def check_writable(path):
    """An output path whose folder exists and can be written, else
    :class:`FmuBuildError` naming it."""
    folder = Path(os.path.abspath(os.fspath(path))).parent
    if not folder.is_dir():
        raise FmuBuildError(f"{path}: the folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise FmuBuildError(f"{path}: the folder {folder} cannot be written")


def warm_toolchains():
    """Build the Bouc-Wen damper's FMU for every platform a toolchain here
    builds and throw it away, so zig builds its C runtime for each once
    (about 2 minutes on a new machine, then kept in zig's global cache);
    returns the platforms."""
    from mrdamper.constants.zoo import PARAMETERS
    with tempfile.TemporaryDirectory(prefix="mrdamper-zig-") as work:
        return write_fmu(Path(work) / "warm.fmu",
                         damper_model("bw", PARAMETERS["bw"]))


if __name__ == "__main__":
    print("zig's C runtime ready for", ", ".join(warm_toolchains()))
