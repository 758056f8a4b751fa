"""A MAT file's variables read as signals, by the layout Simulink or a
workspace save gives them (:func:`layout_signals`):

- "Structure With Time" (To Workspace, root Outport logging): a struct
  with ``time`` and ``signals``, a struct array with ``values``,
  ``label``, ``blockName``, ``dimensions`` and, in our own exports and the
  Octave fixtures, ``units``; one such variable or several. A signal is
  named by its ``label``, else by the last part of its ``blockName``, else
  by the variable; a signal of k > 1 columns gives ``label(1)`` ...
  ``label(k)``, as SDI names them. ``time`` and ``signals`` saved as two
  variables (``save(..., '-struct', 's')``) are read the same way;
- "Array": one matrix, one row per time step, time in the first column;
  ``columns`` names the columns (time first), else they are ``col2``,
  ``col3``, ... (their source says to name them with ``--columns``); a
  To File matrix, time in the first row, is read as its transpose;
- plain variables: ``t``, ``time`` or ``tout`` and one vector (or N x k
  matrix) per signal, of the same length; 1 x 1 variables (parameters
  saved with the workspace) are left out."""

import numpy as np

from mrdamper.files.readers.checks import (ReferenceFileError,
                                           checked_signal, checked_times,
                                           located)
from mrdamper.files.readers.matlab import (MatlabStruct, OpaqueObject,
                                           as_numbers, char_text, describe,
                                           is_numeric, object_message)

#: Names of the time variable of the plain layout (matched exactly, then
#: case-insensitively).
TIME_NAMES = ("t", "time", "tout")


def chosen_variables(path, variables, chosen, notes):
    """Only the ``chosen`` variables (``--variable``) of a MAT file's
    ``variables`` (and a time variable beside them), the others noted in
    ``notes`` as ignored."""
    missing = [name for name in chosen if name not in variables]
    if missing:
        raise ReferenceFileError(
            f"{path}: --variable {missing[0]!r}: no such variable (the file "
            f"holds {', '.join(variables) or 'nothing'})")
    keep = dict((name, variables[name]) for name in chosen)
    time_name = mat_time_name(variables)
    if time_name is not None and time_name not in keep and not any(
            isinstance(v, MatlabStruct) or _is_matrix(v)
            for v in keep.values()):
        keep[time_name] = variables[time_name]
    ignored = [name for name in variables if name not in keep]
    if ignored:
        notes.append(f"{path}: ignored, not chosen with --variable: "
                     f"{', '.join(ignored)}")
    return keep


def _is_matrix(value):
    """An Array or To File export: numbers in at least 2 x 2."""
    return is_numeric(value) and value.ndim == 2 and min(value.shape) >= 2


def layout_signals(path, variables, columns, notes, chosen):
    """The signals of a MAT file's variables, by layout; ``notes`` gets
    the line naming the variables used (``chosen``: the variables are
    the ones ``--variable`` named, each of which must be read)."""
    used = []
    signals = _layout(path, variables, columns, notes, used, chosen)
    notes.insert(0, f"{path}: used {', '.join(dict.fromkeys(used))}")
    return signals


def _layout(path, variables, columns, notes, used, chosen):
    """The signals of a MAT file's variables, by layout; the names of the
    variables read are appended to ``used``."""
    for name, value in variables.items():
        if isinstance(value, OpaqueObject):
            raise ReferenceFileError(object_message(path, name, value))
    structures = [(name, value) for name, value in variables.items()
                  if isinstance(value, MatlabStruct)
                  and "signals" in value.fields]
    if structures:
        _no_columns(path, columns, "Structure With Time")
        signals = []
        for name, value in structures:
            used.append(name)
            for k, element in enumerate(value.elements):
                where = (name if len(value.elements) == 1
                         else f"{name}({k + 1})")
                signals += _structure_with_time(path, where, element)
        _note_ignored(path, variables, used, notes)
        return _named_signals(path, signals)
    signals = variables.get("signals")
    if isinstance(signals, MatlabStruct) and \
            mat_time_name(variables) is not None:
        # time and signals saved as two variables (save -struct)
        _no_columns(path, columns, "Structure With Time")
        time_name = mat_time_name(variables)
        used += [time_name, "signals"]
        element = {"time": variables[time_name], "signals": signals}
        _note_ignored(path, variables, used, notes)
        return _named_signals(
            path, _structure_with_time(path, "signals", element,
                                       time_label=time_name))
    matrices = [(name, value) for name, value in variables.items()
                if _is_matrix(value)]
    time_name = mat_time_name(variables)
    if time_name is not None and not (columns is not None
                                      and len(matrices) == 1):
        _no_columns(path, columns, "plain-variable")
        return _named_signals(path, _plain(path, variables, time_name,
                                           notes, used, chosen))
    if len(matrices) == 1:
        used.append(matrices[0][0])
        beside = None
        if time_name is not None and columns and columns[0].lower() not in (
                "t", "time"):
            # a time vector saved beside the array: --columns names every
            # column of the array, none of them the time
            beside = (time_name, variables[time_name])
            used.append(time_name)
        _note_ignored(path, variables, used, notes)
        return _named_signals(path, _array(path, *matrices[0], columns,
                                           beside))
    held = ", ".join(f"{name} ({describe(value)})"
                     for name, value in variables.items()) or "nothing"
    if len(matrices) > 1:
        raise ReferenceFileError(
            f"{path}: no time: several matrices "
            f"({', '.join(n for n, _ in matrices)}) and no variable t or "
            f"time; pick one with --variable NAME (and its columns with "
            f"--columns t,...), or save a Structure With Time")
    raise ReferenceFileError(
        f"{path}: no time: expected a Structure With Time (time, signals), "
        f"an Array export (time in the first column), a To File matrix "
        f"(time in the first row) or a variable t or time with one vector "
        f"per signal; the file holds {held}")


