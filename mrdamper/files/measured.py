"""Measured damper records: a test's displacement, velocity, command and
force, read as published and made fit to drive a model and score it.

A real record is messier than a simulated trace, and each of its defects
is handled here, the same way every time, with one warning line each:

- **Columns by name, with units.** A header cell may carry its unit
  (``D [cm]``), or ``columns`` maps the project's signals to the file's
  headers with units (``x=D[cm],xdot=V[cm/s],v=Y[V],F=F[N]``). A file in
  the layout of the records the project carries
  (:data:`mrdamper.constants.records.DYKE_COLUMNS`) needs no mapping. A
  unit of the wrong quantity is refused.
- **Rounded time.** Where the printed time steps are not uniform but every
  printed time is the uniform grid t0 + k / rate rounded to its own last
  printed digit, the time is rebuilt on that grid. The rate comes from
  ``sample_rate``, else from an ``fs`` column, else from a least-squares
  fit of the printed times; it is checked against every sample.
- **The command.** A column in volts is a command voltage ``v`` to the
  current driver (Spencer et al. 1997: the damper's u is the filtered
  voltage); one in amperes a commanded current ``i``. A measured command
  outside the driver's range is clipped to it: it is noise on a measured
  signal, not an input error.
- **A saturated transducer.** A run of :data:`SATURATED_RUN` or more equal
  force samples at the record's extreme is the transducer's full scale:
  those samples are left out of every fit and score (:attr:`Measured.valid`).
- **Windows.** :meth:`Measured.window` keeps what a run over a window
  needs: from :data:`RUN_IN_S` before the window (the model's state is
  unknown at the window's start; no measured force enters it) to its end,
  scored inside the window only.

What is refused (a :class:`MeasuredError`, one line): a missing or empty
cell, time that does not increase and is no rounded uniform grid, a
missing column, a unit of the wrong quantity, a force saturated
throughout, a window outside the record.
"""

import math
import re
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from mrdamper.constants.records import DYKE_COLUMNS, RECORDS
from mrdamper.constants.errors import InputError
from mrdamper.constants.units import COMMAND_RANGES, UNKNOWN_COMMAND, unit_key
from mrdamper.files.recordings import QUANTITIES, SI_SCALE, parse_header

#: Equal force samples in a row, at the record's largest or smallest
#: value, that mark a saturated transducer (noise on a live force never
#: repeats a value this often).
SATURATED_RUN = 5

#: A printed time may sit this much beyond half its last digit from the
#: rebuilt grid (floating point and the rate's own rounding).
ROUNDING_SLACK = 0.05

#: Bytes of memory reading a record takes per byte of its text (pyarrow's
#: table, the float columns, the time column as text and the copies
#: beside them; measured as peak resident memory on ranran_50 read after
#: ransim_u: 3.7), with margin.
READ_BYTES_PER_TEXT_BYTE = 6

#: Seconds of the record run before a window's start, not scored: the
#: model's state there is unknown, and this long forgets it (the command
#: filter's time constant is ~5 ms, a velocity reversal resets z).
RUN_IN_S = 1.0

#: The units a measured record may carry: the one table every reader
#: reads (:data:`mrdamper.files.recordings.SI_SCALE`, from
#: :data:`mrdamper.constants.units.UNIT_CONVERSIONS`).
UNITS = SI_SCALE

#: The quantity of each signal of a measured record.
SIGNAL_QUANTITY = {**QUANTITIES, "fs": "frequency"}

#: The signals a record must give: time, displacement, force, and one
#: command (a voltage ``v`` or a current ``i``); ``xdot`` is derived from
#: ``x`` when absent.
REQUIRED = ("t", "x", "F")
COMMANDS = ("v", "i")
OPTIONAL = ("xdot", "xddot", "fs")


class MeasuredError(InputError):
    """A measured record that cannot be used; the message names the file
    and the row, column or option."""


