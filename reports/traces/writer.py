"""Runs written to a Rerun recording, whole (:func:`write_traces`): each
signal a series, each force-velocity and force-displacement curve a 2D
line strip with its axes (Rerun's 2D views have none), the about text
and the blueprint; to a ``.rrd`` file written atomically, to viewers
(``urls``, :mod:`mrdamper.reports.live`), or both. The pieces a streamed
run logs chunk by chunk (:mod:`.stream`) are here too."""

import contextlib

import numpy as np
import rerun as rr

from mrdamper.engine.simulation import signal_values
from mrdamper.files.staging import atomic_path
from mrdamper.reports import live
from mrdamper.reports.signals import response_signals
from mrdamper.reports.styles import PALETTE
from mrdamper.reports.traces.blueprint import about_text, blueprint
from mrdamper.reports.traces.layout import (DESIRED_COLOUR, FRAME_MARGIN,
                                            TIMELINE, Run, Traces, axes_path,
                                            curve_path, entity_path,
                                            series_name, xy_extent, xy_scale)
from mrdamper.reports.traces.views import (quarter_car_views, response_views,
                                           run_views, thesis_views)


@contextlib.contextmanager
def staged(path):
    """:func:`atomic_path` of ``path``, or None for no file."""
    if path is None:
        yield None
        return
    with atomic_path(path) as tmp:
        yield tmp


def log_series(rec, run, traces, first=True):
    """Every signal of ``run.response`` as a series (``first``: with its
    style, for the first chunk of a run)."""
    time = rr.TimeColumn(TIMELINE, duration=run.response.time)
    for signal in run.table():
        values = signal_values(run.response, signal)
        if values is None:
            continue
        path = entity_path(run.name, signal)
        colour = (run.colours or {}).get(signal) or (
            DESIRED_COLOUR if signal == "Fc" else run.colour)
        if first:
            rec.log(path, rr.SeriesLines(names=series_name(run, signal),
                                         colors=[colour], widths=1.5),
                    static=True, strict=True)
        rec.send_columns(path, indexes=[time],
                         columns=rr.Scalars.columns(scalars=values),
                         strict=True)
        if traces is not None:
            traces.series[path] = values


def log_curve(rec, path, run, abscissa, points, times, part=None):
    """A force-velocity or force-displacement curve (or one part of it)
    and the point at the time cursor."""
    strip = path if part is None else f"{path}/part_{part:05d}"
    rec.log(strip, rr.LineStrips2D([points], colors=[run.colour],
                                   radii=rr.Radius.ui_points(1.5),
                                   labels=[run.label], show_labels=False),
            static=True, strict=True)
    rec.send_columns(
        path + "/now", indexes=[rr.TimeColumn(TIMELINE, duration=times)],
        columns=rr.Points2D.columns(positions=points).partition(
            np.ones(len(points), dtype=int)),
        strict=True)


#: Colour of a 2D view's frame, grid, ticks and their labels.
AXIS_COLOUR = (150, 150, 150)
GRID_COLOUR = (70, 70, 70)

#: Ticks a 2D view's axis aims at (1, 2 or 5 times a power of ten apart).
AXIS_TICKS = 5


def nice_ticks(limit, count=AXIS_TICKS):
    """Ticks symmetric about 0 inside [-limit, limit], about ``count`` of
    them, 1, 2 or 5 times a power of ten apart."""
    raw = 2.0 * limit / count
    power = 10.0 ** np.floor(np.log10(raw))
    step = next(m * power for m in (1, 2, 5, 10) if m * power >= raw)
    n = int(np.floor(limit / step + 1e-9))
    return np.arange(-n, n + 1) * step, step


def tick_label(value, step):
    """A tick's text with as many decimals as its step needs; 0 as 0."""
    decimals = max(0, -int(np.floor(np.log10(step) + 1e-9)))
    text = f"{value:.{decimals}f}"
    return "0" if float(text) == 0 else text


def log_axes(rec, view, runs):
    """A 2D view's axes, as Rerun's 2D views have none: a frame around
    the curves at their largest |abscissa| and |F|, a grid at nice ticks
    on both, the ticks' values below and left of the frame, and each axis
    named with its unit. Logged in SI beside the first run's curve
    (:func:`axes_path`), under the curves' transform (:func:`xy_scale`)."""
    span, force = xy_extent(runs, view)
    path = axes_path(runs[0].name, view.abscissa)
    rec.log(path, rr.Transform3D(scale=[1.0, -xy_scale(runs, view), 1.0]),
            static=True, strict=True)
    xs, x_step = nice_ticks(span)
    fs, f_step = nice_ticks(force)
    frame = [[-span, -force], [span, -force], [span, force], [-span, force],
             [-span, -force]]
    grid = ([[[x, -force], [x, force]] for x in xs]
            + [[[-span, f], [span, f]] for f in fs])
    rec.log(path + "/grid", rr.LineStrips2D(
        grid, colors=[GRID_COLOUR], radii=rr.Radius.ui_points(0.5)),
        static=True, strict=True)
    rec.log(path + "/frame", rr.LineStrips2D(
        [frame], colors=[AXIS_COLOUR], radii=rr.Radius.ui_points(0.8)),
        static=True, strict=True)
    unit = runs[0].table()[view.abscissa][1]
    below = -force * (1 + 0.5 * FRAME_MARGIN["bottom"])
    left = -span * (1 + 0.5 * FRAME_MARGIN["left"])
    labels = ([([x, below], tick_label(x, x_step)) for x in xs]
              + [([left, f], tick_label(f, f_step)) for f in fs]
              # the axes' names above the frame, the force's over its
              # ticks, the abscissa's towards the right
              + [([0.75 * span, force * (1 + 0.6 * FRAME_MARGIN["top"])],
                  f"{view.abscissa} ({unit})"),
                 ([left, force * (1 + 0.6 * FRAME_MARGIN["top"])], "F (N)")])
    rec.log(path + "/labels", rr.Points2D(
        [p for p, _ in labels], labels=[t for _, t in labels],
        colors=[AXIS_COLOUR], radii=rr.Radius.ui_points(0.1),
        show_labels=True), static=True, strict=True)


