"""Rerun traces of simulated runs: one ``.rrd`` file, opened with
``rerun FILE``, with a default blueprint of the thesis's figures.

Layout of the recording:

- ``/<scenario name>/<signal>``: every signal of every run, a scalar series
  against the timeline ``time`` (seconds), e.g. ``/table_4_1/current_3A/F``.
  Signals: ``F`` force (N), ``x`` displacement (m), ``xdot`` velocity (m/s),
  ``i`` commanded current (A), ``u`` filtered current (A), ``z`` hysteretic
  variable (-), ``y`` internal displacement (m), ``Fc`` desired force (N),
  each logged when the run has it.
- ``/<scenario name>/F_vs_<abscissa>``: the force against velocity
  (``xdot``) or displacement (``x``) as one 2D line strip in N and m/s or m,
  for the force-velocity and force-displacement views, and below it
  ``.../now``, the point of that curve at the time cursor.

Rerun has no x-y plot view, so the force-velocity and force-displacement
figures are 2D spatial views. Those draw the y axis downwards and with equal
scales; each ``F_vs_...`` entity therefore carries a transform that flips
the force axis up and scales it so that the loop fills a landscape view.
The logged points stay in SI units. The writers also stream to Rerun
viewers (``urls``, :mod:`mrdamper.reports.live`), with the file or without it.

This module is long: it is the one writer of the project's Rerun
recordings, whole or streamed, and their entity layout, views and
blueprint (with the y ranges the viewer needs) belong together; apart,
each part would import the others.
"""

import contextlib
from dataclasses import dataclass, field

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from mrdamper.files.staging import atomic_path
from mrdamper.reports import live
from mrdamper.reports.signals import response_signals
from mrdamper.reports.styles import PALETTE, variant_style
from mrdamper.engine.simulation import signal_values
from mrdamper.constants.units import SIGNALS as SIGNAL_UNITS

#: Name of the time index (a duration, seconds from the start of a run).
TIMELINE = "time"

#: Signals logged when a run has them: name -> (description, unit).
SIGNALS = SIGNAL_UNITS


#: Colour of the desired force, the reference every actual force is read
#: against.
DESIRED_COLOUR = (160, 160, 160)

#: Height of a force-velocity or force-displacement view relative to its
#: width.
XY_ASPECT = 0.6


@dataclass(frozen=True)
class Run:
    """A simulated run to log.

    Parameters
    ----------
    name : str
        The scenario's name, e.g. ``table_4_1/current_3A``; the run's entity
        paths start with it.
    label : str
        Short name in legends, e.g. ``3 A`` or ``BW``.
    response : control.TimeResponseData
        The simulation result.
    colour : tuple of int
        RGB of the run's series.
    extent : dict, optional
        Signal -> its largest magnitude, where ``response`` does not hold
        the whole run (a streamed one).
    colours : dict, optional
        Signal -> RGB, for the signals drawn in another colour than the
        run's (a ride's road and wheel beside its body).
    ranges : dict, optional
        Signal -> (lowest, highest) value, where ``response`` does not hold
        the whole run.
    """
    name: str
    label: str
    response: object
    colour: tuple = PALETTE[0]
    extent: dict = None
    colours: dict = None
    ranges: dict = None
    study: str = ""
    signals: dict = None

    def table(self):
        """The run's signals: name -> (description, unit); the project's
        (:data:`SIGNALS`) unless the run names its own."""
        return SIGNALS if self.signals is None else self.signals

    def end(self):
        """The run's last time (s); None if not known."""
        if self.extent is not None:
            end = self.extent.get("end")
            return None if end is None else float(end)
        return float(self.response.time[-1])

    def has(self, signal):
        """Whether the run has ``signal``."""
        if self.extent is not None:
            return signal in self.extent
        return signal_values(self.response, signal) is not None

    def peak(self, signal):
        """The largest |value| of ``signal`` over the run."""
        if self.extent is not None:
            return self.extent[signal]
        return float(np.max(np.abs(signal_values(self.response, signal))))

    def bounds(self, signal):
        """The lowest and highest value of ``signal`` over the run."""
        if self.ranges is not None:
            return self.ranges[signal]
        values = signal_values(self.response, signal)
        return float(np.min(values)), float(np.max(values))


