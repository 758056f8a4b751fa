"""The outputs of ``mrdamper compare``: a run against a reference (a
Simulink or MATLAB export), by Simulink Data Inspector's rules
(:mod:`mrdamper.files.comparison`).

Written into one folder, each file to a temporary name first and renamed
when complete (:mod:`mrdamper.files.staging`):

- ``compare.json``: :meth:`mrdamper.files.comparison.Comparison.as_json`;
- ``figures/<signal>.svg`` and ``.png``: per signal the reference and the
  reproduction against time with the tolerance band shaded, and below, on
  its own axis, the difference (reproduction - reference) with the band
  about the reference; points out of tolerance marked, the largest
  difference circled, the compared window marked when it is shorter than
  the run;
- ``compare.html`` (one self-contained file, figures inline SVG) and
  ``compare.pdf`` (WeasyPrint), from ``templates/compare.html.j2``, built
  as the reproduction report is (:mod:`mrdamper.reports.report`): the verdict
  table, the tolerances and rules, the reference and the run, every
  figure;
- ``compare.rrd``: both runs as Rerun series, ``/reference/<signal>`` and
  ``/reproduction/<signal>``, the band as ``/band/<signal>/lower`` and
  ``upper``, against the timeline ``time`` (s), with a blueprint of one
  overlay view per signal.
"""

import json
import re
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from mrdamper.files import comparison as sdi
from mrdamper.files.staging import atomic_path, write_text
from mrdamper.constants.units import SIGNALS
from mrdamper.reports.figures import ABSCISSAE, LEGEND, plt, save_figure
from mrdamper.reports.report import environment, inline_svg, write_pdf
from mrdamper.reports.styles import PALETTE
from mrdamper.reports.traces.layout import TIMELINE

#: Colours of the reference and the reproduction (matplotlib's C1 and C0,
#: the same in the figures and in the Rerun views), of the band and of the
#: points out of tolerance.
REFERENCE_COLOUR = PALETTE[1]
OURS_COLOUR = PALETTE[0]
BAND_COLOUR = (160, 160, 160)
OUT_COLOUR = PALETTE[3]

#: At most this many points out of tolerance are marked on a figure (evenly
#: spread over them, the legend says how many there are).
MAX_MARKS = 200

#: Curves of more points than four times this are drawn reduced to the
#: first, lowest, highest and last point of each of this many slices of
#: their samples (a slice is about a pixel of the PNG): every extreme
#: stays, and a figure of a long run stays small enough to inline.
SLICES = 600

#: gids (SVG ids) of the marked points, of the largest difference and of
#: the compared window's edges.
OUT_GID = "out-of-tolerance"
LARGEST_GID = "largest-difference"
WINDOW_GID = "compared-window"

#: What a status reads as.
VERDICTS = {"within": "within tolerance", "out": "out of tolerance"}


def _hex(rgb):
    return "#" + "".join(f"{c:02x}" for c in rgb)


def signal_unit(compared):
    """The unit of a compared signal: :data:`mrdamper.constants.units.SIGNALS`'
    for
    our signals, else the signal's own (``"-"`` for none)."""
    name = compared.result.name
    if name in SIGNALS:
        return SIGNALS[name][1]
    return compared.ours.unit or compared.reference.unit or "-"


def _with_unit(text, unit):
    return text if unit in ("-", "") else f"{text} ({unit})"


def _plain(text):
    """``text`` for matplotlib as it stands: a ``$`` in a signal's name or
    unit starts no mathtext."""
    return text.replace("$", r"\$")


def _g(value, digits=4):
    """A number as text, ``digits`` significant figures; None as a dash."""
    return "–" if value is None else f"{value:.{digits}g}"


def _shorter_than_run(compared):
    """Whether the compared window leaves out part of the run."""
    start, stop = compared.result.window
    return start > compared.ours.t[0] or stop < compared.ours.t[-1]


def file_stems(comparison):
    """A file name (no extension) per compared signal: its name with
    anything but letters, digits, ``_``, ``.`` and ``-`` as ``_``, made
    unique."""
    stems, seen = [], set()
    for compared in comparison.signals:
        stem = re.sub(r"[^A-Za-z0-9_.-]", "_", compared.result.name)
        stem = stem.lstrip(".") or "signal"
        candidate, k = stem, 2
        while candidate.lower() in seen:
            candidate, k = f"{stem}_{k}", k + 1
        seen.add(candidate.lower())
        stems.append(candidate)
    return stems


