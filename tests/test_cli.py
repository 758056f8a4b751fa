"""The command line as a user meets it."""

import csv
import re
import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from mrdamper.blocks.dynamics import hysteresis_bound
from flat_models import BW, flat_force
from cli_runner import main_exit, mrdamper




def test_console_command_is_installed():
    assert shutil.which("mrdamper"), "pip install -e . provides `mrdamper`"


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


@pytest.mark.parametrize("model, columns", [
    ("bw", ["t", "x", "xdot", "i", "u", "z", "F"]),
    ("mbw", ["t", "x", "xdot", "i", "u", "z", "y", "F"]),
])
def test_simulate_writes_the_csv(tmp_path, model, columns):
    path = tmp_path / "run.csv"
    done = mrdamper("simulate", "--model", model, "--current", "2",
                    "--amplitude", "0.5", "--omega", "2", "--duration", "3",
                    "--csv", str(path))
    assert done.returncode == 0, done.stderr
    header, data = read_csv(path)
    assert header == columns
    assert len(data) >= 3 * 1000
    t = data[:, 0]
    assert t[0] == 0 and t[-1] == pytest.approx(3.0)
    assert np.allclose(data[:, 1], 0.5 * np.sin(2 * t), atol=1e-9)
    assert np.allclose(data[:, 2], np.cos(2 * t), atol=1e-9)
    reference = flat_force(model, 2.0, 0.5, 2.0, t)
    assert np.allclose(data[:, -1], reference, rtol=0,
                       atol=1e-6 * np.abs(reference).max())
    assert not list(tmp_path.glob(".*.tmp"))


def test_simulate_defaults(tmp_path):
    path = tmp_path / "run.csv"
    done = mrdamper("simulate", "--csv", str(path))
    assert done.returncode == 0, done.stderr
    header, data = read_csv(path)
    assert len(data) >= 10 * 1000 and data[-1, 0] == pytest.approx(10.0)
    assert data[:, -1].max() == pytest.approx(175.9, abs=0.05)


BAD = [
    (["--model", "spencer"], "--model"),
    (["--current", "-1"], "--current"),
    (["--current", "nan"], "--current"),
    (["--current", "inf"], "--current"),
    (["--current", "two"], "--current"),
    (["--amplitude", "-0.1"], "--amplitude"),
    (["--amplitude", "inf"], "--amplitude"),
    (["--omega", "-1"], "--omega"),
    (["--omega", "0"], "--omega"),
    (["--omega", "nan"], "--omega"),
    (["--duration", "-5"], "--duration"),
    (["--duration", "0"], "--duration"),
    (["--duration", "inf"], "--duration"),
    # a driver voltage beyond the driver's 0-2.25 V, for a damper whose
    # parameters take one
    (["--params", "spencer1997", "--current", "4"],
     "--current: 4 V is outside the damper's command range, 0-2.25 V"),
    (["--params", "spencer1997", "--current", "0@0,3@1"], "--current: 3 V"),
]


@pytest.mark.parametrize("args, option", BAD)
def test_simulate_refuses_bad_input(tmp_path, args, option, capsys):
    # in this process (the command line's main, as a new process runs it),
    # to spare a process start per case
    path = tmp_path / "run.csv"
    code = main_exit(["simulate", *args, "--csv", str(path)])
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and option in lines[0], err
    assert list(tmp_path.iterdir()) == []


def test_reproduce_table_4_1(reproduced):
    out, results, _ = reproduced
    rows = {r["current_A"]: r for r in results["table_4_1"]}
    assert sorted(rows) == [0, 1, 2, 3, 4, 5]
    assert rows[0]["peak_N"] == pytest.approx(175.9, abs=0.05)
    assert rows[0]["thesis_peak_N"] == 175.9
    z_max = hysteresis_bound(BW)
    for current, row in rows.items():
        # Independent: the saturated branch of the equations at 1 m/s.
        expected = ((BW["alpha_a"] + BW["alpha_b"] * current) * z_max
                    + BW["c0a"] + BW["c0b"] * current)
        assert row["peak_N"] == pytest.approx(expected, abs=0.01)
        assert row["deviation_pct"] == pytest.approx(
            100 * (row["peak_N"] - row["thesis_peak_N"]) / row["thesis_peak_N"],
            abs=1e-4)
    assert rows[1]["verdict"] == "not reproduced"
    assert rows[0]["verdict"] == "reproduced"