@dataclass(frozen=True, eq=False)
class Measured:
    """A measured record, in SI units (the command in its own unit).

    Attributes
    ----------
    t : ndarray
        Sample times (s), uniform, from the record's (or window's run-in)
        first sample.
    x, xdot : ndarray
        Displacement (m), velocity (m/s).
    command : ndarray
        The command, clipped to :data:`mrdamper.constants.units.COMMAND_RANGES`.
    command_unit : str
        ``"V"`` (a driver voltage) or ``"A"`` (a current), or
        ``"unknown"`` (:data:`mrdamper.constants.units.UNKNOWN_COMMAND`:
        constant, not recorded; the command is then 0).
    F : ndarray
        Measured force (N).
    valid : ndarray of bool
        Samples a fit or score may use (not saturated, inside the window).
    source : str
    rate_hz : float
    warnings : tuple of str
        One line per defect handled.
    start_s : float
        The record's time of ``t[0]`` (0 unless windowed).
    window_s : tuple
        The scored window in the record's time.
    """
    t: np.ndarray
    x: np.ndarray
    xdot: np.ndarray
    command: np.ndarray
    command_unit: str
    F: np.ndarray
    valid: np.ndarray
    source: str
    rate_hz: float
    warnings: tuple = ()
    start_s: float = 0.0
    window_s: tuple = (0.0, math.inf)

    @property
    def duration(self):
        return float(self.t[-1] - self.t[0])

    def window(self, start=None, end=None):
        """The record over [start, end] s of its own time (either open):
        run from :data:`RUN_IN_S` before ``start`` (or the record's start),
        cut at ``end``, :attr:`valid` only inside.

        Raises
        ------
        MeasuredError
            A window outside the record, or empty.
        """
        t = self.t + self.start_s
        first, last = float(t[0]), float(t[-1])
        start = first if start is None else float(start)
        end = last if end is None else float(end)
        if not (first <= start < end <= last + 0.5 / self.rate_hz):
            raise MeasuredError(
                f"{self.source}: --window {start:g}:{end:g} s is not inside "
                f"the record's {first:g} to {last:g} s (START < END)")
        keep = (t >= start - RUN_IN_S - 0.5 / self.rate_hz) & (t <= end)
        inside = (t >= start) & (t <= end)
        k = np.flatnonzero(keep)
        lo, hi = k[0], k[-1] + 1
        valid = (self.valid & inside)[lo:hi]
        if valid.sum() < 2:
            raise MeasuredError(f"{self.source}: --window {start:g}:{end:g} "
                                f"s holds no usable force sample")
        return replace(self, t=self.t[lo:hi] - self.t[lo],
                       x=self.x[lo:hi], xdot=self.xdot[lo:hi],
                       command=self.command[lo:hi], F=self.F[lo:hi],
                       valid=valid, start_s=float(t[lo]),
                       window_s=(start, end))


#: A column of a MAT file's matrix on ``--columns``, in MATLAB's own
#: syntax, with an optional unit: ``rec(:,2)``, ``rec(:,2)[mm/s]``.
MAT_COLUMN = re.compile(r"(?P<name>[A-Za-z]\w*)\s*\(\s*:\s*,\s*"
                        r"(?P<column>\d+)\s*\)\s*(?:\[\s*(?P<unit>[^\]]*?)"
                        r"\s*\])?")

#: The largest value of a signal read without a unit that is plausible in
#: its SI unit (m, m/s, N): beyond it the column is likely in mm, mm/s or
#: kN, and one warning says so.
PLAUSIBLE_SI = {"x": (1.0, "m", "mm"), "xdot": (10.0, "m/s", "mm/s"),
                "F": (1e6, "N", "kN")}


