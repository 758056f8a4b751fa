"""The text of the CSV files: the plain CSV's numbers exactly as ``%.10g``
writes them, the SDI CSV's in the shortest form that reads back as the
same double, both written a block of rows at a time and atomically."""

import io

import numpy as np
import pytest

from mrdamper.files import csvtext
from mrdamper.files.csvtext import (BLOCK_ROWS, csv_blocks, csv_lines,
                                    g_strings, shortest_strings, ten_digits)
from mrdamper.files.staging import csv_rows

#: Values where a rounding to ten digits goes wrong first: ties of the
#: tenth digit (exact in binary), next to powers of ten, the ends of
#: %g's fixed notation, subnormals, the largest double, signed zeros and
#: what is not a number.
AWKWARD = [0.0, -0.0, np.nan, -np.nan, np.inf, -np.inf, 1.0, -1.0, 0.5,
           12345678905.0, 12345678915.0, 1234567890.5, 0.00012345678905,
           9999999999.5, 9999999999.4, 99999999995.0, 0.99999999995,
           0.999999999949, 1e-5, 1e-4, 9.9999999995e-5, 1e9, 1e10,
           9999999999.0, 123456789012345.0, 1e22, 1e-300, 1e300, 1e-291,
           5e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
           -1.5e-7, 0.1, 0.3, 1 / 3, 950.0, 105.4, 0.001, 2 ** 53, 2.0 ** -30]


def awkward_and_random(n, seed):
    """:data:`AWKWARD` and ``n`` random doubles of every sign and
    magnitude: spread over the whole exponent range, over %g's switch
    between fixed and scientific notation, integers, and samples of a
    run (time steps, a sine)."""
    rng = np.random.default_rng(seed)
    with np.errstate(over="ignore"):
        wide = rng.standard_normal(n) * 10.0 ** rng.uniform(-323, 308, n)
    near = rng.standard_normal(n) * 10.0 ** rng.integers(-8, 14, n)
    integers = np.round(rng.standard_normal(n) * 10.0 ** rng.integers(0, 16, n))
    t = np.arange(n) * 1e-3
    bits = rng.integers(0, 2 ** 63, n, dtype=np.uint64).view(np.float64)
    return np.concatenate([AWKWARD, wide, near, integers, t, np.sin(t),
                           bits])


def test_g_strings_are_python_g_format_exactly():
    """Every value's text equals Python's ``%.10g`` of it (the reference,
    one value at a time)."""
    values = awkward_and_random(20_000, seed=1)
    assert g_strings(values).to_pylist() == ["%.10g" % v for v in values]


def test_the_plain_csv_is_numpy_savetxt_byte_for_byte(tmp_path):
    """A CSV written by :func:`csv_rows` has the bytes ``numpy.savetxt(...,
    fmt="%.10g")`` gives, the header first, written in more than one block
    of rows."""
    values = awkward_and_random(BLOCK_ROWS + 1000, seed=2)
    rows = values[:len(values) // 6 * 6].reshape(-1, 6)
    assert len(rows) > BLOCK_ROWS
    path = tmp_path / "run.csv"
    with csv_rows(path, list("abcdef")) as write:
        write(rows[:1000])
        write(rows[1000:])
    expected = io.StringIO()
    expected.write("a,b,c,d,e,f\n")
    np.savetxt(expected, rows, delimiter=",", fmt="%.10g")
    assert path.read_bytes() == expected.getvalue().encode("ascii")


def test_the_plain_csv_to_stdout_is_the_same_text():
    rows = awkward_and_random(100, seed=3)[:600].reshape(-1, 3)
    out = io.StringIO()
    with csv_rows("-", ["a", "b", "c"], stdout=out) as write:
        write(rows)
    expected = io.StringIO()
    np.savetxt(expected, rows, delimiter=",", fmt="%.10g")
    assert out.getvalue() == "a,b,c\n" + expected.getvalue()


def test_ten_digits_leaves_only_near_ties_to_python():
    """The values the vectorised rounding passes on are few (ties, powers
    of ten, the ends of the range), and the rounding it keeps is the
    decimal one: digits * 10^(exponent - 9) within half a unit of the
    tenth digit of the value, checked in exact decimal arithmetic."""
    from decimal import Decimal
    values = awkward_and_random(2_000, seed=4)
    digits, exponent, unsure = ten_digits(values)
    regular = np.isfinite(values) & (values != 0)
    assert np.mean(unsure[regular]) < 0.05
    assert unsure[np.isin(values, [12345678905.0, 9999999999.5])].all()
    for v, d, e in zip(values[regular & ~unsure], digits[regular & ~unsure],
                       exponent[regular & ~unsure]):
        assert 1e9 <= abs(d) < 1e10
        unit = Decimal(10) ** int(e - 9)
        assert abs(Decimal(float(v)) - Decimal(int(d)) * unit) < unit / 2


def test_shortest_strings_read_back_exactly_and_are_shortest():
    """Each text reads back as the same double, with no more significant
    digits than Python's ``repr`` (the shortest that reads back) has."""
    values = awkward_and_random(5_000, seed=5)
    texts = shortest_strings(values).to_pylist()
    finite = np.isfinite(values)
    back = np.array([float(s) for s in texts])
    assert np.array_equal(back[finite], values[finite])
    assert np.array_equal(np.signbit(back[finite]), np.signbit(values[finite]))
    assert all(s == str(v) for s, v in zip(np.array(texts)[~finite],
                                          values[~finite]))

    def significant(text):
        mantissa = text.lstrip("-").split("e")[0].replace(".", "")
        return mantissa.strip("0") or "0"
    for s, v in zip(np.array(texts)[finite], values[finite]):
        assert significant(s) == significant(repr(float(v))), (s, repr(v))


def test_csv_blocks_cut_a_long_trace_into_blocks():
    n = 2 * BLOCK_ROWS + 7
    t = np.arange(n) * 1e-3
    blocks = list(csv_blocks([t, -t], shortest_strings))
    assert len(blocks) == 3
    assert b"".join(blocks) == csv_lines([t, -t], shortest_strings)
    lines = b"".join(blocks).decode().splitlines()
    assert len(lines) == n and lines[1] == "0.001,-0.001"


def test_a_failed_write_leaves_the_previous_file(tmp_path):
    path = tmp_path / "run.csv"
    path.write_text("old\n")
    with pytest.raises(RuntimeError):
        with csv_rows(path, ["a"]) as write:
            write(np.ones((10, 1)))
            raise RuntimeError("the run failed")
    assert path.read_text() == "old\n"
    assert list(tmp_path.iterdir()) == [path]


def test_rows_not_2d_are_refused_in_one_line(tmp_path):
    with pytest.raises(ValueError, match="^rows must be a 2D array, not 1D$"):
        with csv_rows(tmp_path / "run.csv", ["a"]) as write:
            write(np.ones(3))
    with pytest.raises(ValueError, match="^the columns must be 1D arrays "
                                         "of one length$"):
        list(csv_blocks([np.ones(3), np.ones(4)], g_strings))


def test_the_powers_of_ten_are_the_nearest_doubles():
    k = np.arange(-300, 301)
    assert all(csvtext.power_of_ten(k) == [float(f"1e{j}") for j in k])
