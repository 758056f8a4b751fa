"""The one reader of recorded traces: columns by name or mapping, units in
headers converted to SI, uniform or not, and every fault named."""

import numpy as np
import pytest

from mrdamper.files.recordings import RecordingError, read_csv


def write(path, header, rows):
    path.write_text(",".join(header) + "\n" + "\n".join(
        ",".join(f"{v:.10g}" for v in row) for row in rows) + "\n")


def test_units_in_the_headers_are_converted_to_si(tmp_path):
    t = np.linspace(0.0, 0.2, 21)
    rows = np.column_stack([1e3 * t, 25.0 * np.sin(t), 1e3 * np.cos(t),
                            np.full_like(t, 0.75), 1.5 * t])
    path = tmp_path / "units.csv"
    write(path, ["t [ms]", "x (mm)", "i [mA]", "extra", "F [kN]"], rows)
    recording = read_csv(path, ("t", "x", "F"), optional=("i", "xdot"))
    np.testing.assert_allclose(recording.t, t, rtol=1e-12)
    np.testing.assert_allclose(recording.signals["x"], 0.025 * np.sin(t),
                               rtol=1e-9)
    np.testing.assert_allclose(recording.signals["i"], np.cos(t), rtol=1e-9)
    np.testing.assert_allclose(recording.signals["F"], 1500.0 * t,
                               rtol=1e-9)
    assert "xdot" not in recording.signals and "extra" not in recording.signals
    assert recording.units == {"t": "ms", "x": "mm", "F": "kN", "i": "mA"}


def test_columns_are_found_through_a_mapping_and_may_be_non_uniform(tmp_path):
    t = np.array([0.0, 0.1, 0.25, 0.3, 0.7])
    path = tmp_path / "mapped.csv"
    write(path, ["time", "position [cm]"], np.column_stack([t, 2 * t]))
    recording = read_csv(path, ("t", "x"),
                         columns={"t": "time", "x": "position"})
    np.testing.assert_allclose(recording.signals["x"], 0.02 * t)
    with pytest.raises(RecordingError, match="uniformly sampled"):
        read_csv(path, ("t", "x"), columns={"t": "time", "x": "position"},
                 uniform=True, purpose="this check")


@pytest.mark.parametrize("header, words", [
    (["t", "x [inch]"], ["column 'x [inch]'", "unknown unit 'inch'"]),
    (["t", "x [N]"], ["'N' is a unit of force, not of length"]),
    (["t [A]", "x"], ["'A' is a unit of current, not of time"]),
    (["t", "y"], ["missing column 'x'", "the header has t,y"]),
])
def test_a_bad_header_is_named(tmp_path, header, words):
    path = tmp_path / "bad.csv"
    write(path, header, [[0.0, 1.0], [1.0, 2.0]])
    with pytest.raises(RecordingError) as err:
        read_csv(path, ("t", "x"))
    for word in words:
        assert word in str(err.value)
    assert str(path) in str(err.value)


def test_tabs_a_byte_order_mark_and_decimal_commas(tmp_path):
    path = tmp_path / "tabs.csv"
    path.write_bytes("\ufefft [ms]\tF (kN)\n0\t1,5\n1\t-2,25\n".encode())
    recording = read_csv(path, ("t", "F"))
    np.testing.assert_allclose(recording.t, [0.0, 1e-3])
    np.testing.assert_allclose(recording.signals["F"], [1500.0, -2250.0])


def test_jitter_passes_a_dropped_sample_does_not(tmp_path):
    t = np.arange(60) / 1000.0
    t[1:-1] += np.random.default_rng(0).uniform(-5e-6, 5e-6, 58)
    path = tmp_path / "jitter.csv"
    write(path, ["t", "x"], np.column_stack([t, t]))
    assert len(read_csv(path, ("t", "x"), uniform=True).t) == 60
    write(path, ["t", "x"], np.column_stack([np.delete(t, 30),
                                             np.delete(t, 30)]))
    with pytest.raises(RecordingError, match="row 31 .*median step"):
        read_csv(path, ("t", "x"), uniform=True)


def test_limits_name_the_row_column_and_range(tmp_path):
    path = tmp_path / "limits.csv"
    write(path, ["t", "i [mA]"], [[0.0, 100.0], [0.1, 6000.0]])
    with pytest.raises(RecordingError) as err:
        read_csv(path, ("t", "i"), limits={"i": (0.0, 5.0, "0 to 5 A")})
    assert str(err.value) == (f"{path}: row 2 (line 3), column 'i': 6000 mA "
                              f"is outside 0 to 5 A")
