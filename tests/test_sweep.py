"""``mrdamper sweep`` (issue 14): each point's figures against the
independent flat models of ``tests/flat_models.py``, the same bytes from
local processes and a Dask cluster, a killed sweep resumed, bad input
refused before any work."""

import json
import math
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from cli_runner import Lines, mrdamper, mrdamper_here
from flat_models import flat_force
from mrdamper.pipelines.characterisation import (SAMPLES_PER_PERIOD, Point,
                                                 measure)

FIGURE_KEYS = ("peak_force_N", "min_force_N", "energy_per_cycle_J",
               "equivalent_damping_N_s_per_m", "force_at_peak_velocity_N")


@pytest.mark.parametrize("model, current, frequency, amplitude", [
    ("bw", 0.0, 0.5, 0.02), ("bw", 3.0, 2.0, 0.01),
    ("mbw", 1.5, 1.0, 0.015), ("mbw", 5.0, 3.0, 0.005)])
def test_a_point_is_the_flat_models_last_cycle(model, current, frequency,
                                               amplitude):
    """The figures against the flat model's force on a fine grid of the
    last cycle: the energy as the area of the force-displacement loop by
    the shoelace formula, the equivalent damping from it, the peaks and
    the force at the period's end."""
    cycles = 4
    row, cycle = measure(Point(model, current, frequency, amplitude, cycles))
    w = 2 * math.pi * frequency
    period = 1 / frequency
    times = np.linspace(0.0, cycles * period,
                        4 * cycles * SAMPLES_PER_PERIOD + 1)
    force = flat_force(model, current, amplitude, w, times)
    last = times >= (cycles - 1) * period - 1e-12
    F, x = force[last], amplitude * np.sin(w * times[last])
    # the loop is closed (x at the start and end of a period is 0)
    area = 0.5 * abs(np.sum(x[:-1] * F[1:] - x[1:] * F[:-1]))
    assert row["energy_per_cycle_J"] == pytest.approx(area, rel=2e-5)
    assert row["equivalent_damping_N_s_per_m"] == pytest.approx(
        area / (math.pi * w * amplitude ** 2), rel=2e-5)
    assert row["peak_force_N"] == pytest.approx(F.max(), abs=1e-3)
    assert row["min_force_N"] == pytest.approx(F.min(), abs=1e-3)
    assert row["force_at_peak_velocity_N"] == pytest.approx(F[-1],
                                                            abs=1e-5)
    assert cycle.shape == (4, SAMPLES_PER_PERIOD + 1)
    # the energy is the loop's area, and a damper dissipates
    assert row["energy_per_cycle_J"] > 0


GRID = ["--model", "bw", "--current", "0,2.5,5", "--frequency", "0.5:2:2",
        "--amplitude", "0.01,0.02", "--cycles", "3"]


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "local"
    done = mrdamper("sweep", *GRID, "--out", str(out), "--workers", "2")
    assert done.returncode == 0, done.stderr
    return out, done


def test_the_sweep_writes_its_files_and_a_progress_bar(local_sweep):
    out, done = local_sweep
    lines = (out / "sweep.csv").read_text().splitlines()
    assert lines[0].split(",") == [
        "model", "params", "current_A", "frequency_Hz", "amplitude_m",
        *FIGURE_KEYS]
    assert len(lines) == 1 + 3 * 2 * 2
    import pyarrow.parquet as pq
    table = pq.read_table(out / "sweep.parquet").to_pydict()
    rows = [line.split(",") for line in lines[1:]]
    assert table["energy_per_cycle_J"] == [float(r[7]) for r in rows]
    assert table["params"] == ["Table 3.1"] * 12
    # peak force grows with current at each frequency and amplitude
    by = {(float(r[2]), float(r[3]), float(r[4])): float(r[5]) for r in rows}
    for f in (0.5, 2.0):
        for X in (0.01, 0.02):
            assert by[(0.0, f, X)] < by[(2.5, f, X)] < by[(5.0, f, X)]
    assert "12/12 points (100 %)" in done.stderr and "left" in done.stderr
    assert sorted(p.name for p in (out / "figures").iterdir()) == sorted(
        f"{stem}.{ext}" for stem in (
            "map_peak_force_N", "map_equivalent_damping_N_s_per_m",
            "loops_force_velocity", "loops_force_displacement",
            "force_current")
        for ext in ("svg", "png"))
    assert (out / "sweep.rrd").stat().st_size > 10_000