def figure_title(compared):
    """The figure's title: the signal, its verdict, its largest
    difference and when."""
    r = compared.result
    unit = signal_unit(compared)
    against = ("" if r.reference_name == r.name
               else f" (reference {r.reference_name})")
    unit_text = "" if unit == "-" else f" {unit}"
    return (f"{r.name}{against}: {VERDICTS[r.status]}\n"
            f"largest |difference| {_g(r.max_abs_difference)}{unit_text} "
            f"at t = {_g(r.time_of_max)} s")


def _marked(indices):
    """At most :data:`MAX_MARKS` of ``indices``, evenly spread."""
    if len(indices) <= MAX_MARKS:
        return indices
    return indices[np.unique(np.linspace(0, len(indices) - 1,
                                         MAX_MARKS).round().astype(int))]


def _kept(t, *curves):
    """Indices of ``t`` to draw ``curves`` (arrays on ``t``) with: all of
    them for a short run, else per slice of :data:`SLICES` its first and
    last point and where each curve is lowest and highest."""
    if len(t) <= 4 * SLICES:
        return np.arange(len(t))
    edges = np.linspace(0, len(t), SLICES + 1).astype(int)
    keep = [edges[:-1], edges[1:] - 1]
    for values in curves:
        for pick in (np.argmin, np.argmax):
            keep.append(np.array([lo + pick(values[lo:hi]) for lo, hi
                                  in zip(edges[:-1], edges[1:])]))
    return np.unique(np.concatenate(keep))


def overlay_figure(compared):
    """The overlay figure of one compared signal (a matplotlib figure)."""
    r, a = compared.result, compared.aligned
    unit = signal_unit(compared)
    difference = a.ours - a.reference
    fig, (ax, diff_ax) = plt.subplots(
        2, 1, sharex=True, figsize=(7.0, 4.8), layout="constrained",
        gridspec_kw={"height_ratios": [2.0, 1.3]})
    band = _kept(a.t, a.lower, a.upper)
    ax.fill_between(a.t[band], a.lower[band], a.upper[band],
                    color=_hex(BAND_COLOUR), alpha=0.45, linewidth=0,
                    label="tolerance band")
    for signal, colour, width, style, label in (
            (compared.reference, REFERENCE_COLOUR, 1.6, "-",
             f"reference: {r.reference_name}"),
            (compared.ours, OURS_COLOUR, 1.0, (0, (5, 2)),
             f"reproduction: {r.name}")):
        kept = _kept(signal.t, signal.values)
        ax.plot(signal.t[kept], signal.values[kept], color=_hex(colour),
                linewidth=width, linestyle=style, label=_plain(label))
    below, above = a.lower - a.reference, a.upper - a.reference
    band = _kept(a.t, below, above)
    diff_ax.fill_between(a.t[band], below[band], above[band],
                         color=_hex(BAND_COLOUR), alpha=0.45, linewidth=0,
                         label="band about the reference")
    kept = _kept(a.t, difference)
    diff_ax.plot(a.t[kept], difference[kept], color="#333333", linewidth=1.0,
                 label="reproduction - reference")
    worst = int(np.argmax(np.abs(difference)))
    diff_ax.plot(a.t[worst], difference[worst], linestyle="none", marker="o",
                 markersize=7, markerfacecolor="none", markeredgecolor="black",
                 markeredgewidth=1.0, zorder=6, gid=LARGEST_GID,
                 label=f"largest |difference|, t = {_g(a.t[worst])} s")
    out = np.flatnonzero(~a.inside)
    if len(out):
        marks = _marked(out)
        shown = ("" if len(marks) == len(out)
                 else f", {len(marks)} marked")
        style = {"linestyle": "none", "marker": "x", "markersize": 4,
                 "markeredgewidth": 0.9, "color": _hex(OUT_COLOUR),
                 "zorder": 5}
        ax.plot(a.t[marks], a.ours[marks], gid=OUT_GID, **style,
                label=f"out of tolerance: {len(out)} of {len(a.t)} "
                      f"points{shown}")
        diff_ax.plot(a.t[marks], difference[marks], gid=OUT_GID + "-difference",
                     **style)
    if _shorter_than_run(compared):
        start, stop = r.window
        for axes in (ax, diff_ax):
            for edge in (start, stop):
                axes.axvline(edge, color="#555555", linewidth=0.9,
                             linestyle=(0, (2, 2)), gid=WINDOW_GID)
        ax.lines[-1].set_label(f"compared window {_g(start)} to {_g(stop)} s")
    ax.set_ylabel(_plain(_with_unit(r.name, unit)))
    diff_ax.set_ylabel(_plain(_with_unit("Difference", unit)))
    diff_ax.set_xlabel(ABSCISSAE["t"])
    fig.suptitle(_plain(figure_title(compared)), fontsize=10)
    ax.legend(**LEGEND)
    diff_ax.legend(**LEGEND)
    return fig