def _note_ignored(path, variables, used, notes):
    """Adds to ``notes`` the line naming the variables not ``used``."""
    ignored = [name for name in variables if name not in used]
    if ignored:
        notes.append(f"{path}: ignored, not part of the layout read: "
                     f"{', '.join(ignored)}")


def _no_columns(path, columns, layout):
    """Refuses ``columns`` (``--columns``) for a ``layout`` whose signals
    have names."""
    if columns is not None:
        raise ReferenceFileError(
            f"{path}: columns (--columns) name the columns of an Array "
            f"export; this file holds a {layout} layout, whose signals "
            f"have names")


def mat_time_name(variables):
    """The name of the time vector of a workspace save's ``variables``,
    the plain layout's time, or None: one of :data:`TIME_NAMES`, exactly
    then in any case (``tout`` and ``Tout`` among them), a vector of at
    least 2 numbers (a scalar ``T`` saved beside ``t`` is a parameter)."""
    def vector(value):
        return (is_numeric(value) and value.size >= 2
                and (value.ndim <= 1 or min(value.shape) == 1))
    for wanted in TIME_NAMES:
        if wanted in variables and vector(variables[wanted]):
            return wanted
    for name, value in variables.items():
        if name.lower() in TIME_NAMES and vector(value):
            return name
    return None


def _structure_with_time(path, where, element, time_label="time"):
    """The signals of one Structure With Time (``element``: its fields)."""
    time = element.get("time")
    if time is None or (isinstance(time, np.ndarray) and time.size == 0):
        raise ReferenceFileError(
            f"{path}: {where}: no time ({where}.{time_label} is "
            f"{'missing' if time is None else 'empty'}; Simulink's "
            f"'Structure' format has none: export with 'Structure With "
            f"Time')")
    t = _time_vector(path, f"{where}.{time_label}", time)
    signals = element["signals"]
    if not isinstance(signals, MatlabStruct) or not signals.elements:
        raise ReferenceFileError(f"{path}: {where}.signals: no signals")
    out = []
    several = len(signals.elements) > 1
    for k, signal in enumerate(signals.elements):
        at = f"{where}.signals({k + 1})" if several else f"{where}.signals"
        if "values" not in signal:
            raise ReferenceFileError(f"{path}: {at}: no field 'values'")
        label = _field_text(signal.get("label"))
        block = _field_text(signal.get("blockName"))
        name = label or block.rsplit("/", 1)[-1] or (
            f"{where}.signals({k + 1})" if several else where)
        unit = _field_text(signal.get("units", signal.get("unit")))
        out += _columns_of(path, at, name, t, signal["values"], unit)
    return out


def _field_text(value):
    """A struct field's text (a ``label``, ``blockName``, ``units``): a
    char array or a cell of strings; "" when missing or empty."""
    if value is None:
        return ""
    if isinstance(value, str):
        return value.strip()
    if isinstance(value, list):         # a cell of one string
        return " ".join(_field_text(v) for v in value).strip()
    if isinstance(value, np.ndarray) and value.size == 0:
        return ""
    return char_text(value).strip()


def _time_vector(path, where, value):
    """The times of ``value``, a MAT variable or field at ``where``: a
    vector of numbers, checked (:func:`mrdamper.files.readers.checks.
    checked_times`)."""
    array = as_numbers(path, where, value)
    if array.ndim > 2 or (array.ndim == 2 and min(array.shape) > 1):
        raise ReferenceFileError(
            f"{path}: {where}: the time is a {describe(value)} matrix; "
            f"expected a vector")
    return checked_times(path, where, array.ravel())