def _log_curves(rec, view, runs, traces):
    scale = xy_scale(runs, view)
    log_axes(rec, view, runs)
    for run in runs:
        path = curve_path(run.name, view.abscissa)
        if path in traces.curves:
            raise ValueError(f"two views draw {path}")
        points = np.column_stack([signal_values(run.response, view.abscissa),
                                  signal_values(run.response, "F")])
        scale_curve(rec, path, run, scale)
        log_curve(rec, path, run, view.abscissa, points, run.response.time)
        traces.curves[path] = points


def scale_curve(rec, path, run, scale):
    """Flip the force axis up (2D views draw y downwards) and scale it;
    the style of the point at the time cursor."""
    rec.log(path, rr.Transform3D(scale=[1.0, -scale, 1.0]), static=True,
            strict=True)
    rec.log(path + "/now", rr.Points2D.from_fields(
        colors=[run.colour], radii=rr.Radius.ui_points(5.0)),
        static=True, strict=True)


def write_traces(path, runs, views, title="mrdamper traces", urls=()):
    """Log ``runs`` to the Rerun file ``path`` with a blueprint of ``views``.

    The file is written to a temporary name beside ``path`` and renamed when
    complete, so ``path`` is never a partial recording.

    Parameters
    ----------
    path : path-like or None
        The ``.rrd`` file (None: none, for viewers only).
    runs : list of Run
    views : list of View
        Each view's ``runs`` must name runs in ``runs``; a force-velocity or
        force-displacement curve of a run may appear in one view only.
    title : str
        Heading of the about text.
    urls : sequence of str
        Rerun viewers to stream the same recording to
        (:func:`mrdamper.reports.live.recording`).

    Returns
    -------
    Traces
        Entity path -> the arrays logged there.
    """
    names = [r.name for r in runs]
    if len(set(names)) != len(names):
        raise ValueError(f"run names must be unique: {names}")
    runs_by_name = dict(zip(names, runs))
    for view in views:
        missing = set(view.runs) - set(runs_by_name)
        if missing:
            raise ValueError(f"view {view.title!r}: no runs {sorted(missing)}")
    traces = Traces()
    with staged(path) as tmp:
        rec = live.recording(tmp, urls, blueprint(views, runs))
        try:
            rec.log("/about", rr.TextDocument(
                about_text(views, runs, title), media_type="text/markdown"),
                static=True, strict=True)
            for run in runs:
                log_series(rec, run, traces)
            for view in views:
                if view.abscissa != "t":
                    _log_curves(rec, view, [runs_by_name[n] for n in view.runs],
                                traces)
            traces.lost = live.finish(rec, urls)
        finally:
            rec.disconnect()
    return traces


def write_response_traces(path, response, name="run", units=None,
                          title="mrdamper traces", urls=()):
    """Any ``control.TimeResponseData`` (a user's own diagram, run by
    python-control or by the engine) to the Rerun file ``path``: every
    output, input and state under ``/<name>/<signal>`` with the user's
    names, in the units ``units`` gives them (signal -> unit; the
    project's where it names one of its own), with the views of
    :func:`response_views`; ``urls`` viewers get the same
    (:func:`mrdamper.reports.live.recording`)."""
    run = Run(name, name, response, PALETTE[0],
              signals=response_signals(response, units))
    return write_traces(path, [run], response_views(run), title, urls)


def write_run_traces(path, scenario_responses, title="mrdamper traces"):
    """Log a few runs with the default views: what ``mrdamper simulate
    --rrd`` and ``mrdamper track --rrd`` write.

    Parameters
    ----------
    path : path-like
    scenario_responses : list of (Scenario, TimeResponseData)
        The scenario names the entity paths (``/<scenario.name>/F``) and the
        legends.
    """
    runs = [Run(s.name, s.name, r, PALETTE[k % len(PALETTE)])
            for k, (s, r) in enumerate(scenario_responses)]
    return write_traces(path, runs, run_views(runs, group="runs"), title)


def write_reproduction_traces(path, responses, ride_responses=None):
    """``DIR/traces.rrd`` of ``mrdamper reproduce``: every Chapter 4 run,
    with a view per thesis figure (:func:`thesis_views`), and the
    quarter-car study's runs ``ride_responses`` (thinned; run name ->
    response) with their tab (:func:`quarter_car_views`)."""
    runs, views = thesis_views(responses)
    if ride_responses:
        ride_runs, ride = quarter_car_views(ride_responses)
        runs, views = runs + ride_runs, views + ride
    return write_traces(path, runs, views,
                        title="mrdamper: the thesis's Chapter 4 runs and "
                              "the damper in a quarter car")