def rules():
    """SDI's rules as :mod:`mrdamper.files.comparison` states them: (the list
    items, the paragraph on the defaults)."""
    doc = sdi.__doc__
    items = []
    for line in doc.splitlines():
        if line.startswith("- "):
            items.append(line[2:].strip())
        elif line.startswith("  ") and items:
            items[-1] += " " + line.strip()
    defaults = " ".join(next(p for p in doc.split("\n\n")
                             if p.startswith("Defaults")).split())
    return items, defaults


def verdict_rows(comparison):
    """One row of the verdict table per signal, its cells as text."""
    rows = []
    for compared in comparison.signals:
        r = compared.result
        unit = signal_unit(compared)
        rows.append({
            "name": r.name, "reference_name": r.reference_name,
            "unit": unit, "status": r.status, "verdict": VERDICTS[r.status],
            "max_abs_difference": _g(r.max_abs_difference),
            "time_of_max": _g(r.time_of_max),
            "first_violation_time": _g(r.first_violation_time),
            "percent_out": f"{100 * r.fraction_out:.3g}",
            "rms_difference": _g(r.rms_difference),
            "window": f"{_g(r.window[0])} to {_g(r.window[1])}",
            "covers": (f"{100 * r.covers:.3g} % of the run"
                       if _shorter_than_run(compared) else ""),
            "points": r.points, "abs_tol": _g(r.abs_tol),
            "reason": r.reason or ""})
    return rows


def summary(comparison):
    """The overall verdict as one sentence."""
    names = [c.result.name for c in comparison.signals]
    out = [c.result.name for c in comparison.signals
           if c.result.status == "out"]
    if not out:
        return (f"Within tolerance: all {len(names)} matched signals "
                f"({', '.join(names)}) lie in the band at every point.")
    return (f"Out of tolerance: {len(out)} of {len(names)} matched signals "
            f"({', '.join(out)}) leave the band.")


def context(comparison, figures, title):
    """Everything the template shows; ``figures`` are (stem, svg text)."""
    items, defaults = rules()
    shown = []
    for k, (compared, (stem, svg)) in enumerate(
            zip(comparison.signals, figures), start=1):
        r = compared.result
        shown.append({
            "id": f"fig-{stem}", "number": k, "name": r.name,
            "reference_name": r.reference_name, "verdict": VERDICTS[r.status],
            "status": r.status,
            "files": [f"figures/{stem}.svg", f"figures/{stem}.png"],
            "window_note": (
                f"Compared from {_g(r.window[0])} to {_g(r.window[1])} s, "
                f"{100 * r.covers:.3g} % of the run (dashed lines); the "
                f"band and the difference are drawn over that window only."
                if _shorter_than_run(compared) else ""),
            "svg": inline_svg(svg, f"fig-{stem}")})
    return {"title": title, "reference": comparison.reference,
            "run": comparison.run, "status": comparison.status,
            "verdict": VERDICTS[comparison.status],
            "summary": summary(comparison),
            "tolerances": comparison.as_json()["tolerances"],
            "rules": items, "defaults": defaults,
            "rows": verdict_rows(comparison), "figures": shown,
            "max_marks": MAX_MARKS, "slices": SLICES}


def render_html(ctx, figures="inline"):
    """The comparison page as one HTML string (CSS inline, the SVG figures
    ``figures``: a key of :data:`mrdamper.reports.report.FIGURE_FORMS`)."""
    return environment(figures).get_template("compare.html.j2").render(**ctx)


def entity(*parts):
    """An entity path of escaped parts."""
    return "/" + "/".join(rr.escape_entity_path_part(p) for p in parts)


def _series(comparison):
    """(entity path, legend name, colour, width, times, values) of every
    series the recording holds."""
    found = []
    for compared in comparison.signals:
        r, a = compared.result, compared.aligned
        unit = signal_unit(compared)
        found += [
            (entity("reference", r.name),
             _with_unit(f"reference: {r.reference_name}", unit),
             REFERENCE_COLOUR, 2.0, compared.reference.t,
             compared.reference.values),
            (entity("reproduction", r.name),
             _with_unit(f"reproduction: {r.name}", unit), OURS_COLOUR, 1.2,
             compared.ours.t, compared.ours.values),
            (entity("band", r.name, "lower"), "band: lower", BAND_COLOUR, 0.8,
             a.t, a.lower),
            (entity("band", r.name, "upper"), "band: upper", BAND_COLOUR, 0.8,
             a.t, a.upper)]
    return found