def parse_columns(text):
    """``"x=D[cm],xdot=V[cm/s],v=Y[V],F=F"`` -> ``{"x": ("D", "cm"),
    ...}``: the project's signal -> (the file's header, its unit or "")."""
    mapping = {}
    # a comma inside parentheses is MATLAB's, in rec(:,2)
    parts = re.split(r",(?![^()]*\))", text)
    for item in filter(None, (part.strip() for part in parts)):
        signal, sep, header = item.partition("=")
        if not sep or not signal.strip() or not header.strip():
            raise MeasuredError(f"--columns: {item!r} is not SIGNAL=HEADER "
                                f"or SIGNAL=HEADER[UNIT]")
        signal = signal.strip()
        if signal not in SIGNAL_QUANTITY:
            raise MeasuredError(f"--columns: unknown signal {signal!r}; "
                                f"known: {', '.join(REQUIRED + COMMANDS + OPTIONAL)}")
        column = MAT_COLUMN.fullmatch(header.strip())
        mapping[signal] = ((f"{column['name']}(:,{column['column']})",
                            column["unit"] or "") if column
                           else parse_header(header))
    return mapping


def parse_window(text):
    """``"17.25:24"`` -> ``(17.25, 24.0)``; either side may be empty."""
    start, sep, end = text.partition(":")
    try:
        if not sep:
            raise ValueError
        values = tuple(float(v) if v.strip() else None for v in (start, end))
    except ValueError:
        raise MeasuredError(f"--window: {text!r} is not START:END (seconds; "
                            f"either may be left out)") from None
    if any(v is not None and not math.isfinite(v) for v in values):
        raise MeasuredError(f"--window: {text!r} is not finite")
    return values


def resolve(source):
    """A record the project carries (by name) or a file path."""
    if source in RECORDS:
        return RECORDS[source].path
    path = Path(source)
    if not path.is_file():
        raise MeasuredError(f"{source}: no such file, and no record the "
                            f"project carries (those: {', '.join(RECORDS)})")
    return path


def header_names(source):
    """The column names (units stripped) of the header of ``source``, a
    CSV file, or the variables of a MAT file; an empty set for what is no readable file (the reader then
    says why)."""
    path = Path(source)
    if not path.is_file():
        return set()
    from mrdamper.files.readers.mat import is_mat_file, mat_variables
    if is_mat_file(path):           # a MAT file's variables are its columns
        try:
            return set(mat_variables(path))
        except InputError:
            return set()
    try:
        return {parse_header(cell)[0] for cell in _header(path)
                if cell.strip()}
    except MeasuredError:
        return set()


def is_published_record(source):
    """Whether ``source`` is a record the project carries, or a file in
    the published NEES layout (:data:`DYKE_COLUMNS`)."""
    return str(source) in RECORDS or set(DYKE_COLUMNS) <= header_names(
        source)


def _header(path):
    """The header row's cells of a CSV file, gzip or plain."""
    import csv
    import gzip
    opener = gzip.open if path.suffix == ".gz" else open
    try:
        with opener(path, "rt", newline="", encoding="utf-8-sig") as f:
            return next(csv.reader(f), [])
    except (OSError, UnicodeDecodeError, EOFError, csv.Error) as err:
        raise MeasuredError(f"{path}: cannot be read: {err}") from None


def unit_factor(source, signal, header, unit):
    if not unit:
        return 1.0
    unit = unit_key(unit)
    if unit not in UNITS:
        raise MeasuredError(f"{source}: column {header!r}: unknown unit "
                            f"{unit!r}; known units: {', '.join(UNITS)}")
    quantity, factor = UNITS[unit]
    expected = SIGNAL_QUANTITY[signal]
    if quantity != expected:
        raise MeasuredError(f"{source}: column {header!r}: {unit!r} is a "
                            f"unit of {quantity}; {signal} needs one of "
                            f"{expected}")
    return factor


def _mapping(source, header, columns):
    """signal -> (header cell, unit) for every signal the file has."""
    parsed = {parse_header(cell)[0]: (cell, parse_header(cell)[1])
              for cell in header if cell.strip()}
    if columns:
        found = {}
        for signal, (name, unit) in columns.items():
            if name not in parsed:
                raise MeasuredError(f"{source}: --columns {signal}={name}: "
                                    f"no column {name!r} (the header has "
                                    f"{','.join(c for c in header if c)})")
            found[signal] = (parsed[name][0], unit or parsed[name][1])
        return found, ""
    if set(DYKE_COLUMNS) <= set(parsed) and not any(
            parsed[name][1] for name in DYKE_COLUMNS):
        return ({signal: (name, unit) for name, (signal, unit, _) in
                 DYKE_COLUMNS.items()},
                "columns read in the published NEES layout (t s, D cm, V cm/s, "
                "Y V, F N)")
    return {name: parsed[name] for name in parsed
            if name in SIGNAL_QUANTITY}, ""