@dataclass(frozen=True)
class View:
    """One view of the blueprint, usually one thesis figure.

    ``abscissa`` is ``"t"`` (a time-series view of ``ordinates``) or a
    signal name, ``"xdot"`` or ``"x"`` (the force against it, as 2D
    curves). ``runs`` are the runs' names.
    """
    title: str
    abscissa: str
    runs: tuple
    ordinates: tuple = ("F",)
    group: str = ""


@dataclass
class Traces:
    """What :func:`write_traces` logged: entity path -> signal arrays, for
    callers and tests that want to know where a signal went; ``lost``, why
    the viewers did not receive it all (None when they did, or there were
    none)."""
    series: dict = field(default_factory=dict)
    curves: dict = field(default_factory=dict)
    lost: str = None


@contextlib.contextmanager
def _staged(path):
    """:func:`atomic_path` of ``path``, or None for no file."""
    if path is None:
        yield None
        return
    with atomic_path(path) as tmp:
        yield tmp


def entity_path(run_name, leaf):
    """``/<run name>/<leaf>``, each part escaped as Rerun needs."""
    parts = [p for p in run_name.split("/") if p] + [leaf]
    return "/" + "/".join(rr.escape_entity_path_part(p) for p in parts)


def curve_path(run_name, abscissa, ordinate="F"):
    """Entity of the 2D curve ``ordinate`` against ``abscissa``."""
    return entity_path(run_name, f"{ordinate}_vs_{abscissa}")


def axes_path(run_name, abscissa):
    """Entity of the axes of the 2D view whose first run is ``run_name``:
    beside its curves, not under them (a reader of a curve's parts reads
    only the curve)."""
    return entity_path(run_name, f"axes_F_vs_{abscissa}")


def series_name(run, signal):
    """Legend entry of a series, e.g. ``3 A: F (N)``."""
    unit = run.table()[signal][1]
    return f"{run.label}: {signal}" + ("" if unit == "-" else f" ({unit})")


def _log_series(rec, run, traces, first=True):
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


def _log_curve(rec, path, run, abscissa, points, times, part=None):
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


def _xy_extent(runs, view):
    """Largest |abscissa| and |F| of a 2D view's runs."""
    span = max(r.peak(view.abscissa) for r in runs)
    force = max(r.peak("F") for r in runs)
    return float(span) or 1.0, float(force) or 1.0


def _xy_scale(runs, view):
    """Force-axis scale of a 2D view: the largest force maps to
    XY_ASPECT times the largest abscissa magnitude."""
    span, force = _xy_extent(runs, view)
    return XY_ASPECT * span / force


#: Colour of a 2D view's frame, grid, ticks and their labels.
AXIS_COLOUR = (150, 150, 150)
GRID_COLOUR = (70, 70, 70)

#: Ticks a 2D view's axis aims at (1, 2 or 5 times a power of ten apart).
AXIS_TICKS = 5

#: The view's bounds beyond the frame, as a share of the frame's half
#: width and height: room for the tick labels left of and below it.
FRAME_MARGIN = {"left": 0.34, "right": 0.06, "bottom": 0.26, "top": 0.08}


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


