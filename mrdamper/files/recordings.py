"""Recorded traces: the one reader of sampled signals from a CSV file.

Identification (:func:`mrdamper.studies.identification.read_trace`), the
playback
blocks (:func:`mrdamper.blocks.sources.sampled_signals`, fed a
:class:`Recording`'s
arrays) and any comparison with another tool's run read their samples
through :func:`read_csv`:

- the file may start with a UTF-8 byte-order mark (as Excel writes it);
  cells are separated by ``,``, ``;`` or tabs, whichever the header row
  uses; with ``;`` or tabs a decimal comma (``0,25``) is read as a point;
- a header row names the columns; a column is found by its name, or by the
  header name a ``columns`` mapping gives for it (``{"x": "position"}``);
- a header may carry the column's unit, ``x [mm]`` or ``x (mm)``; the
  values are converted to SI (:data:`SI_SCALE`), and a unit that is not of
  the signal's quantity is refused; without a unit, SI is assumed;
- every cell must be a finite number, inside the caller's ``limits`` if
  it gives them; time must increase strictly, and, where the caller needs
  it, be uniformly sampled to within :data:`UNIFORM_STEP_TOLERANCE` (a
  sampling jitter of a few microseconds at 1 kHz passes; nothing is
  resampled: the samples keep their recorded times).

Every error is a :class:`RecordingError` (an
:class:`mrdamper.constants.errors.InputError`): one line naming the file and
the row
(data rows counted from 1, with the file's line number) or the column.
"""

import csv
import math
import re
from dataclasses import dataclass, field

import numpy as np

from mrdamper.constants.errors import InputError
from mrdamper.constants.units import TIME_UNITS, UNIT_CONVERSIONS, unit_key

#: Time steps may differ from the trace's median step by this fraction of
#: it and still count as uniform: a sampling jitter (10 us at 1 kHz passes),
#: not a dropped sample or a pause (a step of twice the median).
UNIFORM_STEP_TOLERANCE = 0.1

#: Cell separators recognised in the header row, in order of preference.
DELIMITERS = (",", ";", "\t")

#: The quantity of each unit simulated
#: (:data:`mrdamper.constants.units.UNIT_CONVERSIONS`'s targets).
QUANTITY_OF_UNIT = {"s": "time", "m": "length", "m/s": "velocity",
                    "m/s^2": "acceleration", "N": "force", "A": "current",
                    "V": "voltage", "Hz": "frequency"}

#: Units a header may give: unit -> (quantity, factor to SI), the units
#: ``compare`` converts (one table, :mod:`mrdamper.constants.units`).
SI_SCALE = {**{unit: ("time", factor) for unit, factor in TIME_UNITS.items()},
            **{unit: (QUANTITY_OF_UNIT[base], factor)
               for unit, (base, factor) in UNIT_CONVERSIONS.items()
               if base in QUANTITY_OF_UNIT}}

#: The quantity of each signal the project names.
QUANTITIES = {"t": "time", "x": "length", "xdot": "velocity", "y": "length",
              "ydot": "velocity", "xddot": "acceleration", "i": "current",
              "v": "voltage", "u": "current", "F": "force", "Fc": "force"}


class RecordingError(InputError):
    """A recording that cannot be read; the message names the row or
    column."""


@dataclass(frozen=True, eq=False)
class Recording:
    """Sampled signals, in SI units.

    Attributes
    ----------
    t : ndarray
        Strictly increasing sample times (s).
    signals : dict
        Signal name -> samples, one per time.
    source : str
        Where it came from, for messages.
    units : dict
        Signal name -> the unit its header gave ('' for none).
    notes : tuple of str
        What a command says about how it was read (a derived signal, a
        warning starting ``warning:``).
    """
    t: np.ndarray
    signals: dict
    source: str = "recording"
    units: dict = field(default_factory=dict)
    notes: tuple = ()


def check_times(t, source, where, min_samples=2, uniform=False,
                purpose="a recording"):
    """Raise :class:`RecordingError` unless ``t`` has at least
    ``min_samples`` strictly increasing times (uniformly spaced, to within
    :data:`UNIFORM_STEP_TOLERANCE` of the median step, if ``uniform``);
    ``where(k)`` names sample ``k`` in the message."""
    if len(t) < min_samples:
        raise RecordingError(f"{source}: {len(t)} samples; {purpose} needs "
                             f"at least {min_samples}")
    steps = np.diff(t)
    bad = np.flatnonzero(~(steps > 0))
    if len(bad):
        k = bad[0] + 1
        raise RecordingError(f"{source}: {where(k)}, column 't': time "
                             f"{t[k]:g} does not increase (previous "
                             f"{t[k - 1]:g}); time must be strictly "
                             f"increasing")
    if not uniform:
        return
    median = float(np.median(steps))
    bad = np.flatnonzero(np.abs(steps - median)
                         > UNIFORM_STEP_TOLERANCE * median)
    if len(bad):
        k = bad[0] + 1
        raise RecordingError(f"{source}: {where(k)}, column 't': time step "
                             f"{steps[bad[0]]:g} s differs from the trace's "
                             f"median step {median:g} s by more than "
                             f"{100 * UNIFORM_STEP_TOLERANCE:g} %; {purpose} "
                             f"needs uniformly sampled data")


def parse_header(cell):
    """``"x [mm]"`` or ``"x (mm)"`` -> ``("x", "mm")``; ``"x"`` ->
    ``("x", "")``."""
    cell = cell.strip()
    match = re.fullmatch(r"(.*?)\s*[\[(]\s*([^\])]*?)\s*[\])]", cell)
    if match and match.group(1):
        return match.group(1), match.group(2)
    return cell, ""


