"""The sources of a measured record beyond a CSV file's columns: a MAT
file's variables, or columns of one in MATLAB's syntax
(:func:`read_mat_record`), and a constant command stated on the command
line (:func:`parse_command`); :func:`read_record` reads a record from
either kind of file, with the CSV reader's unit table and checks."""

import numpy as np

from mrdamper.constants.errors import InputError
from mrdamper.constants.units import UNKNOWN_COMMAND, unit_key
from mrdamper.files.recordings import Recording
from mrdamper.files.measured import (COMMANDS, MAT_COLUMN, OPTIONAL,
                                     REQUIRED, UNITS, MeasuredError,
                                     assembled, missing_signals,
                                     read_measured, resolve, unit_factor)


def read_record(source, columns=None, sample_rate=None, command=None):
    """A measured record, whatever holds it: a MAT file (v4 to v7.3, told
    by its first bytes; :func:`read_mat_record`) or a CSV file or a record
    the project carries (:func:`mrdamper.files.measured.read_measured`),
    with the same ``columns`` (:func:`mrdamper.files.measured.parse_columns`),
    ``sample_rate`` and ``command`` (:func:`parse_command`)."""
    from mrdamper.files.readers.mat import mat_variables
    path = resolve(str(source))
    variables = mat_variables(path) if path.suffix != ".gz" else None
    if variables is not None:
        return read_mat_record(str(source), variables, columns, sample_rate,
                               command)
    return read_measured(source, columns, sample_rate, command)


def parse_command(*values, option="--command"):
    """A constant command stated for a record without a command column:
    ``("0.88", "V")`` -> ``("v", 0.88, "V")``, ``("2", "A")`` -> ``("i",
    2.0, "A")`` (in V, a driver voltage, or in A, a current, any unit of
    either: mA, mV; checked against the damper's command range), or
    ``("unknown",)`` -> ``("i", 0.0, "unknown")``: constant but not
    recorded (:data:`mrdamper.constants.units.UNKNOWN_COMMAND`), played as
    0, so that a fit holds the slopes and the file is a passive damper."""
    from mrdamper.constants.validation import check_command
    if len(values) == 1 and values[0] == UNKNOWN_COMMAND:
        return "i", 0.0, UNKNOWN_COMMAND
    if len(values) != 2:
        raise MeasuredError(f"{option}: expected VALUE UNIT (e.g. {option} "
                            f"0.88 V, {option} 2 A) or {option} "
                            f"{UNKNOWN_COMMAND}, got {' '.join(values)!r}")
    value, unit = values
    try:
        number = float(value)
    except ValueError:
        raise MeasuredError(f"{option}: {value!r} is not a number (e.g. "
                            f"{option} 0.88 V or {option} 2 A)") from None
    quantity, factor = UNITS.get(unit_key(unit), (None, None))
    if quantity not in ("voltage", "current"):
        raise MeasuredError(f"{option}: {unit!r} is no unit of a voltage "
                            f"or a current; give V, mV, A or mA (e.g. "
                            f"{option} 0.88 V)")
    signal, si = ("v", "V") if quantity == "voltage" else ("i", "A")
    try:
        check_command(option, number * factor, si)
    except InputError as err:
        raise MeasuredError(str(err)) from None
    return signal, number * factor, si


def read_mat_record(name, variables, columns, sample_rate, command=None):
    """The :class:`mrdamper.files.measured.Measured` of a MAT file's
    ``variables`` (a workspace
    save, To File or v7.3): each signal a variable or a column of one
    (``--columns x=rec(:,1)[mm]``); by default the variables named as the
    signals, and the time from the save's time vector (``tout``, ``t``,
    ``time``, in any case) where ``--columns`` names none."""
    from mrdamper.files.readers.matlab import (is_matlab_object,
                                               numeric_array)
    listing = variable_listing(variables)
    sources = named_sources(variables, (*REQUIRED, *COMMANDS, "xdot",
                                        "xddot"), columns)
    for signal, (source, _) in sources.items():
        variable, _ = _variable_of(source)
        if variable in variables:       # an object: the MATLAB line
            numeric_array(name, variable, variables[variable])
    missing = missing_signals(name, sources, command)
    if missing:
        for variable, value in variables.items():
            # the record may be inside an object only MATLAB decodes
            if is_matlab_object(value):
                numeric_array(name, variable, value)
        raise MeasuredError(
            f"{name}: no signal {', '.join(missing)} (the file's variables: "
            f"{listing}); name them with --columns SIGNAL=VARIABLE[UNIT] or "
            f"a column, SIGNAL=ARRAY(:,K)[UNIT], e.g. t=tout,x=rec(:,1)[mm],"
            f"F=rec(:,3)[N],i=I[A]")
    values, factors = mat_signals(name, variables, sources, listing)
    stated_unit = command and command[2]
    if command is not None:
        values[command[0]] = np.full(len(values["t"]), command[1])
        factors[command[0]] = 1.0
        sources[command[0]] = ("--command", "stated")
    command = next(c for c in COMMANDS if c in values)
    t_cells = [repr(float(v)) for v in values.pop("t")]
    scaled = {s: v * factors[s] for s, v in values.items()
              if s in (*REQUIRED, command, *OPTIONAL)}
    scaled["t"] = t_cells
    unitless = {s: sources[s][0] for s in scaled if not sources[s][1]}
    return assembled(name, scaled, factors["t"], command, [], sample_rate,
                     unitless, stated_unit)