def test_a_dask_cluster_gives_the_same_bytes(local_sweep, tmp_path):
    distributed = pytest.importorskip("distributed")
    out, _ = local_sweep
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                  processes=True, dashboard_address=None
                                  ) as cluster:
        done = mrdamper("sweep", *GRID, "--out", str(tmp_path / "dask"),
                        "--scheduler", cluster.scheduler_address)
    assert done.returncode == 0, done.stderr
    assert "Dask cluster" in done.stderr
    assert (tmp_path / "dask" / "sweep.csv").read_bytes() == \
        (out / "sweep.csv").read_bytes()


def test_a_killed_sweep_resumed_equals_an_uninterrupted_one(local_sweep,
                                                            tmp_path):
    out, _ = local_sweep
    target = tmp_path / "resumed"
    process = subprocess.Popen(
        [sys.executable, "-m", "mrdamper.cli", "sweep", *GRID, "--out",
         str(target), "--workers", "1"], stderr=subprocess.PIPE, text=True)
    # stopped once it says three points are saved
    Lines(process.stderr).until(lambda line: " 3/12 points" in line,
                                timeout=300)
    process.send_signal(signal.SIGTERM)
    process.wait(timeout=60)
    kept = len(list((target / "points").glob("*.npz")))
    assert 3 <= kept < 12 and not (target / "sweep.csv").exists()
    done = mrdamper("sweep", *GRID, "--out", str(target))
    assert done.returncode == 0, done.stderr
    assert f"{kept} of 12 points already" in done.stderr
    assert f"computing the other {12 - kept}" in done.stderr
    assert (target / "sweep.csv").read_bytes() == \
        (out / "sweep.csv").read_bytes()
    assert (target / "sweep.parquet").read_bytes() == \
        (out / "sweep.parquet").read_bytes()


BAD = [
    (["--current", ""], "argument --current: empty list"),
    (["--current", "1,,2"], "argument --current"),
    (["--current=-1,2"], "argument --current: -1 is outside"),
    (["--frequency", "0,1"], "argument --frequency: 0 is outside"),
    (["--frequency", "1:2"], "argument --frequency: '1:2' is not "
                             "start:stop:count"),
    (["--amplitude=-0.01"], "argument --amplitude: -0.01 is outside"),
    (["--amplitude", "2"], "argument --amplitude: 2 is outside"),
    (["--cycles", "0"], "argument --cycles"),
    (["--scheduler", "somewhere"], "argument --scheduler: 'somewhere' is not"),
]


def _grid_with(changes):
    base = {"--current": "0,5", "--frequency": "1", "--amplitude": "0.01"}
    args = list(changes)
    for option, value in base.items():
        if not any(a == option or a.startswith(option + "=") for a in args):
            args += [option, value]
    return args


@pytest.mark.parametrize("args, message", BAD,
                         ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_exits_2_and_writes_nothing(tmp_path, args, message):
    out = tmp_path / "out"
    done = mrdamper_here("sweep", *_grid_with(args), "--out", str(out))
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], done.stderr
    assert not out.exists()


def test_an_unreachable_scheduler_is_refused_within_seconds(tmp_path):
    pytest.importorskip("distributed")
    out = tmp_path / "out"
    started = time.monotonic()
    done = mrdamper("sweep", *_grid_with([]), "--out", str(out),
                    "--scheduler", "tcp://127.0.0.1:9", timeout=120)
    assert time.monotonic() - started < 30
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and \
        "argument --scheduler: cannot reach tcp://127.0.0.1:9" in lines[0], \
        done.stderr
    assert not out.exists()


