"""Measured records (``mrdamper.files.measured``) and ``mrdamper
validate``: the carried NEES records read as published, their defects
handled, bad records refused in one line, and a model scored on a force it
never reads."""

import csv
import gzip
import json
import math

import numpy as np
import pytest

from cli_runner import mrdamper, mrdamper_here
from mrdamper.constants.records import COMMAND_RANGE_V, RECORDS
from mrdamper.files.measured import (RUN_IN_S, MeasuredError, parse_columns,
                                     parse_window, read_measured)
from mrdamper.studies.validation import score


def raw(name):
    """The carried record's columns as the csv module reads the file."""
    with gzip.open(RECORDS[name].path, "rt", newline="") as f:
        rows = [r for r in csv.reader(f) if r]
    header = rows[0]
    return {h: [r[k] for r in rows[1:]] for k, h in enumerate(header) if h}


@pytest.fixture(scope="module")
def ranran():
    return read_measured("ranran_50")


@pytest.fixture(scope="module")
def ransim():
    return read_measured("ransim_u")


def test_the_published_layout_in_si_on_a_rebuilt_grid(ranran):
    columns = raw("ranran_50")
    printed = np.array(columns["t"], dtype=float)
    assert len(ranran.t) == len(printed)
    assert ranran.rate_hz == 3004.8
    # every printed time is the rebuilt one rounded to its last digit
    assert np.allclose(ranran.t, np.arange(len(printed)) / 3004.8,
                       rtol=0, atol=1e-12)
    digits = [10.0 ** -len(c.split(".")[1]) if "." in c else 1.0
              for c in columns["t"]]
    assert np.all(np.abs(ranran.t - printed) <= 0.5 * np.array(digits)
                  * 1.0001)
    assert np.allclose(ranran.x, np.array(columns["D"], float) * 0.01)
    assert np.allclose(ranran.xdot, np.array(columns["V"], float) * 0.01)
    assert np.array_equal(ranran.F, np.array(columns["F"], float))
    assert ranran.command_unit == "V"
    assert any("rebuilt" in w for w in ranran.warnings)


def test_the_command_clipped_to_the_driver_range_with_its_count(ranran):
    command = np.array(raw("ranran_50")["Y"], dtype=float)
    low, high = COMMAND_RANGE_V
    assert np.array_equal(ranran.command, np.clip(command, low, high))
    outside = int(((command < low) | (command > high)).sum())
    said = [w for w in ranran.warnings if w.startswith("command")]
    assert len(said) == 1 and f"{outside} of {len(command)}" in said[0]
    assert f"{command.min():.4g}" in said[0]


def test_the_saturated_force_is_left_out(ransim):
    """The issue's count: 217 samples at 4545.4545 N after 19.55 s."""
    out = ~ransim.valid
    assert out.sum() == 217
    assert np.all(ransim.F[out] == 4545.4545)
    assert ransim.t[out].min() >= 19.55
    assert np.all(ransim.F[ransim.valid] < 4545.4545)
    assert any("saturated" in w for w in ransim.warnings)


def test_a_window_runs_in_then_scores_inside(ranran):
    part = ranran.window(20.95, None)
    t = part.t + part.start_s
    assert t[0] == pytest.approx(20.95 - RUN_IN_S, abs=1 / 3004.8)
    assert t[-1] == pytest.approx(ranran.t[-1])
    assert np.all(t[part.valid] >= 20.95)
    assert part.valid.sum() == np.sum(ranran.t >= 20.95)
    with pytest.raises(MeasuredError, match="not inside"):
        ranran.window(24.0, 30.0)


def test_windows_and_columns_parse():
    assert parse_window("17.25:") == (17.25, None)
    assert parse_window(":3") == (None, 3.0)
    with pytest.raises(MeasuredError, match="START:END"):
        parse_window("3")
    assert parse_columns("x=D[cm],v=Y [V]") == {"x": ("D", "cm"),
                                               "v": ("Y", "V")}
    with pytest.raises(MeasuredError, match="unknown signal"):
        parse_columns("q=D")


def write(path, header, rows):
    path.write_text(",".join(header) + "\n" + "".join(
        ",".join(str(c) for c in row) + "\n" for row in rows))
    return path


def synthetic_rows(count=400, rate=1000.0, digits=None):
    """t, x [cm], v [V], F [N] rows of a sine stroke at 2 Hz."""
    rows = []
    for k in range(count):
        t = k / rate
        cell = f"{t:.{digits}g}" if digits else repr(t)
        rows.append([cell, 0.5 * math.sin(4 * math.pi * t),
                     1.0 if k % 100 < 50 else 0.0,
                     100.0 * math.cos(4 * math.pi * t) + (k % 7)])
    return rows


