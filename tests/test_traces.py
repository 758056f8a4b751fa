"""Rerun traces: what the .rrd file holds is what was simulated, the viewer's
own verifier accepts the file, and a failure leaves no partial file."""

import shutil
import subprocess
from dataclasses import replace

import numpy as np
import pytest
from rerun.chunk import RrdReader

from mrdamper.engine.runs import MODELS
from mrdamper.engine.simulation import Scenario, simulate
from mrdamper.reports.traces.blueprint import _tab, time_axis
from mrdamper.reports.traces.layout import Run
from mrdamper.reports.traces.views import run_views
from mrdamper.reports.traces.writer import write_run_traces


def read_rrd(path):
    """Entity path -> {"time": seconds, "scalars": values} for temporal scalar
    series, and entity path -> (n, 2) points for static 2D line strips."""
    series, strips = {}, {}
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        names = batch.schema.names
        if not chunk.is_static and "Scalars:scalars" in names:
            t = batch.column("time").cast("int64").to_numpy() * 1e-9
            values = np.array([v[0] for v in
                               batch.column("Scalars:scalars").to_pylist()])
            entry = series.setdefault(chunk.entity_path,
                                      {"time": [], "scalars": []})
            entry["time"].append(t)
            entry["scalars"].append(values)
        if chunk.is_static and "LineStrips2D:strips" in names:
            strip = batch.column("LineStrips2D:strips").to_pylist()[-1][0]
            strips[chunk.entity_path] = np.array(strip)
    for entry in series.values():
        t = np.concatenate(entry["time"])
        order = np.argsort(t, kind="stable")
        entry["time"] = t[order]
        entry["scalars"] = np.concatenate(entry["scalars"])[order]
    return series, strips


@pytest.fixture(scope="module")
def short_runs():
    """A Bouc-Wen run at 2 A and a modified Bouc-Wen run at 0 A, 2 s each."""
    runs = []
    for model, current in (("bw", 2.0), ("mbw", 0.0)):
        scenario = Scenario(f"short/{model}_{current:g}A", model=model,
                            inputs={"i": current}, duration=2.0)
        runs.append((scenario, simulate(MODELS[model](), scenario)))
    return runs


@pytest.fixture(scope="module")
def short_rrd(short_runs, tmp_path_factory):
    path = tmp_path_factory.mktemp("traces") / "short.rrd"
    write_run_traces(path, short_runs)
    return path


def test_every_signal_reads_back_equal_to_the_simulation(short_runs, short_rrd):
    series, _ = read_rrd(short_rrd)
    for scenario, response in short_runs:
        model_signals = ["F", "x", "xdot", "i", "u", "z"] + (
            ["y"] if scenario.model == "mbw" else [])
        for signal in model_signals:
            entry = series[f"/{scenario.name}/{signal}"]
            np.testing.assert_allclose(entry["time"], response.time,
                                       rtol=0, atol=1e-9)
            if signal == "i":
                expected = np.full(response.time.shape, scenario.inputs["i"])
            else:
                expected = response.outputs[signal]
            np.testing.assert_array_equal(entry["scalars"], expected)
        # The Bouc-Wen model has no internal displacement y, no run here a
        # desired force Fc.
        assert f"/{scenario.name}/Fc" not in series
        if scenario.model == "bw":
            assert f"/{scenario.name}/y" not in series


def test_logged_excitation_is_the_sine_wave(short_runs, short_rrd):
    series, _ = read_rrd(short_rrd)
    for scenario, _ in short_runs:
        x = series[f"/{scenario.name}/x"]
        xdot = series[f"/{scenario.name}/xdot"]
        np.testing.assert_allclose(x["scalars"], np.sin(x["time"]), atol=1e-12)
        np.testing.assert_allclose(xdot["scalars"], np.cos(xdot["time"]),
                                   atol=1e-12)


def test_force_velocity_and_displacement_curves(short_runs, short_rrd):
    _, strips = read_rrd(short_rrd)
    for scenario, response in short_runs:
        for abscissa in ("xdot", "x"):
            points = strips[f"/{scenario.name}/F_vs_{abscissa}"]
            expected = np.column_stack([response.outputs[abscissa],
                                        response.outputs["F"]])
            # Rerun stores 2D positions as float32.
            np.testing.assert_allclose(points, expected, rtol=1e-6, atol=1e-6)


def _axes_labels(path):
    """Entity -> (positions, labels) of the static labelled 2D points."""
    found = {}
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        if chunk.is_static and "Points2D:labels" in batch.schema.names:
            found[chunk.entity_path] = (
                np.array(batch.column("Points2D:positions").to_pylist()[-1]),
                batch.column("Points2D:labels").to_pylist()[-1])
    return found