def read_measured(source, columns=None, sample_rate=None, command=None):
    """Read a measured record (see the module docstring).

    Parameters
    ----------
    source : str or path
        A record the project carries (:data:`RECORDS`) or a CSV file
        (``.csv`` or ``.csv.gz``).
    columns : mapping, optional
        As :func:`parse_columns` returns.
    sample_rate : float, optional
        Hz, for a record whose printed time is rounded and that has no
        ``fs`` column.
    command : tuple, optional
        ``(signal, value)`` of
        :func:`mrdamper.files.sources.parse_command`: a constant command
        for a record that has no command column (one that has one is
        refused).

    A MAT file is read by :func:`mrdamper.files.sources.read_record`,
    which the commands call.

    Returns
    -------
    Measured

    Raises
    ------
    MeasuredError
    """
    path = resolve(str(source))
    name = str(source)
    check_memory(name, path)
    import pyarrow as pa
    import pyarrow.csv as pacsv
    for signal, (header_cell, _) in columns.items() if columns else ():
        if MAT_COLUMN.fullmatch(header_cell):
            raise MeasuredError(
                f"{name}: --columns {signal}={header_cell}: a MAT file's "
                f"column; this file is a CSV, whose header names its columns")
    header = [cell.strip() for cell in _header(path)]
    mapping, said = _mapping(name, header, columns)
    warnings = [said] if said else []
    missing = missing_signals(name, mapping, command)
    if missing:
        raise MeasuredError(
            f"{name}: missing column {', '.join(missing)} (the header has "
            f"{','.join(c for c in header if c)}); name the columns with "
            f"--columns SIGNAL=HEADER[UNIT], e.g. x=D[cm],v=Y[V]")
    stated, command = command, next((c for c in COMMANDS if c in mapping),
                                    command and command[0])
    wanted = [s for s in (*REQUIRED, command, *OPTIONAL) if s in mapping]
    factors = {s: unit_factor(name, s, *mapping[s]) for s in wanted}
    types = {mapping[s][0]: (pa.string() if s == "t" else pa.float64())
             for s in wanted}
    try:
        table = pacsv.read_csv(path, convert_options=pacsv.ConvertOptions(
            include_columns=list(types), column_types=types))
    except (OSError, pa.ArrowInvalid) as err:
        raise MeasuredError(f"{name}: cannot be read: "
                            f"{str(err).splitlines()[0]}") from None
    values = {}
    for s in wanted:
        column = table.column(mapping[s][0])
        if s == "t":
            values[s] = column.to_pylist()
            continue
        array = column.to_numpy(zero_copy_only=False).astype(float)
        if s != "fs":
            bad = np.flatnonzero(~np.isfinite(array))
            if len(bad):
                raise MeasuredError(f"{name}: row {bad[0] + 1}, column "
                                    f"{mapping[s][0]!r}: empty or not a "
                                    f"finite number")
        values[s] = array * factors[s]
    if stated:
        values[command] = np.full(len(values["x"]), stated[1])
    unitless = {s: mapping[s][0] for s in wanted if not mapping[s][1]}
    return assembled(name, values, factors["t"], command, warnings,
                     sample_rate, unitless, stated and stated[2])


def missing_signals(name, found, command):
    """The signals a record needs that ``found`` (signal -> its source)
    lacks, ``"v or i"`` for the command unless one is stated
    (``command``); a stated command beside one in the file refused."""
    refuse_stated_command(name, found, command)
    missing = [s for s in REQUIRED if s not in found]
    if not any(c in found for c in COMMANDS) and command is None:
        missing.append("v or i")
    return missing


def refuse_stated_command(name, found, command):
    """Refuse a stated constant command beside a command in the file."""
    given = [c for c in COMMANDS if c in found]
    if command is not None and given:
        source = found[given[0]][0]
        raise MeasuredError(f"{name}: --command: the file has a command "
                            f"({given[0]} = {source}); drop --command, or "
                            f"--columns the file's command away")


