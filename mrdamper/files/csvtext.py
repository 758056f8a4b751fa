"""The text of numeric CSV files, written a whole column at a time.

Two number forms, both made by Arrow's compute functions (C++ over whole
arrays) instead of Python's ``%`` one number at a time:

- :func:`g_strings`: exactly the text of ``"%.10g" % value``
  (:data:`SIGNIFICANT_DIGITS` digits, trailing zeros dropped, an exponent
  of at least two digits: ``0.001``, ``-1.5e-07``, ``1e+10``, ``nan``,
  ``-0``), the form of the plain ``--csv``: the values are rounded to ten
  significant digits with numpy (:func:`ten_digits`), and Arrow prints a
  double nearest a ten-digit decimal as those digits. The few values whose
  rounding a double's error could tip (within 1e-4 of half a unit of the
  tenth digit, next to a power of ten, beyond 1e+-300) are formatted by
  Python itself;
- :func:`shortest_strings`: the shortest text that reads back as the same
  double (Arrow's: ``0.1``, ``-1.5e-7``, ``1``; at most 17 significant
  digits), the form of the SDI CSV.

:func:`csv_lines` joins columns of such text into CSV lines;
:func:`csv_blocks` does it a block of rows at a time.
"""

import numpy as np

#: The significant digits of the plain CSV's numbers (``%.10g``).
SIGNIFICANT_DIGITS = 10

#: 10^k for k in [-:data:`_POWER_RANGE`, :data:`_POWER_RANGE`], each the
#: double nearest it (read from its decimal text, not computed).
_POWER_RANGE = 310

#: The largest decimal exponent :func:`ten_digits` rounds itself: the
#: scale 10^(exponent - 9) then stays a normal double (full precision).
_ROUNDED_EXPONENT = 290
_POWERS_OF_TEN = np.array([float(f"1e{k}") for k in
                           range(-_POWER_RANGE, _POWER_RANGE + 1)])

#: How close (in units of the last kept digit) to a half a scaled value
#: may come before Python rounds it: the scaled value is off the exact
#: one by at most two roundings, 2.3e-6 of a unit at ten digits.
_TIE_MARGIN = 1e-4

#: Rows formatted at once by :func:`csv_blocks`: the text of a block is
#: held in memory, so a long trace is written in pieces of this many rows.
BLOCK_ROWS = 65_536


def power_of_ten(k):
    """10.0 ** k (an integer array) as the doubles nearest them."""
    return _POWERS_OF_TEN[np.asarray(k) + _POWER_RANGE]


def ten_digits(values):
    """``values`` rounded to :data:`SIGNIFICANT_DIGITS` significant digits
    as ``"%.10g"`` rounds them.

    Returns
    -------
    digits : ndarray of float
        The ten digits as an integer 10^9 <= d < 10^10, signed as the value
        (0 where the value is 0, not finite or ``unsure``).
    exponent : ndarray of int
        The decimal exponent of the leading digit: the value is
        ``digits * 10 ** (exponent - 9)``.
    unsure : ndarray of bool
        The values this rounding cannot vouch for (see the module's
        docstring), to be formatted otherwise.
    """
    x = np.asarray(values, dtype=float)
    magnitude = np.abs(x)
    regular = np.isfinite(magnitude) & (magnitude > 0)
    magnitude = np.where(regular, magnitude, 1.0)
    exponent = np.floor(np.log10(magnitude)).astype(np.int64)
    lead = SIGNIFICANT_DIGITS - 1
    extreme = np.abs(exponent) > _ROUNDED_EXPONENT
    exponent[extreme] = 0
    magnitude[extreme] = 1.0
    scaled = magnitude / power_of_ten(exponent - lead)
    half = np.abs(scaled - np.floor(scaled) - 0.5) < _TIE_MARGIN
    top = 10.0 ** SIGNIFICANT_DIGITS
    unsure = regular & (extreme | half | (scaled < top / 10)
                        | (scaled >= top - 1))
    digits = np.where(regular & ~unsure, np.copysign(np.rint(scaled), x), 0.0)
    return digits, exponent, unsure


def g_strings(values):
    """``values`` (1D) as an Arrow string array, each exactly as
    ``"%.10g" % value`` writes it."""
    import pyarrow as pa
    import pyarrow.compute as pc
    x = np.asarray(values, dtype=float)
    digits, exponent, unsure = ten_digits(x)
    lead = SIGNIFICANT_DIGITS - 1
    regular = digits != 0
    # %g: fixed notation for exponents -4 .. 9, scientific beyond
    scientific = regular & ((exponent < -4) | (exponent > lead))
    fixed = np.where(regular, digits / power_of_ten(
        lead - np.clip(exponent, -4, lead)), x)
    # Arrow prints a double nearest a decimal of ten digits or fewer as
    # those digits, in fixed notation for these exponents
    text = pc.cast(pa.array(fixed), pa.string())
    if scientific.any():
        e = exponent[scientific]
        mantissa = pc.cast(pa.array(digits[scientific] / 10.0 ** lead),
                           pa.string())
        sign = pc.if_else(pa.array(e < 0), "e-", "e+")
        power = pc.utf8_lpad(pc.cast(pa.array(np.abs(e)), pa.string()),
                             width=2, padding="0")
        text = pc.replace_with_mask(
            text, pa.array(scientific),
            pc.binary_join_element_wise(mantissa, sign, power, ""))
    if unsure.any():
        text = pc.replace_with_mask(
            text, pa.array(unsure),
            pa.array([f"%.{SIGNIFICANT_DIGITS}g" % v for v in x[unsure]],
                     type=pa.string()))
    return text


def shortest_strings(values):
    """``values`` (1D) as an Arrow string array, each in the shortest text
    that reads back as the same double."""
    import pyarrow as pa
    import pyarrow.compute as pc
    return pc.cast(pa.array(np.ascontiguousarray(values, dtype=float)),
                   pa.string())


def csv_lines(columns, strings):
    """The CSV lines (bytes, each ending in a newline) of ``columns``
    (equal-length 1D arrays), every number as ``strings`` (:func:`g_strings`
    or :func:`shortest_strings`) writes it."""
    import pyarrow as pa
    import pyarrow.csv as pacsv
    table = pa.table({str(k): strings(column)
                      for k, column in enumerate(columns)})
    sink = pa.BufferOutputStream()
    pacsv.write_csv(table, sink, pacsv.WriteOptions(
        include_header=False, quoting_style="none"))
    return sink.getvalue().to_pybytes()


def csv_blocks(columns, strings):
    """The CSV lines of ``columns`` (:func:`csv_lines`), in pieces of at
    most :data:`BLOCK_ROWS` rows."""
    columns = [np.asarray(column, dtype=float) for column in columns]
    if any(column.ndim != 1 or len(column) != len(columns[0])
           for column in columns):
        raise ValueError("the columns must be 1D arrays of one length")
    for start in range(0, len(columns[0]) if columns else 0, BLOCK_ROWS):
        yield csv_lines([column[start:start + BLOCK_ROWS]
                         for column in columns], strings)