def _columns_of(path, where, name, t, values, unit):
    """One signal per column of ``values`` against ``t``: N x k, k x N or,
    for matrix signals, d1 x d2 x ... x N (time last, as Simulink logs
    them)."""
    array = as_numbers(path, where, values)
    n = len(t)
    if array.ndim <= 2 and array.size == n and n > 1:
        columns = [array.ravel()]
    elif array.ndim == 2 and array.shape[0] == n:
        columns = [array[:, j] for j in range(array.shape[1])]
    elif array.ndim >= 3 and array.shape[-1] == n:
        flat = array.reshape(-1, n, order="F")
        columns = [flat[j] for j in range(flat.shape[0])]
    else:
        raise ReferenceFileError(
            f"{path}: {located(where, name)}: lengths differ: the time has "
            f"{n} samples, the values are {describe(array)}")
    if len(columns) == 1:
        return [checked_signal(path, where, name, t, columns[0], unit)]
    return [checked_signal(path, f"{where} column {j + 1}",
                           f"{name}({j + 1})", t, column, unit)
            for j, column in enumerate(columns)]


def _plain(path, variables, time_name, notes, used, chosen):
    """A workspace save: the time and one vector (or N x k matrix) per
    signal of its length. Scalars (parameters saved with the workspace),
    text, structs and cells, and variables of another length are left
    out, and ``notes`` says which; a variable chosen with ``--variable``
    (the only ones then present) must have the time's length."""
    t = _time_vector(path, time_name, variables[time_name])
    used.append(time_name)
    signals, skipped = [], []
    for name, value in variables.items():
        if name == time_name:
            continue
        if not is_numeric(value) or value.size == 1:
            what = "a scalar" if is_numeric(value) else describe(value)
            skipped.append(f"{name} ({what})")
            continue
        length = (value.size if value.ndim <= 2 and min(value.shape) == 1
                  else value.shape[0] if value.ndim == 2 else value.shape[-1])
        if length != len(t):
            if chosen:
                raise ReferenceFileError(
                    f"{path}: variable {name!r}: lengths differ: "
                    f"{time_name} has {len(t)} samples, {name} {length}")
            skipped.append(f"{name} ({length} samples, not {time_name}'s "
                           f"{len(t)})")
            continue
        signals += _columns_of(path, f"variable {name!r}", name, t, value,
                               "")
        used.append(name)
    if skipped:
        notes.append(f"{path}: ignored: {', '.join(skipped)}")
    if not signals:
        raise ReferenceFileError(
            f"{path}: no signals: only the time {time_name!r}"
            + (f" and {', '.join(skipped)}" if skipped else "")
            + f"; expected one vector per signal beside it, of its length")
    return signals


def _array(path, name, matrix, columns, beside=None):
    """An Array export (To Workspace's Array, time in the first column, a
    row per time step) or a To File one (time in the first row, a column
    per time step, as MATLAB reads a To File block's MAT file): a matrix
    wider than it is tall whose first row does not decrease is a To File
    one. With ``beside`` (the name and value of a time vector saved next
    to it, as a workspace save holds ``tout`` and a record), the time is
    that vector and every column of the array a signal named by
    ``columns``."""
    matrix = as_numbers(path, f"variable {name!r}", matrix)
    if beside is not None:
        time_name, time = beside
        t = _time_vector(path, time_name, time)
        if matrix.shape[0] != len(t) and matrix.shape[1] == len(t):
            matrix = matrix.T
        if matrix.shape[0] != len(t):
            raise ReferenceFileError(
                f"{path}: variable {name!r} has {matrix.shape[0]} rows; "
                f"{time_name} has {len(t)} samples: lengths differ")
        if len(columns) != matrix.shape[1]:
            raise ReferenceFileError(
                f"{path}: variable {name!r} has {matrix.shape[1]} columns "
                f"(its time is {time_name}, beside it); --columns names "
                f"{len(columns)} ({','.join(columns)})")
        return [checked_signal(path, f"variable {name!r} column {j + 1}",
                               label, t, matrix[:, j], "")
                for j, label in enumerate(columns)]
    rows, cols = matrix.shape
    if cols > rows and bool(np.all(np.diff(matrix[0, :]) >= 0)):
        matrix = matrix.T            # To File: time in the first row
    width = matrix.shape[1]
    if columns is not None and len(columns) != width:
        sides = ("rows (a To File matrix, time in the first row)"
                 if matrix.shape[0] != rows else "columns, time first")
        raise ReferenceFileError(
            f"{path}: variable {name!r} has {width} {sides}; "
            f"--columns names {len(columns)} ({','.join(columns)})")
    t = _time_vector(path, f"variable {name!r} column 1 (time)",
                     matrix[:, 0])
    signals = []
    for j in range(1, width):
        if columns is not None:
            label, where = columns[j], f"variable {name!r} column {j + 1}"
        else:
            label = f"col{j + 1}"
            where = (f"variable {name!r} column {j + 1} ({label!r}, "
                     f"unnamed: name the columns with --columns t,...)")
        signals.append(checked_signal(path, where, label, t, matrix[:, j],
                                      ""))
    return signals


def _named_signals(path, signals):
    """``signals``, refused when there are none."""
    if not signals:
        raise ReferenceFileError(f"{path}: no signals")
    return signals