def comparison_blueprint(comparison):
    """One time-series view per signal (reference, reproduction and the
    band), then the about text."""
    views = []
    for compared in comparison.signals:
        r = compared.result
        views.append(rrb.TimeSeriesView(
            name=f"{_with_unit(r.name, signal_unit(compared))}: "
                 f"{VERDICTS[r.status]}", origin="/",
            contents=[entity("reference", r.name),
                      entity("reproduction", r.name),
                      entity("band", r.name, "lower"),
                      entity("band", r.name, "upper")],
            plot_legend=rrb.PlotLegend(corner="RightBottom", visible=True)))
    grid = rrb.Grid(*views, name="reference and reproduction",
                    grid_columns=min(2, len(views)))
    return rrb.Blueprint(
        rrb.Tabs(grid, rrb.TextDocumentView(name="about", origin="/about")),
        collapse_panels=False)


def about_text(comparison, title):
    """The markdown of the recording's ``about`` tab."""
    lines = [f"# {title}", "", f"Reference: `{comparison.reference}`; run: "
             f"`{comparison.run}`. {summary(comparison)}", "",
             "Each signal of the reference is logged at `/reference/<signal>`"
             " and of the run at `/reproduction/<signal>`, against the "
             f"timeline `{TIMELINE}` (s); the tolerance band at "
             "`/band/<signal>/lower` and `upper`, over the compared window.",
             "", "## Signals", ""]
    for row in verdict_rows(comparison):
        unit = "" if row["unit"] == "-" else f" {row['unit']}"
        lines.append(
            f"- `{row['name']}` against `{row['reference_name']}`: "
            f"{row['verdict']}, largest |difference| "
            f"{row['max_abs_difference']}{unit} at t = {row['time_of_max']} s"
            f", window {row['window']} s")
    return "\n".join(lines) + "\n"


def write_rrd(path, comparison, title):
    """The Rerun recording ``path`` (atomically); entity path -> (times,
    values) of what it logged."""
    logged = {}
    with atomic_path(path) as tmp:
        rec = rr.RecordingStream("mrdamper")
        try:
            rec.save(tmp, default_blueprint=comparison_blueprint(comparison))
            rec.log("/about", rr.TextDocument(about_text(comparison, title),
                                              media_type="text/markdown"),
                    static=True, strict=True)
            for where, name, colour, width, t, values in _series(comparison):
                rec.log(where, rr.SeriesLines(names=name, colors=[colour],
                                              widths=width),
                        static=True, strict=True)
                rec.send_columns(
                    where, indexes=[rr.TimeColumn(TIMELINE, duration=t)],
                    columns=rr.Scalars.columns(scalars=values), strict=True)
                logged[where] = (t, values)
            rec.flush()
        finally:
            rec.disconnect()
    return logged


def write_comparison(out_dir, comparison, title=None, json_only=False):
    """Write the outputs of ``mrdamper compare`` into ``out_dir``, each
    file atomically.

    Parameters
    ----------
    out_dir : path-like
        An existing folder; ``figures/`` in it is made if need be.
    comparison : mrdamper.files.comparison.Comparison
        What :func:`mrdamper.files.comparison.compare` found.
    title : str, optional
        Heading of the page and of the recording's about text; by default
        "<run> against <the reference's file name>".
    json_only : bool
        Write ``compare.json`` alone (``compare --json-only``).

    Returns
    -------
    list of pathlib.Path
        ``compare.json``, each figure's SVG and PNG, ``compare.html``,
        ``compare.pdf`` and ``compare.rrd``, in the order written.
    """
    out_dir = Path(out_dir)
    title = title or (f"{comparison.run} against "
                      f"{Path(comparison.reference).name}")
    paths = [out_dir / "compare.json"]
    write_text(paths[0], json.dumps(comparison.as_json(), indent=2) + "\n")
    if json_only:
        return paths
    figures = []
    for compared, stem in zip(comparison.signals, file_stems(comparison)):
        svg, png = save_figure(overlay_figure(compared), out_dir / "figures",
                               stem)
        paths += [svg, png]
        figures.append((stem, svg.read_text(encoding="utf-8")))
    ctx = context(comparison, figures, title)
    paths.append(out_dir / "compare.html")
    write_text(paths[-1], render_html(ctx))
    paths.append(out_dir / "compare.pdf")
    write_pdf(render_html(ctx, figures="image"), paths[-1])
    paths.append(out_dir / "compare.rrd")
    write_rrd(paths[-1], comparison, title)
    return paths
