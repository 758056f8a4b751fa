"""The damper as an FMI 2.0 co-simulation FMU, for Simulink's FMU Import
block and any other FMI host (``mrdamper fmu``).

pythonfmu builds it (its binaries for linux64 and win64 call the
Python slave :mod:`mrdamper.files.fmu_slave` in the host's Python);
the model description pythonfmu writes is then completed where FMI 2.0
asks more than it writes (Functional Mock-up Interface 2.0.4, section
2.2): every variable's unit, declared in ``UnitDefinitions`` with its SI
base units (:data:`mrdamper.constants.units.BASE_UNITS`), and the
outputs, calculated at initialisation, listed as ``InitialUnknowns``
(without which FMPy's validation reports "ModelStructure/InitialUnknowns
does not contain the expected set of variables").
"""

import json
import shutil
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree

from mrdamper.constants.units import SIGNALS, UNITS, base_exponents
from mrdamper.files.staging import atomic_path

#: The slave module copied into the FMU.
SLAVE = Path(__file__).with_name("fmu_slave.py")

#: The damper's specification inside the FMU's ``resources/``.
SPEC_FILE = "damper.json"

#: The FMU's inputs and outputs (issue 24: what Simulink wires to it).
INPUTS = ("x", "xdot", "i")
OUTPUTS = ("F", "z", "u")

#: What a model key is, in the FMU's description.
MODEL_NAMES = {"bw": "Bouc-Wen damper (Eqs 2.1-2.4, Fig 3.11)",
               "mbw": "modified Bouc-Wen damper (Eqs 2.4-2.8, Fig 3.19)"}


def unit_of(name, command_unit="A"):
    """The unit of a damper's parameter or signal ``name`` as simulated,
    a command's unit ``command_unit`` (A, or V for a driver voltage) in
    place of A; None for a dimensionless one."""
    unit = UNITS[name] if name in UNITS else SIGNALS[name][1]
    if command_unit != "A":
        unit = unit.replace("/A", f"/{command_unit}")
        if name in ("i", "u"):
            unit = command_unit
    return None if unit == "-" else unit


def spec_of(model, params, command_unit, source):
    """The content of :data:`SPEC_FILE`: the model, every parameter's value
    (``params``: the model's whole column), the signals and their units."""
    names = [*INPUTS, *params, *OUTPUTS]
    return {"model": model, "command": command_unit,
            "description": (f"{MODEL_NAMES[model]}, MR damper of Sanusi's "
                            f"thesis, parameters: {source}"),
            "inputs": list(INPUTS), "outputs": list(OUTPUTS),
            "params": {k: float(v) for k, v in params.items()},
            "units": {k: unit_of(k, command_unit) for k in names}}


def complete_description(xml, units, starts):
    """pythonfmu's model description ``xml`` (bytes) with the variables'
    ``units`` (name -> unit or None) declared, the outputs as
    ``InitialUnknowns``, and the parameters' ``starts`` (name -> value)
    written to round-trip (Python's shortest repr: pythonfmu prints 16
    significant digits, which turns 0.14300000000000002 into 0.143);
    returns the new XML bytes."""
    root = ElementTree.fromstring(xml)
    declared = sorted({u for u in units.values() if u is not None})
    definitions = ElementTree.Element("UnitDefinitions")
    for unit in declared:
        element = ElementTree.SubElement(definitions, "Unit", name=unit)
        exponents = base_exponents(unit)
        if exponents:
            ElementTree.SubElement(element, "BaseUnit",
                                   {k: str(v) for k, v in exponents.items()})
    # the schema's order: ... CoSimulation, UnitDefinitions, ...
    after = [k for k, child in enumerate(root)
             if child.tag in ("ModelExchange", "CoSimulation")]
    root.insert(after[-1] + 1, definitions)
    variables = root.find("ModelVariables")
    for variable in variables:
        name, real = variable.get("name"), variable.find("Real")
        if units.get(name) is not None:
            real.set("unit", units[name])
        if name in starts:
            real.set("start", repr(float(starts[name])))
    structure = root.find("ModelStructure")
    unknowns = ElementTree.SubElement(structure, "InitialUnknowns")
    for unknown in structure.find("Outputs"):
        ElementTree.SubElement(unknowns, "Unknown", index=unknown.get("index"))
    ElementTree.indent(root, "  ")
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)


def write_fmu(path, model, params, command_unit="A", source="Table 3.1"):
    """Write the damper ``model`` (``"bw"`` or ``"mbw"``) with ``params``
    (the model's whole parameter column) as an FMI 2.0 co-simulation FMU
    at ``path``, atomically. Returns the specification written into it
    (:func:`spec_of`)."""
    from pythonfmu import FmuBuilder
    spec = spec_of(model, params, command_unit, source)
    with tempfile.TemporaryDirectory(prefix="mrdamper-fmu-") as work:
        work = Path(work)
        script = work / "mrdamper_fmu.py"
        shutil.copyfile(SLAVE, script)
        (work / SPEC_FILE).write_text(json.dumps(spec, indent=2) + "\n")
        built = FmuBuilder.build_FMU(script, dest=work / "built",
                                     project_files=[work / SPEC_FILE])
        with zipfile.ZipFile(built) as source_zip, atomic_path(path) as tmp:
            with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as out:
                for item in source_zip.infolist():
                    data = source_zip.read(item)
                    if item.filename == "modelDescription.xml":
                        data = complete_description(data, spec["units"],
                                                    spec["params"])
                    out.writestr(item, data)
    return spec