def test_every_2d_view_has_ticks_and_named_axes(short_runs, short_rrd):
    """Rerun's 2D views draw no axes: each force-velocity and
    force-displacement view carries its own, tick labels that print the
    values they stand at, spanning the curves (the runs' largest
    |abscissa| and |F|, computed here), and each axis named with its
    unit."""
    labels = _axes_labels(short_rrd)
    names = [s.name for s, _ in short_runs]
    units = {"xdot": "m/s", "x": "m"}
    for abscissa, unit in units.items():
        path = f"/{names[0]}/axes_F_vs_{abscissa}/labels"
        positions, texts = labels[path]
        assert f"{abscissa} ({unit})" in texts and "F (N)" in texts
        span = max(np.max(np.abs(r.outputs[abscissa])) for _, r in short_runs)
        force = max(np.max(np.abs(r.outputs["F"])) for _, r in short_runs)
        ticks = [(p, float(t)) for p, t in zip(positions, texts)
                 if t not in (f"{abscissa} ({unit})", "F (N)")]
        x_ticks = [v for p, v in ticks if np.isclose(p[0], v, rtol=1e-6,
                                                     atol=1e-9 * span)]
        f_ticks = [v for p, v in ticks if np.isclose(p[1], v, rtol=1e-6,
                                                     atol=1e-9 * force)]
        assert len(x_ticks) >= 3 and len(f_ticks) >= 3, texts
        # the ticks reach at least half way to the curves' extremes, and
        # not beyond them
        assert 0.5 * span <= max(x_ticks) <= span * (1 + 1e-6)
        assert 0.5 * force <= max(f_ticks) <= force * (1 + 1e-6)
        assert 0.0 in x_ticks and 0.0 in f_ticks


def test_a_thesis_tab_gives_the_time_plot_the_width(short_runs):
    """A tab of time views and 2D views (a run's force and current, its
    force against velocity and displacement): each time view alone on its
    row, on its own time axis from 0 to the runs' end, the 2D views on one
    row below."""
    import rerun.blueprint as rrb
    runs = [Run(s.name, s.name, r) for s, r in short_runs]
    views = run_views(runs, group="runs")
    tab = _tab("runs", views, {r.name: r for r in runs})
    assert isinstance(tab, rrb.Vertical)
    *top, bottom = tab.contents
    assert len(top) == 2 and all(isinstance(v, rrb.TimeSeriesView)
                                 for v in top)
    assert isinstance(bottom, rrb.Horizontal) and len(bottom.contents) == 2
    end = max(float(r.time[-1]) for _, r in short_runs)
    axis = time_axis(runs)
    assert axis is not None
    range_ = axis.view_range.as_arrow_array().to_pylist()[0]
    assert range_ == {"start": 0, "end": int(round(end * 1e9))}, range_


def test_file_carries_a_blueprint_with_a_view_per_figure(short_rrd):
    reader = RrdReader(short_rrd)
    assert len(reader.recordings()) == 1
    assert len(reader.blueprints()) == 1


