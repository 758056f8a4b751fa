"""MATLAB's values as both MAT readers give them (:mod:`.mat` through
scipy, :mod:`.mat73` through h5py): numbers as arrays in MATLAB's shape,
char arrays as str (:func:`char_text`), cell arrays as lists, structs as
:class:`MatlabStruct`, and a MATLAB object only MATLAB decodes
(``timeseries``, ``Simulink.SimulationData.Dataset``,
``Simulink.SimulationOutput``, any MCOS class) as :class:`OpaqueObject`,
refused with the MATLAB line that saves the same data as a struct the
readers read (:data:`CONVERSIONS`, :func:`object_message`)."""

from dataclasses import dataclass

import numpy as np

from mrdamper.files.readers.checks import ReferenceFileError


#: The MATLAB line that saves an object's data as a struct read here, by
#: class, and what to add to it; ``{var}`` is the variable's name. The
#: lines run in Octave on stand-ins of the classes in
#: ``tests/test_references.py``, and what they save is read back.
_DATASET_LOOP = (
    "for k = 1:{var}.numElements, e = {var}.getElement(k); "
    "r.(sprintf('signal%d', k)) = struct('time', e.Values.Time, "
    "'signals', struct('values', double(e.Values.Data), 'label', "
    "e.Name)); end; save('ref.mat', '-struct', 'r')")
CONVERSIONS = {
    "timeseries": (
        "s.time = {var}.Time; s.signals.values = double({var}.Data); "
        "s.signals.label = {var}.Name; s.signals.dimensions = "
        "size({var}.Data, 2); save('ref.mat', 's')", ""),
    "Simulink.SimulationData.Dataset": (
        _DATASET_LOOP, " (one Structure With Time per element whose Values "
        "is a timeseries)"),
    "Simulink.SimulationOutput": (
        "yout = {var}.get('yout'); save('ref.mat', 'yout')",
        " (with the model's output saved in the format 'Structure with "
        "time'; if it is a Dataset ds, e.g. ds = {var}.get('logsout'), "
        "convert ds as a Dataset: " + _DATASET_LOOP.format(var="ds") + ")"),
}

#: What to say for a class :data:`CONVERSIONS` does not name.
OTHER_CONVERSION = (
    "in MATLAB, save its time and data as double arrays in a struct s with "
    "s.time (N x 1), s.signals.values (N x k) and s.signals.label, then "
    "save('ref.mat', 's')")


@dataclass(frozen=True)
class OpaqueObject:
    """A MATLAB object only MATLAB decodes."""
    class_name: str


@dataclass(frozen=True)
class MatlabStruct:
    """A MATLAB struct array: ``elements`` (dicts field -> value) in
    MATLAB's linear (column-major) order, and its ``fields`` in order."""
    fields: tuple
    elements: tuple


def char_text(value):
    """A MATLAB char array (scipy's chars, or one string) as str."""
    if isinstance(value, bytes):
        return value.decode("latin-1")
    if isinstance(value, str):
        return value
    array = np.asarray(value)
    if array.dtype.kind == "S":
        return b"".join(array.ravel().tolist()).decode("latin-1")
    if array.dtype.kind == "U":
        if array.ndim == 2 and array.shape[0] > 1:   # a char matrix: rows
            return " ".join("".join(row).rstrip() for row in array)
        return "".join(array.ravel().tolist())
    return str(value)


def is_numeric(value):
    """Whether ``value`` is an array of numbers (logical, integer, real or
    complex), not text, a struct or a cell."""
    return (isinstance(value, np.ndarray) and value.dtype.kind in "biufc"
            and value.dtype != object)


def describe(value):
    """``value`` for a message: an array's shape and type (``1000x3
    float64``), a struct's fields, ``char``, ``cell``."""
    if isinstance(value, np.ndarray):
        return "x".join(str(n) for n in value.shape) + f" {value.dtype}"
    if isinstance(value, MatlabStruct):
        return f"struct with fields {', '.join(value.fields)}"
    if isinstance(value, str):
        return "char"
    if isinstance(value, list):
        return "cell"
    return type(value).__name__


def object_message(path, name, value, where=None):
    """The one line refusing ``value``, an :class:`OpaqueObject` in variable
    ``name`` (at ``where`` inside it)."""
    conversion = CONVERSIONS.get(value.class_name)
    if conversion is None:
        how = OTHER_CONVERSION
    else:
        code, note = conversion
        var = name if where is None else where
        how = (f"save it as a struct in MATLAB: {code.format(var=var)}"
               f"{note.replace('{var}', var)}")
    at = f"variable {name!r}" if where is None else where
    return (f"{path}: {at} is a MATLAB {value.class_name} object, stored "
            f"opaquely: only MATLAB can decode it; {how}")


def as_numbers(path, where, value):
    """``value``, found at ``where`` in ``path``, as a float array (a
    logical as 0 and 1, a complex one whose imaginary parts are all 0 as
    its real part); a :class:`ReferenceFileError` in one line when it
    holds no real numbers."""
    if isinstance(value, OpaqueObject):
        raise ReferenceFileError(object_message(path, where.split(".")[0],
                                                value, where))
    if isinstance(value, np.ndarray) and value.dtype.kind == "b":
        value = value.astype(float)
    if not is_numeric(value):
        raise ReferenceFileError(
            f"{path}: {where}: a {describe(value)}, not numbers")
    if value.dtype.kind == "c":
        if np.any(np.imag(value) != 0):
            raise ReferenceFileError(
                f"{path}: {where}: complex values; expected real numbers")
        value = np.real(value)
    return np.asarray(value, dtype=float)


def is_matlab_object(value):
    """Whether ``value``, a MAT variable as
    :func:`mrdamper.files.readers.mat.mat_variables` reads it, is a MATLAB
    object only MATLAB decodes (a timeseries, a Dataset)."""
    return isinstance(value, OpaqueObject)


def numeric_array(path, name, value):
    """``value``, the MAT variable ``name``, as a float array; a
    :class:`ReferenceFileError` in one line when it holds no numbers (a
    MATLAB object such as a Simulink Dataset says how to save it as a
    struct)."""
    if isinstance(value, OpaqueObject):
        raise ReferenceFileError(object_message(path, name, value))
    if not is_numeric(value):
        raise ReferenceFileError(f"{path}: variable {name!r} is "
                                 f"{describe(value)}, not numbers")
    return np.asarray(value, dtype=float)
