"""Figures and Rerun traces of a model against a measured record
(``mrdamper validate``, the report's "Against a measured damper").

A figure has one row per window: measured and model force against time,
then against velocity and against displacement (the F-v and F-x loops);
the Rerun recording logs the same per window, the record's signals at
``/<window>/measured/<signal>``, the model's at ``/<window>/model/<signal>``
(:mod:`mrdamper.reports.traces`' layout and views).
"""

import textwrap
from pathlib import Path
from types import SimpleNamespace

from mrdamper.reports.figures import ABSCISSAE, LEGEND, plt, save_figure_as
from mrdamper.reports.styles import mpl_colour
from mrdamper.reports.styles import PALETTE
from mrdamper.reports.traces.layout import Run, View
from mrdamper.reports.traces.writer import write_traces

#: Colours: the measurement black-ish, the model as the first run colour.
MEASURED_COLOUR = (60, 60, 60)
MODEL_COLOUR = PALETTE[1]
MEASURED_RGB, MODEL_RGB = map(mpl_colour, (MEASURED_COLOUR, MODEL_COLOUR))


def window_name(validation):
    """``"20.95-24.65 s"``: how a window is named in figures and traces."""
    start, end = validation.score.window_s
    return f"{start:.4g}-{end:.4g} s"


def scored(validation):
    """(times, measured force, model force, velocity, displacement) over
    the window's scored samples."""
    r, keep = validation.record, validation.record.valid
    return (validation.time()[keep], r.F[keep], validation.force[keep],
            r.xdot[keep], r.x[keep])


#: Characters of a figure title's line, at 10 pt across the page's 7 in.
TITLE_CHARACTERS = 88

#: Samples drawn in a force-velocity or force-displacement panel: a
#: record's 50,000 as points hide each other; every k-th of them, this
#: many at most, show the cloud's shape.
LOOP_POINTS = 4000


def validation_figure(validations, title):
    """Per window, two rows: measured and model force against time, then
    the force-velocity and force-displacement clouds, measured and model
    each in its own panel on the same axes (drawn over each other, the
    dense points of one hide the other's)."""
    several = len({v.record.source for v in validations}) > 1
    # the report's page width: its text prints at the size it is set in
    fig = plt.figure(figsize=(7.0, 4.4 * len(validations)),
                     layout="constrained")
    for window, v in zip(fig.subfigures(len(validations), 1, squeeze=False)
                         [:, 0], validations):
        t, measured, model, xdot, x = scored(v)
        s = v.score
        grid = window.add_gridspec(2, 4, height_ratios=(1.0, 1.25))
        ax = window.add_subplot(grid[0, :])
        # the lines of 50,000 samples as images inside the vector figure
        # (rasterized): drawn as paths they make a 4 MB SVG, which the
        # HTML report inlines and the PDF renderer takes 20 s over
        ax.plot(t, measured, color=MEASURED_RGB, lw=0.6, label="measured",
                rasterized=True)
        ax.plot(t, model, color=MODEL_RGB, lw=0.6, label="model",
                rasterized=True)
        ax.set_xlabel(ABSCISSAE["t"], fontsize=9)
        ax.set_ylabel("Force (N)", fontsize=9)
        ax.tick_params(labelsize=8)
        ax.legend(**{**LEGEND, "loc": "upper right", "bbox_to_anchor": None})
        ax.set_title(f"{v.record.source + ', ' if several else ''}"
                     f"{window_name(v)}: RMS {s.rms_N:.1f} N, "
                     f"R² {s.r2:.3f}", fontsize=9)
        step = max(1, len(t) // LOOP_POINTS)
        first = None
        for k, (abscissa, label) in enumerate(((xdot, ABSCISSAE["xdot"]),
                                               (x, ABSCISSAE["x"]))):
            for j, (force, name, colour) in enumerate((
                    (measured, "measured", MEASURED_RGB),
                    (model, "model", MODEL_RGB))):
                panel = window.add_subplot(grid[1, 2 * k + j],
                                           sharey=first)
                first = first or panel
                panel.scatter(abscissa[::step], force[::step], s=1.5,
                              color=colour, alpha=0.5, linewidths=0,
                              rasterized=True)
                panel.set_title(name, fontsize=8.5)
                panel.set_xlabel(label, fontsize=8.5)
                panel.tick_params(labelsize=8)
                panel.locator_params(axis="x", nbins=3)
                if j:
                    panel.sharex(window.axes[-2])
                if 2 * k + j:
                    panel.tick_params(labelleft=False)
        first.set_ylabel("Force (N)", fontsize=9)
    fig.suptitle(textwrap.fill(title, TITLE_CHARACTERS), fontsize=10)
    return fig


def write_figure(path, validations, title):
    """:func:`validation_figure` saved atomically (format from the
    suffix)."""
    save_figure_as(validation_figure(validations, title), path)


def _response(t, **signals):
    """A response-like object of :mod:`mrdamper.reports.traces` (``time``,
    outputs
    by label)."""
    return SimpleNamespace(time=t, output_labels=list(signals),
                           outputs=signals, input_labels=[], inputs={})


def trace_runs(validations):
    """Two :class:`mrdamper.reports.traces.layout.Run` per window, measured and
    model."""
    runs = []
    for v in validations:
        t, measured, model, xdot, x = scored(v)
        name = window_name(v)
        runs.append(Run(f"{name}/measured", f"measured ({name})",
                        _response(t, F=measured, x=x, xdot=xdot),
                        MEASURED_COLOUR))
        runs.append(Run(f"{name}/model", f"model ({name})",
                        _response(t, F=model, x=x, xdot=xdot), MODEL_COLOUR))
    return runs


def trace_views(validations):
    """Per window: the forces against time, velocity, displacement."""
    views = []
    for v in validations:
        name = window_name(v)
        pair = (f"{name}/measured", f"{name}/model")
        views += [View(f"force against time ({name})", "t", pair,
                       ordinates=("F",), group=name),
                  View(f"force against velocity ({name})", "xdot", pair,
                       group=name),
                  View(f"force against displacement ({name})", "x", pair,
                       group=name)]
    return views


def write_validation_traces(path, validations, title, urls=()):
    """The Rerun recording of ``validations`` (atomically)."""
    return write_traces(path, trace_runs(validations),
                        trace_views(validations), title, urls)


#: The windows the report's overlays show (the training window is long
#: and dense; its numbers are in the table).
OVERLAY_WINDOWS = ("held_out", "second")


def write_measured_figures(out_dir, results, overlays):
    """The report's overlays of the best parametric and non-parametric
    models (``results["best"]``), and of the published anchor, each an
    SVG and PNG in ``out_dir/figures``; entries for
    ``results["figures"]``: file, caption."""
    from mrdamper.reports.figures import save_figure
    entries = []
    shown = [("anchor", r["model"]) for r in results["rows"]
             if r["kind"] == "anchor" and r["model"] in overlays]
    shown += sorted(results.get("best", {}).items())
    for k, (kind, label) in enumerate(shown):
        validations = [overlays[label][w] for w in OVERLAY_WINDOWS]
        fig = validation_figure(validations, label)
        svg, _ = save_figure(fig, Path(out_dir) / "figures",
                             f"measured_{k}")
        entries.append({"file": str(svg.relative_to(out_dir)),
                        "caption": f"{label} ({kind}): measured and model "
                                   f"force on the held-out part of "
                                   f"ranran_50 and on ransim_u, against "
                                   f"time, velocity and displacement"})
    return entries