def assembled(name, values, t_factor, command, warnings, sample_rate,
               unitless, unit=None):
    """The :class:`Measured` of a file's signals ``values`` (SI; the time
    as printed, ``t_factor`` its unit), ``command`` the signal that holds
    the command; ``unitless`` the signals the file gave no unit for."""
    if len(values["x"]) < 2:
        raise MeasuredError(f"{name}: {len(values['x'])} data rows; a "
                            f"record needs at least 2")
    for signal in unitless:
        if signal in PLAUSIBLE_SI:
            limit, si, likely = PLAUSIBLE_SI[signal]
            peak = float(np.max(np.abs(values[signal])))
            if peak > limit:
                warnings.append(
                    f"{signal} ({unitless[signal]}) has no unit and "
                    f"reaches {peak:.4g}, read as {si}, implausible for a "
                    f"damper (over {limit:g} {si}): if it is in {likely}, "
                    f"say so: --columns {signal}={unitless[signal]}"
                    f"[{likely}]")
    rate, t, said = uniform_time(name, values.pop("t"), t_factor,
                                 sample_rate, values.pop("fs", None))
    if said:
        warnings.append(said)
    unit = unit or ("V" if command == "v" else "A")
    cmd, said = clip_command(name, values[command],
                             "A" if unit == UNKNOWN_COMMAND else unit)
    if said:
        warnings.append(said)
    valid, said = unsaturated(name, values["F"], t)
    if said:
        warnings.append(said)
    xdot = values.get("xdot")
    if xdot is None:
        xdot = np.gradient(values["x"], t, edge_order=2)
        warnings.append("no velocity column: xdot differentiated from x "
                        "(numpy.gradient, second order)")
    return Measured(t - t[0], values["x"], xdot, cmd, unit, values["F"],
                    valid, name, rate, tuple(warnings), start_s=float(t[0]))


def text_bytes(path):
    """The size of a CSV file's text: the file's, or a gzip file's
    uncompressed size (its trailer, modulo 4 GiB, and never below the
    compressed size)."""
    size = path.stat().st_size
    if path.suffix != ".gz" or size < 4:
        return size
    with open(path, "rb") as f:
        f.seek(-4, 2)
        stated = int.from_bytes(f.read(4), "little")
    return max(stated, size)


def check_memory(source, path):
    """Refuse, before reading it, a record whose reading would take more
    memory than is available (:data:`READ_BYTES_PER_TEXT_BYTE`)."""
    from mrdamper.files.staging import available_memory
    needed = READ_BYTES_PER_TEXT_BYTE * text_bytes(path)
    free = available_memory()
    if free is not None and needed > free:
        raise MeasuredError(
            f"{source}: reading the record takes about {needed / 1e6:,.0f} "
            f"MB, more than the {free / 1e6:,.0f} MB available; cut it into "
            f"shorter files")


def last_digit(cell):
    """The value of one unit in the last printed digit of ``cell``
    (``"24.6496"`` -> 1e-4, ``"3.3e-4"`` -> 1e-5)."""
    mantissa, _, exponent = cell.strip().lower().partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 10.0 ** (int(exponent or 0) - decimals)