def test_an_out_that_is_a_file_is_refused(tmp_path):
    out = tmp_path / "out"
    out.write_text("not a folder")
    done = mrdamper("sweep", *_grid_with([]), "--out", str(out))
    assert done.returncode == 2
    assert "argument --out:" in done.stderr and "is a file" in done.stderr
    assert out.read_text() == "not a folder"


def test_tune_and_identify_take_a_scheduler():
    for command in ("tune", "identify"):
        done = mrdamper(command, "--help")
        assert "--scheduler ADDRESS" in done.stdout
    done = mrdamper("tune", "--waveform", "sine", "--scheduler", "nowhere")
    assert done.returncode == 2
    assert "argument --scheduler" in done.stderr


def test_tune_on_a_dask_cluster_gives_the_local_result(tmp_path):
    """Tuning's global stage through the same executor: the same gains
    and score from a LocalCluster as from local processes."""
    distributed = pytest.importorskip("distributed")
    small = ["tune", "--waveform", "sine", "--global-points", "4",
             "--local-evaluations", "2", "--duration", "8"]
    local = mrdamper(*small, "--out", str(tmp_path / "local.json"))
    assert local.returncode == 0, local.stderr
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                  processes=True, dashboard_address=None
                                  ) as cluster:
        remote = mrdamper(*small, "--out", str(tmp_path / "dask.json"),
                          "--scheduler", cluster.scheduler_address)
    assert remote.returncode == 0, remote.stderr
    a, b = (json.loads((tmp_path / f"{k}.json").read_text())
            for k in ("local", "dask"))
    assert (a["gain_b"], a["gain_g"], a["score"]) == \
        (b["gain_b"], b["gain_g"], b["score"])


def test_tick_labels_are_the_grid_values_as_short_as_keeps_them_true():
    from mrdamper.cli.options import grid_list
    from mrdamper.reports.sweep import tick_labels
    parse = grid_list(0.0)
    assert tick_labels(parse("0.5:10:8")) == [
        "0.5", "1.86", "3.21", "4.57", "5.93", "7.29", "8.64", "10"]
    assert tick_labels(parse("0,0.5,1,2.5")) == ["0", "0.5", "1", "2.5"]
    # the log range: 0.1 * 100 ** (k / 4)
    values = parse("0.1:10:5:log")
    assert values == pytest.approx([0.1, 0.1 * 10 ** 0.5, 1, 10 ** 0.5, 10])
    assert tick_labels(values) == ["0.1", "0.316", "1", "3.16", "10"]


def test_the_figures_of_a_larger_grid(tmp_path):
    """The loops a panel per frequency and amplitude (6 x 2 of 8 x 2
    shown, and said), the maps' ticks at the grid's values, and the force
    against current labelled with the dynamic range computed here from
    sweep.csv."""
    import csv
    out = tmp_path / "out"
    done = mrdamper("sweep", "--current", "0:5:3", "--frequency", "0.5:10:8",
                    "--amplitude", "0.01,0.02", "--out", str(out))
    assert done.returncode == 0, done.stderr
    figures = out / "figures"

    def svg(stem):
        return (figures / f"{stem}.svg").read_text()
    loops = svg("loops_force_displacement")
    assert "6 of 8 frequencies, 2 of 2 amplitudes shown" in loops
    assert loops.count('id="axes_') == 6 * 2 + 1        # and the colour bar
    peak = svg("map_peak_force_N")
    for label in ("1.86", "8.64"):
        assert f">{label}</text>" in peak, label
    assert "1.85714" not in peak and "8.64286" not in peak
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    force = {(r["frequency_Hz"], r["amplitude_m"], float(r["current_A"])):
             float(r["force_at_peak_velocity_N"]) for r in rows}
    f, x = rows[0]["frequency_Hz"], rows[0]["amplitude_m"]
    ratio = force[(f, x, 5.0)] / force[(f, x, 0.0)]
    currents = svg("force_current")
    assert f"F(5 A)/F(0 A) = {ratio:.3g}" in currents
    assert "10 of 16 velocities" in currents