def _log_axes(rec, view, runs):
    """A 2D view's axes, as Rerun's 2D views have none: a frame around
    the curves at their largest |abscissa| and |F|, a grid at nice ticks
    on both, the ticks' values below and left of the frame, and each axis
    named with its unit. Logged in SI beside the first run's curve
    (:func:`axes_path`), under the curves' transform (:func:`_xy_scale`)."""
    span, force = _xy_extent(runs, view)
    path = axes_path(runs[0].name, view.abscissa)
    rec.log(path, rr.Transform3D(scale=[1.0, -_xy_scale(runs, view), 1.0]),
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
    scale = _xy_scale(runs, view)
    _log_axes(rec, view, runs)
    for run in runs:
        path = curve_path(run.name, view.abscissa)
        if path in traces.curves:
            raise ValueError(f"two views draw {path}")
        points = np.column_stack([signal_values(run.response, view.abscissa),
                                  signal_values(run.response, "F")])
        _scale_curve(rec, path, run, scale)
        _log_curve(rec, path, run, view.abscissa, points, run.response.time)
        traces.curves[path] = points


def _scale_curve(rec, path, run, scale):
    """Flip the force axis up (2D views draw y downwards) and scale it;
    the style of the point at the time cursor."""
    rec.log(path, rr.Transform3D(scale=[1.0, -scale, 1.0]), static=True,
            strict=True)
    rec.log(path + "/now", rr.Points2D.from_fields(
        colors=[run.colour], radii=rr.Radius.ui_points(5.0)),
        static=True, strict=True)


#: A time-series view's range spans at most this many steps of its grid:
#: the viewer labels only grid lines a power of ten apart, and only steps
#: at least about 20 points high (measured in its screenshots, views
#: 165 points high, as the ride's grid of seven has them: 7 steps of 1
#: over -3.5 to 3.5 were labelled, 11 over -5.5 to 5.5 were not, and
#: then only 0, the one multiple of 10 inside).
MAX_LABELLED_STEPS = 7

#: The margin beyond the data (and beyond grid lines the range is widened
#: to), as a share of the range.
Y_MARGIN = 0.03


def y_axis(pairs):
    """A time-series view's y axis holding all of the data of ``pairs``
    ((run, signal) ...) from the first frame on, with at least two grid
    lines a power of ten apart inside and at most
    :data:`MAX_LABELLED_STEPS` of them: the viewer's own range follows
    the data loaded so far (a current view topped out at 3 A where the
    run reaches 5 A), and it labels only the powers of ten that have room
    (a view of -0.06 to 0.06 m showed one label, 0)."""
    bounds = [run.bounds(signal) for run, signal in pairs]
    low = min(b[0] for b in bounds)
    high = max(b[1] for b in bounds)
    if not (np.isfinite(low) and np.isfinite(high)):
        low, high = -1.0, 1.0
    if high - low <= 0:
        pad = max(abs(low), 1.0) * 0.5
        low, high = low - pad, high + pad
    pad = Y_MARGIN * (high - low)
    low, high = low - pad, high + pad
    step = 10.0 ** np.floor(np.log10(high - low))
    if (high - low) / step > MAX_LABELLED_STEPS:
        step *= 10
    if np.floor(high / step) - np.ceil(low / step) < 1:   # one line inside
        low = min(low, np.floor(low / step) * step)
        high = max(high, np.ceil(high / step) * step)
        pad = Y_MARGIN * (high - low)
        low, high = low - pad, high + pad
    return rrb.ScalarAxis(range=(float(low), float(high)))


def time_axis(runs):
    """A time-series view's time axis spanning its ``runs`` (0 to the
    last one's end), its own: a thesis run's 10 s are not drawn on the
    quarter car's 100 s. (Rerun plots every time-series view against the
    one timeline the time panel selects, so a second timeline for a study
    would leave its views blank until the user switched; the study's own
    span is its axis instead.)"""
    ends = [run.end() for run in runs]
    if None in ends:
        return None
    end = max(ends)
    return rrb.TimeAxis(
        link="Independent",
        view_range=rrb.TimeRange(
            start=rrb.TimeRangeBoundary.absolute(seconds=0.0),
            end=rrb.TimeRangeBoundary.absolute(seconds=end)))


def _blueprint_view(view, runs_by_name):
    runs = [runs_by_name[name] for name in view.runs]
    if view.abscissa == "t":
        shown = [(r, s) for r in runs for s in view.ordinates if r.has(s)]
        contents = [entity_path(r.name, s) for r, s in shown]
        return rrb.TimeSeriesView(
            name=view.title, origin="/", contents=contents,
            axis_x=time_axis(runs),
            axis_y=y_axis(shown) if shown else None,
            plot_legend=rrb.PlotLegend(corner="RightBottom", visible=True))
    contents = [curve_path(r.name, view.abscissa) + "/**" for r in runs] + [
        axes_path(runs[0].name, view.abscissa) + "/**"]
    span, _ = _xy_extent(runs, view)
    height = XY_ASPECT * span
    m = FRAME_MARGIN
    return rrb.Spatial2DView(
        name=view.title, origin="/", contents=contents,
        visual_bounds=rrb.VisualBounds2D(
            x_range=[-(1 + m["left"]) * span, (1 + m["right"]) * span],
            # the force axis is flipped: the view's top is its -y
            y_range=[-(1 + m["top"]) * height, (1 + m["bottom"]) * height]))


def blueprint(views, runs, active_tab=None):
    """One tab per group of views (a thesis figure each), then a tab with one
    time-series view per logged signal, then the about text."""
    runs_by_name = {r.name: r for r in runs}
    groups = {}
    for view in views:
        groups.setdefault(view.group or view.title, []).append(view)
    tabs = [_tab(name, members, runs_by_name)
            for name, members in groups.items()]
    studies = {}
    for run in runs:
        studies.setdefault(run.study, []).append(run)
    for study, members in studies.items():
        # a tab of every signal per study, on the study's own time axis
        signal_views = []
        for signal, (what, unit) in signal_table(members).items():
            shown = [(r, signal) for r in members if r.has(signal)]
            contents = [entity_path(r.name, signal) for r, _ in shown]
            if contents:
                # Many series: hovering names them; a legend would cover
                # them.
                signal_views.append(rrb.TimeSeriesView(
                    name=f"{signal}: {what} ({unit})", origin="/",
                    contents=contents, axis_x=time_axis(members),
                    axis_y=y_axis(shown),
                    plot_legend=rrb.PlotLegend(corner="RightBottom",
                                               visible=len(contents) <= 3)))
        if signal_views:
            tabs.append(rrb.Grid(*signal_views, name=(
                f"{study}: " if study else "") + "all signals against time"))
    tabs.append(rrb.TextDocumentView(name="about", origin="/about"))
    end = max((run.end() or 0.0 for run in runs), default=0.0)
    # the views get the window's width: the side panels start folded, the
    # time panel in its short form; the time cursor, which the viewer
    # starts playing from 0 (a file's blueprint cannot place it), crosses
    # the runs in PLAYBACK_S and stops at their end
    return rrb.Blueprint(
        rrb.Tabs(*tabs, active_tab=active_tab),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(state="collapsed", timeline=TIMELINE,
                      playback_speed=max(1.0, end / PLAYBACK_S),
                      loop_mode="off"),
        collapse_panels=False)


#: Seconds the viewer's time cursor takes over the whole recording.
PLAYBACK_S = 2.0


def _tab(name, views, runs_by_name):
    """A tab of ``views``: its one or two time-series views (a thesis
    figure's force, a run's force and current) each across the width,
    above a row of its 2D views (the time plot at a third of the width
    was the issue); else a grid."""
    members = [_blueprint_view(view, runs_by_name) for view in views]
    times = [m for m, v in zip(members, views) if v.abscissa == "t"]
    curves = [m for m, v in zip(members, views) if v.abscissa != "t"]
    if 1 <= len(times) <= 2 and curves and members[:len(times)] == times:
        return rrb.Vertical(*times, rrb.Horizontal(*curves),
                            row_shares=[1.0] * len(times) + [1.4],
                            name=name)
    return rrb.Grid(*members, name=name,
                    grid_columns=2 if len(members) == 4
                    else min(3, len(members)))


def about_text(views, runs, title):
    """The markdown shown in the ``about`` tab."""
    lines = [f"# {title}", "",
             "Every signal is logged at `/<scenario>/<signal>` against the "
             f"timeline `{TIMELINE}` (s). Units: " + ", ".join(
                 f"`{s}` {what} ({unit})" for s, (what, unit)
                 in signal_table(runs).items()) + ".", "",
             "Force-velocity and force-displacement views are 2D views of "
             "`/<scenario>/F_vs_xdot` and `F_vs_x` (points in SI units; the "
             "view scales the force axis to fit). The dot `.../now` marks "
             "the state at the time cursor.", "", "## Views", ""]
    lines += [f"- {v.title}: " + ", ".join(f"`{name}`" for name in v.runs)
              for v in views]
    lines += ["", "## Runs", ""]
    lines += [f"- `{r.name}` ({r.label}): " + (
        f"{len(r.response.time)} samples, {r.response.time[0]:g} to "
        f"{r.response.time[-1]:g} s" if r.extent is None else
        f"{r.extent['samples']} samples, 0 to {r.extent['end']:g} s")
        for r in runs]
    return "\n".join(lines) + "\n"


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
    with _staged(path) as tmp:
        rec = live.recording(tmp, urls, blueprint(views, runs))
        try:
            rec.log("/about", rr.TextDocument(
                about_text(views, runs, title), media_type="text/markdown"),
                static=True, strict=True)
            for run in runs:
                _log_series(rec, run, traces)
            for view in views:
                if view.abscissa != "t":
                    _log_curves(rec, view, [runs_by_name[n] for n in view.runs],
                                traces)
            traces.lost = live.finish(rec, urls)
        finally:
            rec.disconnect()
    return traces


def run_views(runs, group=""):
    """The default views of a few runs (``simulate``, ``track``): force
    against time (with the desired force where a run has one), against
    velocity and against displacement."""
    names = tuple(r.name for r in runs)
    label = ", ".join(r.label for r in runs)
    return [View(f"force against time ({label})", "t", names,
                 ordinates=("Fc", "F"), group=group),
            View(f"current, commanded and filtered ({label})", "t", names,
                 ordinates=("i", "u"), group=group),
            View(f"force against velocity ({label})", "xdot", names,
                 group=group),
            View(f"force against displacement ({label})", "x", names,
                 group=group)]


#: The colours of a single ride's signals that share a view with others:
#: the road grey (the input every other is read against), the wheel and
#: the filtered current beside the body and the commanded current.
RIDE_COLOURS = {"zr": DESIRED_COLOUR, "zu": PALETTE[1], "u": PALETTE[1]}


def ride_views(runs, group="ride", prefix=""):
    """The views of quarter-car runs (``mrdamper ride``, the report's
    quarter-car tab): road and car motion, body acceleration, suspension
    travel, tyre load, damper and desired force, current, and the damper's
    force against its stroke rate; each title after ``prefix`` (e.g.
    ``"bump: "``, where one tab shows the runs of several roads)."""
    names = tuple(r.name for r in runs)
    return [View(prefix + "road, body and wheel (m)", "t", names,
                 ordinates=("zr", "zs", "zu"), group=group),
            View(prefix + "body acceleration (m/s^2)", "t", names,
                 ordinates=("zs_ddot",), group=group),
            View(prefix + "suspension travel (m)", "t", names,
                 ordinates=("x",), group=group),
            View(prefix + "dynamic tyre load (N)", "t", names,
                 ordinates=("tyre_load",), group=group),
            View(prefix + "damper force, desired and actual (N)", "t", names,
                 ordinates=("Fc", "F"), group=group),
            View(prefix + "current, commanded and filtered (A)", "t", names,
                 ordinates=("i", "u"), group=group),
            View(prefix + "damper force against stroke rate", "xdot", names,
                 group=group)]


def signal_table(runs):
    """Every signal of ``runs``' tables, in order: name -> (description,
    unit)."""
    table = {}
    for run in runs:
        for name, entry in run.table().items():
            table.setdefault(name, entry)
    return table


def response_views(run):
    """The views of any run: the project's (:func:`run_views`) where it
    has the damper's force and motion, and a time-series view of its other
    signals per unit, so that every signal is in a view."""
    table = run.table()
    views, shown = [], set()
    if run.has("F") and run.has("xdot") and run.has("x"):
        views = [v for v in run_views([run], group="run")
                 if v.abscissa != "t" or any(run.has(s) for s in v.ordinates)]
        shown = {s for v in views for s in v.ordinates if v.abscissa == "t"}
    by_unit = {}
    for name, (_, unit) in table.items():
        if name not in shown and run.has(name):
            by_unit.setdefault(unit, []).append(name)
    for unit, names in by_unit.items():
        views.append(View(f"{', '.join(names)}" + (
            "" if unit == "-" else f" ({unit})"), "t", (run.name,),
            ordinates=tuple(names), group="run"))
    return views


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


def thesis_views(responses):
    """The runs of Chapter 4 present in ``responses`` (scenario name ->
    response) and one view per thesis figure: Figs 4.1-4.6 (force against
    time, velocity, displacement) and Figs 4.7-4.9 (desired and actual force
    against time) when the force-tracking runs are there."""
    from mrdamper.studies import scenarios
    from mrdamper.constants.thesis import FIGURE_CAPTIONS, TRACKING
    from mrdamper.reports.figures import DAMPER_FIGURES

    groups = {
        "bw_vs_mbw": [(s, label) for s, label in
                      ((scenarios.BW_VS_MBW["bw"], "BW"),
                       (scenarios.BW_VS_MBW["mbw"], "MBW"))],
        "currents": [(s, f"{current} A")
                     for current, s in scenarios.TABLE_4_1.items()],
    }
    titles = {"bw_vs_mbw": "Figs 4.1-4.3: BW and MBW at 0 A",
              "currents": "Figs 4.4-4.6: Bouc-Wen at 0-5 A"}
    runs, views = [], []
    for group, members in groups.items():
        present = [(s, label) for s, label in members if s.name in responses]
        runs += [Run(s.name, label, responses[s.name], PALETTE[k])
                 for k, (s, label) in enumerate(present)]
        names = tuple(s.name for s, _ in present)
        views += [View(f"Fig {number} {FIGURE_CAPTIONS[number]}", abscissa,
                       names, group=titles[group])
                  for number, (abscissa, which) in DAMPER_FIGURES.items()
                  if which == group and names]
    tracking = getattr(scenarios, "TRACKING_RUNS", {})
    # Colours not used by the other groups (and not the desired force's
    # grey), so that the tracking runs stand apart in the all-signals views.
    colours = iter([PALETTE[6], PALETTE[8], PALETTE[9]] + PALETTE[:6])
    for waveform, reported in TRACKING.items():
        candidates = [f"tracking/{waveform}"]
        if waveform in tracking:
            candidates.insert(0, tracking[waveform].name)
        name = next((n for n in candidates if n in responses), None)
        if name is None:
            continue
        runs.append(Run(name, waveform, responses[name], next(colours)))
        number = reported["figure"]
        views.append(View(
            f"Fig {number} {FIGURE_CAPTIONS[number]}: desired and actual "
            "force", "t", (name,), ordinates=("Fc", "F"),
            group="Figs 4.7-4.9: force tracking"))
    return runs, views


#: The tab of the quarter-car study in the reproduction's blueprint.
QUARTER_CAR_TAB = "quarter car"

#: The roads of the study the tab shows, by key, with their titles' prefix.
QUARTER_CAR_ROADS = {"bump": "bump: ", "C": "road C: "}


def quarter_car_views(responses):
    """The runs of the quarter-car study (:mod:`mrdamper.studies.ridestudy`) in
    ``responses`` (run name ``quarter_car/<road>/<variant>`` -> thinned
    response) and the views of its tab, :data:`QUARTER_CAR_TAB`: those of
    :func:`ride_views` for the bump's runs and for road C's, and the
    sweep's road and body. A run's colour is its variant's, as in the
    report's figures (the road's grey: every run of a road has the same);
    its label names the road and the variant."""
    from mrdamper.studies.ridestudy import ROADS, VARIANTS, run_name
    runs, views = [], []
    for key in ROADS:
        present = [Run(run_name(key, label), f"{key}: {label}",
                       responses[run_name(key, label)],
                       variant_style(k)[0],
                       colours={"zr": DESIRED_COLOUR}, study="quarter car")
                   for k, label in enumerate(VARIANTS)
                   if run_name(key, label) in responses]
        runs += present
        if not present:
            continue
        if key in QUARTER_CAR_ROADS:
            views += ride_views(present, group=QUARTER_CAR_TAB,
                                prefix=QUARTER_CAR_ROADS[key])
        else:
            views.append(View(f"{key}: road and body (m)", "t",
                              tuple(r.name for r in present),
                              ordinates=("zr", "zs"),
                              group=QUARTER_CAR_TAB))
    return runs, views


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


class RunStream:
    """The traces of one run written as the run proceeds (``mrdamper
    simulate --rrd``, ``track --rrd``): each chunk's series, and each
    chunk's piece of the force-velocity and force-displacement curves as a
    line strip ``F_vs_xdot/part_NNNNN``; the views of
    :func:`write_run_traces`, whose bounds need the whole run, at the end.
    Memory does not grow with the run. Written to a temporary file and
    renamed when complete.

    Viewers (``urls``) get each chunk as it is logged (``path`` None: they
    alone), and from the second chunk on, the views of the first; ``lost``
    says why they missed part of the run (None if they did not).

    Use as ``with RunStream(path, name, title) as stream:
    stream.log(chunk)`` for each ``control.TimeResponseData`` chunk.
    """

    CURVES = ("xdot", "x")

    def __init__(self, path, name, title="mrdamper traces", views=None,
                 colours=None, urls=()):
        self.path, self.title = path, title
        self.urls = tuple(dict.fromkeys(urls))
        self.views = views or (lambda runs: run_views(runs, group="runs"))
        # one run: its filtered current beside the commanded one in the
        # colour a ride gives it (RIDE_COLOURS), unless told otherwise
        self.run = Run(name, name, None, PALETTE[0],
                       colours={"u": PALETTE[1]} if colours is None
                       else colours)
        self.extent = {"samples": 0, "end": 0.0}
        self.ranges = {}
        self.parts, self.last = 0, None
        self.lost = None

    def __enter__(self):
        self._staged = _staged(self.path)
        tmp = self._staged.__enter__()
        try:
            self.rec = live.recording(tmp, self.urls)
        except BaseException as error:
            self._staged.__exit__(type(error), error, error.__traceback__)
            raise
        return self

    def log(self, response):
        """Log the next chunk of the run."""
        if self.parts == 1 and self.urls:
            # the first chunk's views, for viewers to show the run as it
            # streams (in the data's stream: before the final ones)
            self._log_views(make_default=False)
        run = Run(self.run.name, self.run.label, response, self.run.colour,
                  colours=self.run.colours)
        _log_series(self.rec, run, None, first=self.parts == 0)
        for signal in SIGNALS:
            values = signal_values(response, signal)
            if values is not None and len(values):
                self.extent[signal] = max(self.extent.get(signal, 0.0),
                                          float(np.max(np.abs(values))))
                low, high = self.ranges.get(signal, (np.inf, -np.inf))
                self.ranges[signal] = (min(low, float(np.min(values))),
                                       max(high, float(np.max(values))))
        points = {a: np.column_stack([signal_values(response, a),
                                      signal_values(response, "F")])
                  for a in self.CURVES}
        for abscissa, chunk in points.items():
            joined = chunk if self.last is None else np.vstack(
                [self.last[abscissa], chunk])
            _log_curve(self.rec, curve_path(self.run.name, abscissa), run,
                       abscissa, joined, np.concatenate(
                           [[self.last["t"]] if self.last else [],
                            response.time]), part=self.parts)
        self.last = {a: p[-1:] for a, p in points.items()}
        self.last["t"] = float(response.time[-1])
        self.extent["samples"] += len(response.time)
        self.extent["end"] = float(response.time[-1])
        self.parts += 1

    def _log_views(self, make_default):
        """The run so far's curve scales, about text and blueprint."""
        run = Run(self.run.name, self.run.label, None, self.run.colour,
                  dict(self.extent), self.run.colours, dict(self.ranges))
        views = self.views([run])
        for view in (v for v in views if v.abscissa != "t"):
            _scale_curve(self.rec, curve_path(run.name, view.abscissa),
                         run, _xy_scale([run], view))
            _log_axes(self.rec, view, [run])
        self.rec.log("/about", rr.TextDocument(
            about_text(views, [run], self.title),
            media_type="text/markdown"), static=True, strict=True)
        self.rec.send_blueprint(blueprint(views, [run]),
                                make_default=make_default)

    def __exit__(self, kind, error, trace):
        try:
            if kind is None:
                self._log_views(make_default=True)
                self.lost = live.finish(self.rec, self.urls)
        finally:
            self.rec.disconnect()
            self._staged.__exit__(kind, error, trace)
        return False