def _scale(source, name, header, unit):
    """The factor that brings column ``name``'s values to SI."""
    if not unit:
        return 1.0
    unit = unit_key(unit)
    if unit not in SI_SCALE:
        raise RecordingError(f"{source}: column {header!r}: unknown unit "
                             f"{unit!r}; known units: "
                             f"{', '.join(SI_SCALE)}")
    quantity, factor = SI_SCALE[unit]
    expected = QUANTITIES.get(name)
    if expected is not None and quantity != expected:
        raise RecordingError(f"{source}: column {header!r}: {unit!r} is a "
                             f"unit of {quantity}, not of {expected}")
    return factor


def _delimiter(line):
    """The separator the header ``line`` uses (see :data:`DELIMITERS`)."""
    counts = [line.count(d) for d in DELIMITERS]
    return DELIMITERS[counts.index(max(counts))] if max(counts) else ","


def read_csv(path, required, optional=(), columns=None, min_samples=2,
             uniform=False, purpose="a recording", limits=None, hints=None):
    """Read sampled signals from a CSV file with a header row.

    Parameters
    ----------
    path : path-like
    required : sequence of str
        Signal names that must be there; the first is the time.
    optional : sequence of str
        Signal names read when present.
    columns : mapping, optional
        Signal name -> header name, for files that name columns otherwise.
    min_samples : int
    uniform : bool
        Require uniform sampling.
    purpose : str
        What the samples are for, in messages ("identification needs ...").
    limits : mapping, optional
        Signal name -> (low, high, what): a value (in SI) outside
        [low, high] is refused, naming the row and column and ``what``
        ("the damper's rated current 0-5 A").
    hints : mapping, optional
        Signal name -> a callable of the header's names giving a sentence
        to add when the signal's column is missing ("" for none).

    Returns
    -------
    Recording
        The time and every required and present optional signal, in SI.

    Raises
    ------
    RecordingError
    """
    source = str(path)
    columns = dict(columns or {})
    limits, hints = dict(limits or {}), dict(hints or {})
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            text = f.read()
        first = next((line for line in text.splitlines() if line.strip()),
                     "")
        delimiter = _delimiter(first)
        lines = [(n, row) for n, row in enumerate(
                     csv.reader(text.splitlines(), delimiter=delimiter),
                     start=1)
                 if row and any(cell.strip() for cell in row)]
    except (OSError, UnicodeDecodeError, csv.Error) as err:
        raise RecordingError(f"{source}: cannot be read: {err}") from None
    if not lines:
        raise RecordingError(f"{source}: empty file; expected a header row "
                             f"with the columns {','.join(required)}")
    header = [cell.strip() for cell in lines[0][1]]
    parsed = [parse_header(cell) for cell in header]
    names = [name for name, _ in parsed]

    def column_of(signal):
        wanted = columns.get(signal, signal)
        return names.index(wanted) if wanted in names else None

    for signal in required:
        if column_of(signal) is None:
            needed = ",".join(required) + (
                f", optionally {','.join(optional)}" if optional else "")
            mapped = (f" (mapped to {columns[signal]!r})"
                      if signal in columns else "")
            hint = hints[signal](names) if signal in hints else ""
            raise RecordingError(
                f"{source}: missing column {signal!r}{mapped} (the header "
                f"has {','.join(header)}; needed: {needed})"
                + (f"; {hint}" if hint else ""))
    wanted = list(required) + [s for s in optional
                               if column_of(s) is not None]
    index = {s: column_of(s) for s in wanted}
    scale = {s: _scale(source, s, header[index[s]], parsed[index[s]][1])
             for s in wanted}
    rows = lines[1:]

    def where(k):
        return f"row {k + 1} (line {rows[k][0]})"

    data = np.empty((len(rows), len(wanted)))
    for k, (_, row) in enumerate(rows):
        if len(row) != len(header):
            raise RecordingError(f"{source}: {where(k)} has {len(row)} "
                                 f"cells, the header {len(header)}")
        for j, signal in enumerate(wanted):
            cell = row[index[signal]].strip()
            column = names[index[signal]]
            try:
                value = float(cell if delimiter == ","
                              else cell.replace(",", "."))
            except ValueError:
                raise RecordingError(f"{source}: {where(k)}, column "
                                     f"{column!r}: {cell!r} is not a "
                                     f"number") from None
            if not math.isfinite(value):
                raise RecordingError(f"{source}: {where(k)}, column "
                                     f"{column!r}: {cell!r} is not a finite "
                                     f"number")
            if signal in limits:
                low, high, what = limits[signal]
                if not low <= value * scale[signal] <= high:
                    unit = parsed[index[signal]][1]
                    raise RecordingError(
                        f"{source}: {where(k)}, column {column!r}: "
                        f"{cell}{' ' + unit if unit else ''} is outside "
                        f"{what}")
            data[k, j] = value
    if len(rows) < min_samples:
        raise RecordingError(f"{source}: {len(rows)} data rows; {purpose} "
                             f"needs at least {min_samples}")
    check_times(data[:, 0] * scale[wanted[0]], source, where, min_samples,
                uniform, purpose)
    values = {s: data[:, j] * scale[s] if scale[s] != 1.0 else data[:, j]
              for j, s in enumerate(wanted)}
    t = values.pop(wanted[0])
    return Recording(t, values, source,
                     {s: parsed[index[s]][1] for s in wanted})