def test_reproduce_bw_vs_mbw_and_solver(reproduced):
    out, results, _ = reproduced
    cmp = results["bw_vs_mbw"]
    t = np.linspace(0, 10, 10001)
    bw, mbw = flat_force("bw", 0, 1, 1, t), flat_force("mbw", 0, 1, 1, t)
    assert cmp["bw_peak_N"] == pytest.approx(bw.max(), abs=1e-3)
    assert cmp["mbw_peak_N"] == pytest.approx(mbw.max(), abs=1e-3)
    assert cmp["rms_difference_N"] == pytest.approx(
        np.sqrt(np.mean((bw - mbw) ** 2)), abs=1e-3)
    solver = results["solver"]
    assert {"method", "rtol", "atol", "max_step"} <= set(solver)
    # reproduce runs on the default backend, the compiled one: its bound
    # of docs/conventions.md
    assert results["solver"]["backend"] == "compiled"
    assert results["convergence"]["max_peak_change_N"] <= 1e-9


def test_reproduce_figures(reproduced):
    out, results, done = reproduced
    for k in range(1, 7):
        svg = out / "figures" / f"fig4_{k}.svg"
        png = out / "figures" / f"fig4_{k}.png"
        assert png.stat().st_size > 10_000
        text = " ".join(t.text or "" for t in ET.parse(svg).iter()
                        if t.tag.endswith("text"))
        assert f"Figure 4.{k}" in text and "Force (N)" in text
    # a progress line per run, in the one reporter's form
    assert re.search(r"^reproduce: \[[#.]+\] 1/\d+ runs \(\d+ %\), .* s "
                     r"left: bw_vs_mbw/bw in [0-9.]+ s$", done.stderr, re.M)


def test_reproduce_tracking(reproduced):
    out, results, _ = reproduced
    rows = {r["waveform"]: r for r in results["tracking"]}
    assert sorted(rows) == ["sawtooth", "sine", "square"]
    assert rows["sine"]["thesis_actual_peak_N"] == 954.0
    assert rows["sawtooth"]["thesis_desired_peak_N"] == 942.9
    # the square-wave gains sit at Imax: the peak is the 5 A open-loop peak
    assert rows["square"]["time_at_imax"] > 0.95
    assert rows["square"]["actual_peak_N"] == pytest.approx(1228.55, abs=0.1)
    for k in (7, 8, 9):
        assert (out / "figures" / f"fig4_{k}.svg").exists()


def test_reproduce_trials_and_tuned_gains(reproduced):
    out, results, _ = reproduced
    trials = results["trials"]
    assert len(trials) == 12 + 20 + 10
    for row in results["tuned"]:
        mine = [t["rms_error_N"] for t in trials if t["waveform"] == row["waveform"]]
        assert row["rms_error_N"] < min(mine)
        assert row["best_trial_rms_error_N"] == min(mine)


def test_tuned_scores_agree_with_the_flat_loop(reproduced):
    """The reported RMS error of each tuned gain pair, recomputed with the
    independent flat closed loop over the whole second period [2 pi, 4 pi]
    (trapezoid rule on a grid of 6284 steps per period)."""
    from flat_models import flat_tracking
    _, results, _ = reproduced
    t = np.linspace(0, 4 * np.pi, 2 * 6284 + 1)
    window = slice(6284, None)
    for row in results["tuned"]:
        Fc, F, i = flat_tracking(row["waveform"], row["gain_b"], row["gain_g"], t)
        error = (F - Fc)[window] ** 2
        rms = np.sqrt(np.trapezoid(error, t[window]) / (2 * np.pi))
        assert row["rms_error_N"] == pytest.approx(rms, abs=0.01)
