"""``mrdamper identify`` on a measured record (:mod:`mrdamper.files.measured`):
bad records answered by one line and exit status 2 with nothing written,
the reader's warnings printed once each, the command's unit in the
output file."""

import json

import numpy as np
import pytest

from mrdamper.cli import main

RATE = 1000.0


def nees_rows(count=400, seed=0):
    """A small record in the published NEES layout (t s, A, D cm, Y V,
    fs, V cm/s, F N), a Bingham-like force."""
    rng = np.random.default_rng(seed)
    t = np.arange(count) / RATE
    d = 0.5 * np.sin(2 * np.pi * 3 * t)                          # cm
    v = 0.5 * 2 * np.pi * 3 * np.cos(2 * np.pi * 3 * t)          # cm/s
    y = np.where((t * 4).astype(int) % 2, 2.25, 0.0)
    f = 200 * np.sign(v) + 0.01 * 100 * v + rng.normal(0, 2, count) - 50
    rows = [["t", "A", "D", "Y", "fs", "V", "F", ""]]
    for k in range(count):
        rows.append([f"{t[k]:.6f}", "0", f"{d[k]:.6f}", f"{y[k]:.4f}",
                     f"{RATE:g}" if k == 0 else "", f"{v[k]:.6f}",
                     f"{f[k]:.4f}", ""])
    return rows


def write(path, rows):
    path.write_text("\n".join(",".join(r) for r in rows) + "\n")


def _set(row, column, value):
    def change(rows):
        header = rows[0]
        rows[row][header.index(column)] = value
        return rows
    return change


def _swap_times(rows):
    rows[10][0], rows[11][0] = rows[11][0], rows[10][0]
    return rows


def _drop(column):
    def change(rows):
        k = rows[0].index(column)
        return [r[:k] + r[k + 1:] for r in rows]
    return change


def _saturate(rows):
    k = rows[0].index("F")
    for r in rows[1:]:
        r[k] = "4545.4545"
    return rows


def _unit(rows):
    rows[0] = ["t [s]", "A", "x [N]", "v [V]", "fs", "xdot [cm/s]", "F [N]", ""]
    return rows


@pytest.mark.parametrize("change, words", [
    (_set(7, "F", "nan"), ["row 7", "'F'"]),
    (_swap_times, ["row", "sorted"]),
    (_drop("F"), ["missing column", "F"]),
    (_unit, ["'x [N]'", "force"]),
    (_saturate, ["saturated", "throughout"]),
], ids=["nan", "unsorted", "missing", "unit", "saturated"])
def test_bad_record_exits_2_with_one_line(tmp_path, capsys, change, words):
    path, out = tmp_path / "record.csv", tmp_path / "fit.json"
    write(path, change(nees_rows()))
    assert main(["identify", "--model", "bingham", "--csv", str(path),
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    for word in words:
        assert word in err, (word, err)
    assert list(tmp_path.iterdir()) == [path]


def test_bad_window_and_columns_exit_2(tmp_path, capsys):
    path, out = tmp_path / "record.csv", tmp_path / "fit.json"
    write(path, nees_rows())
    for extra in (["--window", "5:9"], ["--window", "abc"],
                  ["--columns", "x=Q[cm]"]):
        assert main(["identify", "--model", "bingham", "--csv", str(path),
                     "--out", str(out), *extra]) == 2
        assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not out.exists()


def test_a_record_is_fitted_with_its_warnings_once_and_its_unit(tmp_path,
                                                                capsys):
    path, out = tmp_path / "record.csv", tmp_path / "fit.json"
    rows = nees_rows()
    rows[5][rows[0].index("Y")] = "-0.3"            # clipped, warned
    write(path, rows)
    assert main(["identify", "--model", "bingham", "--csv", str(path),
                 "--out", str(out), "--window", "0.05:", "--budget", "60",
                 "--workers", "1", "--backend", "python"]) == 0
    captured = capsys.readouterr()
    warnings = [line for line in captured.err.splitlines()
                if line.startswith("warning:")]
    assert len(warnings) == len(set(warnings)) >= 2
    assert any("clipped" in line for line in warnings)
    assert "driver voltage (V)" in captured.out
    saved = json.loads(out.read_text())
    assert saved["command"] == "V"
    assert saved["fit"]["samples"] == 400 - 50      # the window's, no run-in
    assert saved["params"]["f0"] == pytest.approx(-50.0, abs=3.0)
    assert saved["params"]["fca"] == pytest.approx(200.0, rel=0.05)
