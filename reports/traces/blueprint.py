"""The blueprint of a Rerun recording (:mod:`mrdamper.reports.traces`):
a tab per group of views, a tab of every signal per study, the about
text; the y and time ranges each time-series view needs (the viewer's
own follow the data loaded so far), and the bounds of each 2D view."""

import numpy as np
import rerun.blueprint as rrb

from mrdamper.reports.traces.layout import (FRAME_MARGIN, TIMELINE,
                                            XY_ASPECT, axes_path,
                                            curve_path, entity_path,
                                            signal_table, xy_extent)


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
    span, _ = xy_extent(runs, view)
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