def named_sources(variables, signals, columns=None):
    """Signal -> (source, unit) of a MAT file's ``variables``: ``columns``
    (``--columns``) where given, else each of ``signals`` the variable of
    its name; the time, where none is named, the save's time vector
    (``tout``, ``t``, ``time``, :func:`mrdamper.files.readers.
    layouts.mat_time_name`)."""
    from mrdamper.files.readers.layouts import mat_time_name
    sources = dict(columns) if columns else {
        s: (s, "") for s in signals if s in variables}
    if "t" not in sources and mat_time_name(variables):
        sources["t"] = (mat_time_name(variables), "")
    return sources


def variable_listing(variables):
    """A MAT file's variables for a message: ``"tout (1000x1), rec
    (1000x3), note"``."""
    return ", ".join(
        f"{k} ({'x'.join(map(str, np.shape(v)))})" if isinstance(
            v, np.ndarray) else k for k, v in variables.items())


def mat_signals(name, variables, sources, listing):
    """The samples of each signal of ``sources`` (signal -> (variable or
    ``ARRAY(:,K)``, unit)) among a MAT file's ``variables``, as printed,
    and the factors that bring them to SI: each a vector or a column, all
    of one length, finite (the time aside)."""
    from mrdamper.files.readers.matlab import numeric_array
    values, factors = {}, {}
    for signal, (source, unit) in sources.items():
        variable, k = _variable_of(source)
        if variable not in variables:
            raise MeasuredError(f"{name}: --columns {signal}={source}: no "
                                f"variable {variable!r}; the file has "
                                f"{listing}")
        array = numeric_array(name, variable, variables[variable])
        shape = "x".join(map(str, array.shape))
        if k is not None:
            if array.ndim != 2 or not 1 <= k <= array.shape[1]:
                raise MeasuredError(
                    f"{name}: --columns {signal}={source}: {variable} is "
                    f"{shape}, so its columns are "
                    f"{variable}(:,1) to {variable}(:,{array.shape[-1]})")
            array = array[:, k - 1]
        elif array.ndim > 1 and min(array.shape) != 1:
            raise MeasuredError(
                f"{name}: {signal}: variable {variable!r} is a {shape} "
                f"matrix; name one of its columns: --columns "
                f"{signal}={variable}(:,1)")
        array = array.reshape(-1)
        if signal != "t" and not np.all(np.isfinite(array)):
            bad = int(np.flatnonzero(~np.isfinite(array))[0])
            raise MeasuredError(f"{name}: {source}, sample {bad + 1}: not a "
                                f"finite number")
        factors[signal] = unit_factor(name, signal, source, unit)
        values[signal] = array
    lengths = {s: len(v) for s, v in values.items()}
    if len(set(lengths.values())) > 1:
        raise MeasuredError(
            f"{name}: the signals have different lengths: "
            + ", ".join(f"{s}={sources[s][0]} {n}" for s, n in
                        lengths.items())
            + "; each needs one sample per time")
    return values, factors


def read_mat_recording(path, required, optional=(), min_samples=2,
                       purpose="a recording", limits=None):
    """A :class:`mrdamper.files.recordings.Recording` of the MAT file
    ``path`` (v4 to v7.3), as :func:`mrdamper.files.recordings.read_csv`
    reads a CSV file's (its ``required``, ``optional``, ``limits``): each
    signal the variable named as it, in SI (a MAT file carries no unit),
    the time the save's time vector (``tout``, ``t``, ``time``) where no
    variable is named ``t``; the checks of :func:`mat_signals`. For
    ``simulate --motion`` and ``--current-profile``."""
    from mrdamper.files.recordings import RecordingError
    try:
        return _mat_recording(path, required, optional, min_samples, purpose,
                              limits)
    except InputError as err:   # a file's error, as the CSV reader's are
        if isinstance(err, RecordingError):
            raise
        raise RecordingError(str(err)) from None


def _mat_recording(path, required, optional, min_samples, purpose, limits):
    """:func:`read_mat_recording`'s work, its errors those of the readers
    it calls."""
    from mrdamper.files.recordings import RecordingError, check_times
    from mrdamper.files.readers.mat import mat_variables
    name = str(path)
    variables = mat_variables(path)
    listing = variable_listing(variables)
    sources = named_sources(variables, (*required, *optional))
    missing = [s for s in required if s not in sources]
    if missing:
        raise RecordingError(
            f"{name}: no variable {', '.join(map(repr, missing))} (the "
            f"file's variables: {listing}); {purpose} needs the variables "
            f"{', '.join(required)} in SI (the time may be tout, t or "
            f"time), or a CSV file with units in its header")
    values, factors = mat_signals(name, variables, sources, listing)
    t = values.pop("t") * factors["t"]
    check_times(t, name, lambda k: f"sample {k + 1}", min_samples,
                purpose=purpose)
    signals = {s: v * factors[s] for s, v in values.items()}
    for signal, (low, high, what) in (limits or {}).items():
        outside = np.flatnonzero((signals[signal] < low)
                                 | (signals[signal] > high))
        if len(outside):
            k = int(outside[0])
            raise RecordingError(
                f"{name}: sample {k + 1}, variable {sources[signal][0]!r}: "
                f"{signals[signal][k]:g} is outside {what}")
    return Recording(t, signals, name, {s: "" for s in signals})


def _variable_of(source):
    """(variable, column from 1 or None) of a ``--columns`` source:
    ``"rec(:,2)"`` -> ``("rec", 2)``, ``"tout"`` -> ``("tout", None)``."""
    column = MAT_COLUMN.fullmatch(source)
    return ((column["name"], int(column["column"])) if column
            else (source, None))