def test_rounded_time_without_a_rate_column_is_fitted(tmp_path):
    path = write(tmp_path / "r.csv", ["t", "x [cm]", "v [V]", "F"],
                 synthetic_rows(3000, rate=2999.7, digits=5))
    record = read_measured(str(path))
    assert record.rate_hz == pytest.approx(2999.7, rel=1e-6)
    assert any("a fit of the printed times" in w for w in record.warnings)
    assert any("differentiated" in w for w in record.warnings)
    with pytest.raises(MeasuredError, match="--sample-rate 3000"):
        read_measured(str(path), sample_rate=3000.0)


BAD = [
    ("nan", lambda rows: rows[5].__setitem__(3, ""), "row 6"),
    ("unsorted", lambda rows: rows.insert(20, rows.pop(10)), "sorted"),
    ("saturated", lambda rows: [r.__setitem__(3, 4545.45) for r in rows],
     "saturated"),
]


@pytest.mark.parametrize("name, spoil, says", BAD, ids=[b[0] for b in BAD])
def test_a_bad_record_is_one_line_and_nothing_written(tmp_path, name, spoil,
                                                      says):
    rows = synthetic_rows()
    spoil(rows)
    path = write(tmp_path / "r.csv", ["t", "x [cm]", "v [V]", "F [N]"], rows)
    out = tmp_path / "v.json"
    done = mrdamper_here("validate", "--params", "spencer1997", "--csv",
                    str(path), "--json", str(out))
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and says in done.stderr, done.stderr
    assert not out.exists()


@pytest.mark.parametrize("header, says", [
    (["t", "x [cm]", "v [V]"], "missing column F"),
    (["t", "x [V]", "v [V]", "F"], "'V' is a unit of voltage"),
    (["t", "x [cm]", "v [V]", "F [kN]"], None),
])
def test_columns_and_units_by_name(tmp_path, header, says):
    rows = [r[:len(header)] for r in synthetic_rows()]
    path = write(tmp_path / "r.csv", header, rows)
    if says is None:
        record = read_measured(str(path))
        assert record.F[0] == pytest.approx(1e5)     # kN read as N
        return
    done = mrdamper("validate", "--params", "spencer1997", "--csv", str(path))
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and says in done.stderr, done.stderr


def test_score_against_a_known_offset():
    """A model off by a constant c: RMS |c|, mean error c, R² = 1 - c² /
    var(F), NRMSE² = 1 - R²; samples outside the mask do not count."""
    t = np.linspace(0, 1, 1001)
    measured = 300.0 * np.sin(2 * np.pi * 3 * t)
    model = measured + 12.0
    valid = np.ones_like(t, dtype=bool)
    model[:100], valid[:100] = 1e6, False
    s = score(measured, model, valid)
    var = np.var(measured[valid])
    assert s.rms_N == pytest.approx(12.0)
    assert s.mean_error_N == pytest.approx(12.0)
    assert s.r2 == pytest.approx(1 - 144.0 / var)
    assert s.nrmse ** 2 == pytest.approx(1 - s.r2)
    assert s.samples == 901


def test_the_model_never_reads_the_measured_force(ranran):
    """Scrambling the record's force changes the score, not the model's
    force."""
    from dataclasses import replace
    from mrdamper.constants.spencer1997 import MODIFIED_BOUC_WEN
    from mrdamper.studies.validation import validate
    part = ranran.window(21.0, 21.3)
    scrambled = replace(part, F=np.random.default_rng(0).permutation(part.F))
    a, = validate("mbw", MODIFIED_BOUC_WEN, part, [(21.0, 21.3)])
    b, = validate("mbw", MODIFIED_BOUC_WEN, scrambled, [(21.0, 21.3)])
    assert np.array_equal(a.force, b.force)
    assert a.score.rms_N != b.score.rms_N


def test_spencer_parameters_on_the_held_out_window(tmp_path):
    """Spencer et al. 1997's published set on the last 15 % of ranran_50,
    against the same window scored independently (the issue: 60.2 N,
    R² 0.927): within 5 %; and the figure, traces and JSON written."""
    out = tmp_path / "v.json"
    done = mrdamper("validate", "--params", "spencer1997", "--csv",
                    "ranran_50", "--window", "20.95:", "--json", str(out),
                    "--figure", str(tmp_path / "v.png"), "--rrd",
                    str(tmp_path / "v.rrd"))
    assert done.returncode == 0, done.stderr
    window, = json.loads(out.read_text())["windows"]
    assert window["rms_N"] == pytest.approx(60.2, rel=0.05)
    assert window["r2"] == pytest.approx(0.927, abs=0.01)
    assert (tmp_path / "v.png").stat().st_size > 10_000
    assert (tmp_path / "v.rrd").stat().st_size > 10_000
    # each of the reader's warnings once, on stderr
    assert done.stderr.count("clipped") == 1
    assert "never its force" in done.stdout