def uniform_time(source, cells, factor, sample_rate=None, fs=None):
    """(rate, times, warning) from the printed time ``cells`` (text)."""
    try:
        t = np.array([float(c) for c in cells]) * factor
    except (TypeError, ValueError):
        bad = next(k for k, c in enumerate(cells)
                   if not _is_number(c))
        raise MeasuredError(f"{source}: row {bad + 1}, column 't': "
                            f"{cells[bad]!r} is not a number") from None
    if not np.all(np.isfinite(t)):
        bad = int(np.flatnonzero(~np.isfinite(t))[0])
        raise MeasuredError(f"{source}: row {bad + 1}, column 't': not a "
                            f"finite number")
    steps = np.diff(t)
    median = float(np.median(steps))
    k = np.arange(len(t))
    if sample_rate is None and median > 0 and np.all(
            np.abs(steps - median) <= 1e-6 * median):
        return 1.0 / median, t, ""
    half = 0.5 * np.array([last_digit(c) for c in cells]) * factor
    given = sample_rate if sample_rate is not None else (
        float(fs[0]) if fs is not None and np.isfinite(fs[0]) else None)
    if given is not None:
        rate, origin = float(given), ("--sample-rate" if sample_rate
                                      is not None else "its fs column")
    else:
        slope, _ = np.polyfit(k, t, 1)
        rate, origin = (1.0 / slope if slope > 0 else math.nan,
                        "a fit of the printed times")
    if math.isfinite(rate) and rate > 0:
        grid = t[0] + k / rate
        off = np.abs(t - grid) / half
        if np.all(off <= 1.0 + ROUNDING_SLACK):
            shown = sorted({f"{s * 1e3:.2g}" for s in np.unique(
                np.round(steps, 12))[:3]})
            return rate, grid, (
                f"time printed rounded (steps read {' or '.join(shown)} ms): "
                f"rebuilt as t0 + k / {rate:.10g} Hz, the rate from {origin}"
                f"; every printed time within its last digit")
        worst = int(np.argmax(off))
        if sample_rate is not None:
            raise MeasuredError(
                f"{source}: --sample-rate {sample_rate:g}: row {worst + 1}'s "
                f"time {cells[worst]} is {abs(t[worst] - grid[worst]):.3g} s "
                f"from that rate's grid, more than its printed rounding")
    bad = np.flatnonzero(~(steps > 0))
    if len(bad):
        raise MeasuredError(f"{source}: row {bad[0] + 2}, column 't': time "
                            f"{cells[bad[0] + 1]} does not increase "
                            f"(previous {cells[bad[0]]}); time must be sorted")
    raise MeasuredError(f"{source}: the time steps are not uniform (from "
                        f"{steps.min():.3g} to {steps.max():.3g} s) and are "
                        f"no rounded uniform grid; give --sample-rate HZ if "
                        f"the time column is rounded")


def _is_number(cell):
    try:
        float(cell)
    except (TypeError, ValueError):
        return False
    return True


def clip_command(source, command, unit):
    """The command clipped to :data:`mrdamper.constants.units.COMMAND_RANGES`, and a warning giving
    the count and extent of the samples outside ("" if none)."""
    low, high = COMMAND_RANGES[unit]
    outside = (command < low) | (command > high)
    if not outside.any():
        return command, ""
    below, above = int((command < low).sum()), int((command > high).sum())
    return np.clip(command, low, high), (
        f"command: {int(outside.sum())} of {len(command)} samples outside "
        f"the driver's {low:g} to {high:g} {unit} ({below} below, down to "
        f"{command.min():.4g} {unit}; {above} above, up to "
        f"{command.max():.4g} {unit}) clipped to it")


def unsaturated(source, force, t):
    """(valid, warning): the samples of ``force`` not in a saturated run
    (:data:`SATURATED_RUN` or more equal samples at its largest or smallest
    value)."""
    valid = np.ones(len(force), dtype=bool)
    said = []
    for extreme in (force.max(), force.min()):
        at = force == extreme
        if at.sum() < SATURATED_RUN:
            continue
        edges = np.diff(np.concatenate([[0], at.astype(np.int8), [0]]))
        starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
        for a, b in zip(starts, ends):
            if b - a >= SATURATED_RUN:
                valid[a:b] = False
                said.append((b - a, extreme, t[a]))
    if not valid.any() or np.ptp(force[valid]) == 0:
        raise MeasuredError(f"{source}: column 'F': the force is saturated "
                            f"(or constant) throughout; nothing to fit or "
                            f"score")
    if not said:
        return valid, ""
    runs = "; ".join(f"{count} samples at {value:.8g} N from t = {start:.4g} s"
                     for count, value, start in said)
    return valid, (f"force saturated (the transducer's full scale): {runs}; "
                   f"left out of fitting and scoring")