def test_rerun_verifies_the_file(short_rrd):
    rerun = shutil.which("rerun")
    assert rerun, "the rerun CLI comes with rerun-sdk"
    done = subprocess.run([rerun, "rrd", "verify", str(short_rrd)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    # And it is not a verifier that accepts anything.
    broken = short_rrd.with_name("broken.rrd")
    broken.write_bytes(short_rrd.read_bytes()[: short_rrd.stat().st_size // 2])
    done = subprocess.run([rerun, "rrd", "verify", str(broken)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode != 0


def test_a_failure_leaves_the_previous_file_and_no_temporary(
        short_runs, tmp_path, monkeypatch):
    import mrdamper.reports.traces.writer as writer
    path = tmp_path / "runs.rrd"
    path.write_bytes(b"previous")

    def fail(*args, **kwargs):
        raise RuntimeError("logging failed")

    monkeypatch.setattr(writer, "_log_curves", fail)
    with pytest.raises(RuntimeError, match="logging failed"):
        write_run_traces(path, short_runs)
    assert path.read_bytes() == b"previous"
    assert [p.name for p in tmp_path.iterdir()] == ["runs.rrd"]


def test_tracking_runs_log_the_desired_force(tmp_path):
    from mrdamper.engine.runs import run as run_tracking
    from mrdamper.studies.tracking import tracking_scenario
    scenario = replace(tracking_scenario("sine", duration=1.0), name="t/sine")
    response = run_tracking(scenario)
    path = tmp_path / "track.rrd"
    write_run_traces(path, [(scenario, response)])
    series, _ = read_rrd(path)
    for signal in ("Fc", "F", "i", "u", "z", "x", "xdot"):
        np.testing.assert_array_equal(series[f"/t/sine/{signal}"]["scalars"],
                                      response.outputs[signal])
    # The desired force is 950 sin(t + pi/2) N (Fig 3.20, sine).
    fc = series["/t/sine/Fc"]
    np.testing.assert_allclose(fc["scalars"], 950.0 * np.cos(fc["time"]),
                               atol=1e-9)


def test_simulate_rrd_writes_the_run(tmp_path):
    import subprocess
    import sys
    path = tmp_path / "run.rrd"
    done = subprocess.run(
        [sys.executable, "-m", "mrdamper.cli", "simulate", "--model", "mbw",
         "--current", "1", "--duration", "2", "--rrd", str(path)],
        capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    series, strips = read_rrd(path)
    # Independent of the command: the same run simulated here.
    scenario = Scenario("simulate", model="mbw", inputs={"i": 1.0},
                        duration=2.0)
    response = simulate(MODELS["mbw"](), scenario)
    for signal in ("F", "x", "xdot", "u", "z", "y"):
        np.testing.assert_allclose(series[f"/simulate/{signal}"]["scalars"],
                                   response.outputs[signal], rtol=0,
                                   atol=1e-9)
    assert np.all(series["/simulate/i"]["scalars"] == 1.0)
    # the force-velocity curve, streamed in parts that join into the run
    parts = sorted(p for p in strips if p.startswith("/simulate/F_vs_xdot/"))
    assert parts
    curve = np.vstack([strips[parts[0]]] + [strips[p][1:] for p in parts[1:]])
    np.testing.assert_allclose(curve[:, 1], response.outputs["F"], rtol=1e-6)
    # A refused option writes no file.
    bad = tmp_path / "bad.rrd"
    done = subprocess.run(
        [sys.executable, "-m", "mrdamper.cli", "simulate", "--current", "-1",
         "--rrd", str(bad)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and not bad.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.rrd"]


class _Bounds:
    """A run that only knows its signal's lowest and highest value."""

    def __init__(self, low, high):
        self.low, self.high = low, high

    def bounds(self, signal):
        return self.low, self.high


@pytest.mark.parametrize("low, high", [
    (-0.0605, 0.0559),       # a ride's suspension travel, m
    (-3.19, 3.40),           # its body acceleration, m/s^2
    (-8001.3, 9033.6),       # its dynamic tyre load, N
    (0.0, 5.0),              # the commanded current, A
    (0.0, 0.0),              # a current held at 0
    (95.0, 105.0),           # a force that never crosses zero
])
def test_a_time_series_view_holds_its_data_and_two_labelled_lines(low,
                                                                   high):
    """The viewer labels only grid lines a power of ten apart, and only
    where at most 7 of them span the view: the range holds all of the
    data and at least two such lines, and spans at most 7 steps (or, when
    widened to reach a second line, 2 and the margins)."""
    from mrdamper.reports.traces.blueprint import MAX_LABELLED_STEPS, y_axis
    axis = y_axis([(_Bounds(low, high), "x")])
    bottom, top = axis.range.as_arrow_array().to_pylist()[0]
    assert bottom <= low and top >= high
    labelled = [10.0 ** k for k in range(-6, 7)
                if (np.floor(top / 10.0 ** k) - np.ceil(bottom / 10.0 ** k))
                >= 1 and (top - bottom) / 10.0 ** k <= MAX_LABELLED_STEPS]
    assert labelled, (bottom, top)


def test_every_time_series_view_of_a_ride_has_its_range(tmp_path):
    """simulate's and ride's blueprints: each time-series view carries a y
    range; simulate's first tab has the current beside the force."""
    import rerun.blueprint as rrb
    from mrdamper.reports.traces.blueprint import blueprint
    from mrdamper.reports.traces.views import ride_views

    runs = [Run("ride", "ride", None, extent={s: 1.0 for s in (
        "zr", "zs", "zu", "zs_ddot", "x", "tyre_load", "Fc", "F", "i", "u",
        "xdot")}, ranges={s: (-1.0, 1.0) for s in (
            "zr", "zs", "zu", "zs_ddot", "x", "tyre_load", "Fc", "F", "xdot")}
        | {"i": (0.0, 5.0), "u": (0.0, 3.9)})]
    for views in (ride_views(runs), run_views(runs)):
        tabs = blueprint(views, runs).root_container.contents
        series = [v for tab in tabs for v in getattr(tab, "contents", ())
                  if isinstance(v, rrb.TimeSeriesView)]
        assert series
        for view in series:
            low, high = view.properties["ScalarAxis"].range \
                .as_arrow_array().to_pylist()[0]
            shown = [str(c).rsplit("/", 1)[-1] for c in view.contents]
            assert shown, view.name
            for signal in shown:
                lo, hi = runs[0].ranges[signal]
                assert low <= lo and high >= hi, (view.name, signal)
    titles = [v.title for v in run_views(runs)]
    assert any(t.startswith("current, commanded and filtered") for t in
               titles)