def test_params_for_a_current_refused_on_a_voltage_record(tmp_path):
    params = tmp_path / "p.json"
    params.write_text(json.dumps({"model": "bw", "params": {}}))
    done = mrdamper("validate", "--params", str(params), "--csv", "ranran_50")
    assert done.returncode == 2
    assert "command in A" in done.stderr and "in V" in done.stderr


def test_a_network_trained_by_identify_is_read_back_by_validate(tmp_path):
    """``identify --model nn`` on part of a record writes the trained
    network; ``validate`` runs that file over the same window and finds
    the RMS error identify printed (the same weights, the same run)."""
    out = tmp_path / "nn.json"
    done = mrdamper("identify", "--model", "nn", "--csv", "ranran_50",
                    "--window", "2:4", "--out", str(out))
    assert done.returncode == 0, done.stderr
    printed = float(done.stdout.split("RMS error ")[1].split(" N")[0])
    data = json.loads(out.read_text())
    assert data["model"] == "nn" and data["command"] == "V"
    scored = tmp_path / "v.json"
    done = mrdamper("validate", "--params", str(out), "--csv", "ranran_50",
                    "--window", "2:4", "--json", str(scored))
    assert done.returncode == 0, done.stderr
    window, = json.loads(scored.read_text())["windows"]
    assert window["rms_N"] == pytest.approx(printed, abs=0.01)
    # a network is no parameter file of a thesis model
    done = mrdamper("identify", "--model", "nn", "--csv", str(out))
    assert done.returncode == 2 and done.stderr.count("\n") == 1


def test_simulate_plays_a_record_as_validate_does(tmp_path):
    """``simulate --motion RECORD --current-profile RECORD`` with a
    parameter file for a voltage command runs the model validate runs
    (from rest at the record's start): the same force; Table 3.1's
    parameters (a current) are refused for the record's voltage."""
    from mrdamper.constants.spencer1997 import MODIFIED_BOUC_WEN
    from mrdamper.studies.validation import model_force
    params = tmp_path / "spencer.json"
    params.write_text(json.dumps({"model": "mbw", "command": "V",
                                  "params": dict(MODIFIED_BOUC_WEN)}))
    csv_out = tmp_path / "run.csv"
    # the output grid on the record's samples: 1502 steps at its rate
    duration = repr(1502 / 3004.8)
    done = mrdamper("simulate", "--motion", "ranran_50", "--current-profile",
                    "ranran_50", "--params", str(params), "--duration",
                    duration, "--samples-per-second", "3004.8", "--csv",
                    str(csv_out))
    assert done.returncode == 0, done.stderr
    rows = np.loadtxt(csv_out, delimiter=",", skiprows=1)
    header = csv_out.read_text().splitlines()[0].split(",")
    t, force = rows[:, header.index("t")], rows[:, header.index("F")]
    record = read_measured("ranran_50").window(None, float(duration))
    ours = model_force("mbw", dict(MODIFIED_BOUC_WEN), record)
    assert len(t) == len(record.t) == 1503
    assert np.allclose(t, record.t, atol=1e-9)
    assert np.max(np.abs(force - ours)) < 1e-3 * np.max(np.abs(ours))
    done = mrdamper("simulate", "--motion", "ranran_50", "--current-profile",
                    "ranran_50", "--duration", "0.5")
    assert done.returncode == 2 and "command is in V" in done.stderr


def test_a_record_beyond_the_memory_is_refused_before_it_is_read(
        monkeypatch, tmp_path):
    """The estimate (text size, a gzip file's from its trailer) against
    the memory available, before any parsing."""
    import gzip as gz
    from mrdamper.files import measured, staging
    path = tmp_path / "r.csv.gz"
    text = "t,x [cm],v [V],F\n" + "".join(f"{k / 1000!r},0.1,1,{k % 9}\n"
                                          for k in range(5000))
    path.write_bytes(gz.compress(text.encode()))
    assert measured.text_bytes(path) == len(text)
    monkeypatch.setattr(staging, "available_memory", lambda: 10 * len(text))
    assert len(read_measured(str(path)).t) == 5000
    monkeypatch.setattr(staging, "available_memory", lambda: 5 * len(text))
    with pytest.raises(MeasuredError, match="more than the"):
        read_measured(str(path))
