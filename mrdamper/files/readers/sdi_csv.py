"""The CSV export of Simulink Data Inspector (SDI), read as signals
(:func:`read_sdi_csv`): the first row holds the signal names; each
``time`` column (any case) covers the columns to its right up to the next
``time`` column; metadata rows sit between the names and the data, each
cell labelled as SDI writes it (``Unit: m/s``, also ``Type:``,
``Interp:``, ``BlockPath:``, ``PortIndex:``), or the row labelled in its
first cell (``Unit:,N,m``); a time column's unit (s, ms, us, min) scales
its times to seconds; an empty or NaN cell is a missing sample of that
signal (SDI's rule), an infinite one or a time that is not finite an
error."""

import csv
import math

import numpy as np

from mrdamper.constants.units import TIME_UNITS, unit_key
from mrdamper.files.readers.checks import (ReferenceFileError,
                                           checked_signal, checked_times)


#: The labels of SDI CSV's metadata cells, as SDI writes them in each
#: signal's column ("Unit: m/s"; the time column's cell empty); a row whose
#: first cell is one of them ("Unit:", then bare values) is read too.
SDI_METADATA = ("Type:", "Enum:", "Unit:", "Interp:", "BlockPath:",
                "PortIndex:")


def read_sdi_csv(path, columns):
    """The signals of the SDI CSV export ``path``, in its columns' order,
    each in seconds and its column's unit; ``columns`` (``--columns``,
    which names an Array export's columns) must be None. A file that is
    no such export (not text, no ``time`` column first) is refused as
    neither a MAT file nor an SDI CSV export."""
    try:
        with open(path, "rb") as handle:
            raw = handle.read()
    except OSError as err:
        raise ReferenceFileError(
            f"{path}: cannot be read ({err.strerror or err})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = None
    if text is None or "\x00" in text:
        raise ReferenceFileError(
            f"{path}: not a MAT file (v4 to v7.3) nor an SDI CSV export "
            f"(not text)")
    rows = list(csv.reader(text.splitlines()))
    names = [cell.strip() for cell in rows[0]] if rows else []
    if not names or names[0].lower() != "time":
        raise ReferenceFileError(
            f"{path}: not a MAT file (v4 to v7.3) nor an SDI CSV export "
            f"(the first row does not start with a 'time' column"
            f"{', it starts ' + repr(names[0][:40]) if names else ''})")
    if columns is not None:
        raise ReferenceFileError(
            f"{path}: columns (--columns) name the columns of an Array "
            f"export; this file is an SDI CSV export, whose first row names "
            f"the signals")
    width = len(names)
    # groups: a time column and the signal columns to its right
    groups = []
    for j, name in enumerate(names):
        if name.lower() == "time":
            groups.append((j, []))
        else:
            if not name:
                raise ReferenceFileError(
                    f"{path}: line 1, column {j + 1}: no signal name")
            groups[-1][1].append(j)
    for j, members in groups:
        if not members:
            raise ReferenceFileError(
                f"{path}: line 1, column {j + 1}: a time column with no "
                f"signal column after it")
    units = [""] * width
    first_data = 1
    while first_data < len(rows) and _metadata_row(rows[first_data]):
        row = rows[first_data]
        whole_row = row[0].strip().lower() == "unit:"
        for j, cell in enumerate(row[:width]):
            label, _, value = cell.strip().partition(":")
            if whole_row and j > 0:
                units[j] = cell.strip()      # a row labelled in its first cell
            elif label.strip().lower() == "unit" and value:
                units[j] = value.strip()     # SDI's own: "Unit: m/s"
        first_data += 1
    cells = []
    lines = []
    for number, row in enumerate(rows[first_data:], start=first_data + 1):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) > width and any(c.strip() for c in row[width:]):
            raise ReferenceFileError(
                f"{path}: line {number}: {len(row)} cells, more than the "
                f"{width} names of the first row")
        cells.append([c.strip() for c in row[:width]]
                     + [""] * (width - len(row)))
        lines.append(number)
    if not cells:
        raise ReferenceFileError(f"{path}: no signals: no data rows after "
                                 f"the names")
    signals = []
    for time_column, members in groups:
        scale = _seconds_in(path, time_column, units[time_column])
        times = [_cell_number(path, lines[r], names[time_column],
                              cells[r][time_column], time=True)
                 for r in range(len(cells))]
        times = [None if t is None else t * scale for t in times]
        for j in members:
            t, values = [], []
            for r in range(len(cells)):
                value = _cell_number(path, lines[r], names[j], cells[r][j])
                if value is None:
                    continue        # no sample of this signal at this time
                if times[r] is None:
                    raise ReferenceFileError(
                        f"{path}: line {lines[r]}, column {j + 1} "
                        f"({names[j]!r}): a value with no time (column "
                        f"{time_column + 1} is empty)")
                t.append(times[r])
                values.append(value)
            where = f"column {j + 1} ({names[j]!r})"
            if not t:
                raise ReferenceFileError(
                    f"{path}: {where}: no samples")
            t = checked_times(path, f"column {time_column + 1} (the time "
                                    f"of {names[j]!r})", np.array(t))
            signals.append(checked_signal(path, where, names[j], t, values,
                                          units[j]))
    return signals


def _seconds_in(path, column, unit):
    """Seconds in one unit of a time column's ``unit`` (1 if it has none;
    :data:`mrdamper.constants.units.TIME_UNITS`)."""
    key = unit_key(unit)
    if key == "-":
        return 1.0
    if key not in TIME_UNITS:
        raise ReferenceFileError(
            f"{path}: column {column + 1} (time): unit {unit!r} is not a "
            f"time unit compare reads ({', '.join(TIME_UNITS)})")
    return TIME_UNITS[key]


def _metadata_row(row):
    """A metadata row: a cell labelled as :data:`SDI_METADATA` names."""
    labels = tuple(label.lower() for label in SDI_METADATA)
    return any(cell.strip().lower().startswith(labels) for cell in row)


def _cell_number(path, line, name, cell, time=False):
    """The number in a cell; None for an empty cell, or for a NaN in a
    signal's column (SDI's missing data). A time must be finite, a value
    not infinite."""
    if not cell:
        return None
    try:
        value = float(cell)
    except ValueError:
        raise ReferenceFileError(
            f"{path}: line {line}, column {name!r}: {cell[:40]!r} is not a "
            f"number") from None
    if math.isnan(value) and not time:
        return None
    if not math.isfinite(value):
        why = ("a time must be one" if time
               else "an empty or NaN cell is a missing sample")
        raise ReferenceFileError(
            f"{path}: line {line}, column {name!r}: {cell!r} is not a finite "
            f"number ({why})")
    return value
