"""Chapter 4 figures, drawn like the thesis's so they can be laid beside it,
each with the thesis's reported values marked on it:

- Figs 4.4-4.6 (the Bouc-Wen damper at 0-5 A): Table 4.1's peak force of
  each current, a diamond in that current's colour at the abscissa where the
  reproduced curve peaks, so the reader sees the reproduced peak above (or
  at) the thesis's;
- Figs 4.7-4.9 (force tracking): Section 4.3's desired and actual peaks as
  dashed lines, and below the forces the commanded current ``i`` that Eq 3.1
  gives, between the current limits.

Legends stand outside the axes (on the right), so they cover no curve.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mrdamper.files.staging import atomic_path  # noqa: E402
from mrdamper.reports.styles import mpl_colour, panels_of, variant_style
from mrdamper.constants.thesis import (CURRENT_MAX_A, CURRENT_MIN_A,
                                       FIGURE_CAPTIONS, TABLE_4_1_PEAK_N,
                                       TRACKING)

plt.rcParams.update({
    "svg.fonttype": "none",          # text stays text in the SVG
    "svg.hashsalt": "mrdamper",      # stable ids: the same run, the same file
    "figure.figsize": (7.0, 3.5),   # two figures and captions a page
    "axes.grid": True,
})

#: The axis label of each signal drawn against: one unit per quantity in
#: every figure, the SI units the thesis's Figs 4.1-4.6 are labelled in.
ABSCISSAE = {
    "t": "Time (s)",
    "xdot": "Velocity (m/s)",
    "x": "Displacement (m)",
}

#: Chapter 4 figures of the damper models: (abscissa signal, which curves).
DAMPER_FIGURES = {
    "4.1": ("t", "bw_vs_mbw"), "4.2": ("xdot", "bw_vs_mbw"),
    "4.3": ("x", "bw_vs_mbw"), "4.4": ("x", "currents"),
    "4.5": ("xdot", "currents"), "4.6": ("t", "currents"),
}

#: The figures on which Table 4.1's peaks are marked.
TABLE_4_1_FIGURES = ("4.4", "4.5", "4.6")

#: gid (SVG id) of the marker of Table 4.1's peak at ``current`` A, and of
#: Section 4.3's reported peaks.
PEAK_GID = "thesis-peak-{current}A"
DESIRED_GID = "thesis-desired-peak"
ACTUAL_GID = "thesis-actual-peak"

#: A legend beside the axes, its top at the axes' top (constrained layout
#: makes room for it).
LEGEND = {"loc": "upper left", "bbox_to_anchor": (1.02, 1.0),
          "borderaxespad": 0.0, "fontsize": 8}

#: The legend of a column of small multiples: above its top panel, the
#: column's title as its title.
COLUMN_LEGEND = {"loc": "lower center", "bbox_to_anchor": (0.5, 1.02),
                 "borderaxespad": 0.0, "fontsize": 8, "ncol": 2,
                 "title_fontsize": 8.5, "frameon": False}


def signal(response, name):
    """A named signal of a time response (``t`` for time; an input such as a
    constant current is broadcast over the run's time)."""
    if name == "t":
        return response.time
    if name in (response.output_labels or ()):
        return response.outputs[name]
    values = np.asarray(response.inputs[name], dtype=float).ravel()
    return np.broadcast_to(values, response.time.shape) \
        if values.size == 1 else values


def constant_current(response):
    """The run's commanded current if it is one constant (A), else None."""
    labels = list(response.input_labels or ()) + list(
        response.output_labels or ())
    if "i" not in labels:
        return None
    current = np.unique(signal(response, "i"))
    return float(current[0]) if current.size == 1 else None


def _table_4_1_peak(current):
    """Table 4.1's peak (N) at ``current`` A, or None off the table."""
    for printed, peak in TABLE_4_1_PEAK_N.items():
        if current is not None and abs(printed - current) < 1e-9:
            return printed, peak
    return None


def force_figure(number, curves, abscissa):
    """Force against ``abscissa`` for each ``(label, response)`` in ``curves``,
    titled with the thesis's caption of Figure ``number``; on Figs 4.4-4.6,
    Table 4.1's peak of each run's current marked."""
    fig, ax = plt.subplots(layout="constrained")
    for k, (label, response) in enumerate(curves):
        abscissae, force = signal(response, abscissa), response.outputs["F"]
        # The k-th colour of matplotlib's cycle, as the Rerun traces use,
        # and the k-th line style: six currents stay apart in grey print
        colour, dashes = variant_style(k)
        (line,) = ax.plot(abscissae, force, label=label, linewidth=1.2,
                          color=mpl_colour(colour), linestyle=dashes)
        reported = (_table_4_1_peak(constant_current(response))
                    if number in TABLE_4_1_FIGURES else None)
        if reported:
            current, peak = reported
            at = int(np.argmax(force))
            ax.plot([abscissae[at]], [peak], linestyle="none", marker="D",
                    markersize=6, markerfacecolor=line.get_color(),
                    markeredgecolor="black", markeredgewidth=0.8, zorder=5,
                    gid=PEAK_GID.format(current=current),
                    label=f"Table 4.1, {current} A: {peak:.1f} N")
    ax.set_xlabel(ABSCISSAE[abscissa])
    ax.set_ylabel("Force (N)")
    fig.suptitle(f"Figure {number} {FIGURE_CAPTIONS[number]}", fontsize=10)
    handles, labels = ax.get_legend_handles_labels()
    if number in TABLE_4_1_FIGURES:
        # Each current's curve, then each current's reported peak.
        order = sorted(range(len(labels)),
                       key=lambda k: labels[k].startswith("Table 4.1"))
        handles, labels = [handles[k] for k in order], [labels[k] for k in
                                                         order]
    ax.legend(handles, labels, **LEGEND)
    return fig


def save_figure_as(fig, path, close=True):
    """Write ``fig`` to ``path`` in the format its suffix names (svg, png,
    pdf), atomically: the file is whole or not there."""
    suffix = str(path).rsplit(".", 1)[-1].lower()
    if "." not in str(path) or suffix not in ("svg", "png", "pdf"):
        raise ValueError(f"path: {str(path)!r} must end in .svg, .png or "
                         f".pdf (the figure's format)")
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=suffix, dpi=150,
                        metadata={"Date": None} if suffix == "svg" else None)
    finally:
        if close:
            plt.close(fig)
    return path


def save_figure(fig, directory, stem):
    """Write ``fig`` as ``stem.svg`` and ``stem.png`` in ``directory``,
    each atomically; returns the two paths."""
    paths = []
    for ext in ("svg", "png"):
        path = directory / f"{stem}.{ext}"
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=ext, dpi=150,
                        metadata={"Date": None} if ext == "svg" else None)
        paths.append(path)
    plt.close(fig)
    return paths


def _reported(number):
    """Section 4.3's row of the figure ``number`` (Figs 4.7-4.9)."""
    return next(row for row in TRACKING.values() if row["figure"] == number)


def tracking_figure(number, response):
    """Desired and actual force against time (Figs 4.7-4.9), with Section
    4.3's reported desired and actual peaks, and the commanded current
    below."""
    reported = _reported(number)
    fig, (ax, current_ax) = plt.subplots(
        2, 1, sharex=True, figsize=(7.0, 4.4), layout="constrained",
        gridspec_kw={"height_ratios": [2.4, 1]})
    (desired,) = ax.plot(response.time, response.outputs["Fc"],
                         label="Desired force", linewidth=1.2)
    (actual,) = ax.plot(response.time, response.outputs["F"],
                        label="Actual force", linewidth=1.2)
    ax.axhline(reported["desired_peak_N"], color=desired.get_color(),
               linestyle=(0, (6, 3)), linewidth=1.0, gid=DESIRED_GID,
               label=f"Thesis: desired peak {reported['desired_peak_N']:.1f} N")
    ax.axhline(reported["actual_peak_N"], color=actual.get_color(),
               linestyle=(0, (2, 2)), linewidth=1.2, gid=ACTUAL_GID,
               label=f"Thesis: actual peak {reported['actual_peak_N']:.1f} N")
    ax.set_ylabel("Force (N)")
    fig.suptitle(f"Figure {number} {FIGURE_CAPTIONS[number]}", fontsize=10)
    current_ax.plot(response.time, signal(response, "i"), color="#2ca02c",
                    linewidth=1.2, label="Commanded current i")
    for limit, name in ((CURRENT_MIN_A, "Imin"), (CURRENT_MAX_A, "Imax")):
        current_ax.axhline(limit, color="#777777", linewidth=0.8,
                           linestyle=":")
    current_ax.set_yticks([CURRENT_MIN_A, (CURRENT_MIN_A + CURRENT_MAX_A) / 2,
                           CURRENT_MAX_A])
    span = CURRENT_MAX_A - CURRENT_MIN_A
    current_ax.set_ylim(CURRENT_MIN_A - 0.08 * span,
                        CURRENT_MAX_A + 0.08 * span)
    current_ax.set_ylabel("Current i (A)")
    current_ax.set_xlabel(ABSCISSAE["t"])
    handles, labels = [], []
    for axes in (ax, current_ax):
        h, lab = axes.get_legend_handles_labels()
        handles += h
        labels += lab
    ax.legend(handles, labels, **LEGEND)
    return fig


# -- the quarter car (mrdamper.studies.ridestudy)
# -----------------------------------

#: The bump figure's panels: (signal, axis label, scale from SI).
BUMP_PANELS = (
    ("zs_ddot", "Body accel. (m/s²)", 1.0),
    ("x", "Susp. travel (m)", 1.0),
    ("tyre_load", "Dyn. tyre load (N)", 1.0),
    ("F", "Damper force (N)", 1.0),
    ("u", "Current u (A)", 1.0),
)

#: The window of road C drawn (s): its length, and where it starts when
#: the run is long enough.
ROAD_WINDOW_S = 3.0
ROAD_WINDOW_START_S = 10.0

#: Tick labels of a log axis as plain numbers.
PLAIN_TICKS = matplotlib.ticker.FuncFormatter(lambda value, _: f"{value:g}")

#: gid (SVG id) of the closed-form transmissibility of the linear car.
CLOSED_FORM_GID = "closed-form-linear"


def _study_runs(entry, road):
    """The study's runs on ``road``, each with its line's style: its
    variant's colour and line style
    (:func:`mrdamper.reports.styles.variant_style`,
    by the variant's place in the study, as in the Rerun traces)."""
    from mrdamper.studies.ridestudy import VARIANTS
    order = list(VARIANTS)
    runs = []
    for run in entry["runs"]:
        if run["road"] == road:
            colour, dashes = variant_style(order.index(run["variant"]))
            runs.append((run, {"color": mpl_colour(colour),
                               "linestyle": dashes}))
    return runs


def _study_panels(entry, road):
    """The runs on ``road`` in panels of at most
    :data:`mrdamper.reports.styles.CURVES_PER_PANEL`: the passive dampers, then
    the
    controlled ones. [(title, [(run, style)])]."""
    from mrdamper.studies.ridestudy import VARIANTS
    runs = {run["variant"]: (run, style)
            for run, style in _study_runs(entry, road)}
    kind = {label: "passive" if VARIANTS[label][0] == "passive"
            else "controlled" for label in runs}
    return [(f"{name} dampers", [runs[label] for label in labels])
            for name, labels in panels_of(list(runs), kind)]


def road_window(duration):
    """The window (start, end) of road C that the report draws, inside a
    run of ``duration`` s: from :data:`ROAD_WINDOW_START_S` when the run is
    long enough, else its last :data:`ROAD_WINDOW_S` s."""
    start = min(ROAD_WINDOW_START_S, max(0.0, duration - ROAD_WINDOW_S))
    return start, min(duration, start + ROAD_WINDOW_S)


def linear_transmissibility(f, vehicle, c):
    """|Zs/Zr| of the linear quarter car (masses ``ms``, ``mu``, springs
    ``ks``, ``kt`` of ``vehicle``, a viscous damper ``c`` N s/m) at the
    frequencies ``f`` (Hz), from its closed form

        Zs/Zr = kt (c s + ks) / [(ms s^2 + c s + ks)(mu s^2 + c s + ks + kt)
                                 - (c s + ks)^2],

    as a python-control transfer function."""
    import control as ct
    s = ct.tf("s")
    ms, mu, ks, kt = (vehicle[k] for k in ("ms", "mu", "ks", "kt"))
    h = kt * (c * s + ks) / ((ms * s ** 2 + c * s + ks)
                             * (mu * s ** 2 + c * s + ks + kt)
                             - (c * s + ks) ** 2)
    return np.abs(h(2j * np.pi * np.asarray(f, dtype=float)))


def quarter_car_bump_figure(entry, responses):
    """The bump: body acceleration, suspension travel, dynamic tyre load,
    damper force and filtered current against time, every variant of the
    study (``entry`` its results entry, ``responses`` its thinned
    traces), a column per panel of :func:`_study_panels` (passive,
    controlled), the rows on one scale each."""
    from mrdamper.engine.simulation import signal_values
    panels = _study_panels(entry, "bump")
    fig, grid = plt.subplots(len(BUMP_PANELS), len(panels), sharex=True,
                             sharey="row", figsize=(7.0, 8.4),
                             layout="constrained", squeeze=False)
    for column, (title, runs) in zip(grid.T, panels):
        for run, style in runs:
            response = responses[run["name"]]
            for ax, (name, _, scale) in zip(column, BUMP_PANELS):
                values = signal_values(response, name)
                if values is not None:
                    ax.plot(response.time, scale * values, linewidth=1.0,
                            label=run["variant"], **style)
        column[0].legend(title=title, **COLUMN_LEGEND)
        column[-1].set_xlabel(ABSCISSAE["t"])
    for row, (_, label, _) in zip(grid, BUMP_PANELS):
        row[0].set_ylabel(label, fontsize=8)
        for ax in row:
            ax.tick_params(labelsize=8)
    span = CURRENT_MAX_A - CURRENT_MIN_A
    grid[-1, 0].set_ylim(CURRENT_MIN_A - 0.08 * span,
                         CURRENT_MAX_A + 0.08 * span)
    road = entry["roads"]["bump"]
    fig.suptitle(f"Quarter car over a {1e3 * road['height_m']:g} mm bump at "
                 f"{road['speed_m_per_s']:g} m/s", fontsize=10)
    return fig


def quarter_car_road_figure(entry, responses):
    """Road C: the body acceleration of a few variants
    (:data:`mrdamper.studies.ridestudy.ROAD_FIGURE_VARIANTS`) over a window of
    a
    few seconds (:func:`road_window`), one axes each on one scale, each
    labelled with the run's RMS and Wk-weighted RMS."""
    from mrdamper.studies.ridestudy import ROAD_FIGURE_VARIANTS
    from mrdamper.engine.simulation import signal_values
    runs = {run["variant"]: (run, style)
            for run, style in _study_runs(entry, "C")}
    shown = [runs[v] for v in ROAD_FIGURE_VARIANTS if v in runs]
    start, end = road_window(entry["roads"]["C"]["duration_s"])
    fig, axes = plt.subplots(len(shown), 1, sharex=True, sharey=True,
                             figsize=(7.0, 5.6), layout="constrained",
                             squeeze=False)
    for ax, (run, style) in zip(axes[:, 0], shown):
        response = responses[run["name"]]
        t = response.time
        keep = (t >= start) & (t <= end)
        ax.plot(t[keep], signal_values(response, "zs_ddot")[keep],
                color=style["color"], linewidth=1.0)
        m = run["metrics"]
        ax.text(0.01, 0.95, f"{run['variant']}: RMS "
                f"{m['body_acceleration_rms']:.3f}, Wk "
                f"{m['body_acceleration_wk_rms']:.3f} m/s²",
                transform=ax.transAxes, fontsize=8, va="top",
                bbox={"facecolor": "white", "edgecolor": "none",
                      "alpha": 0.8, "pad": 1.5})
        ax.tick_params(labelsize=8)
    axes[-1, 0].set_xlabel(ABSCISSAE["t"])
    axes[-1, 0].set_xlim(start, end)
    fig.supylabel("Body acceleration (m/s²)", fontsize=9)
    road = entry["roads"]["C"]
    fig.suptitle(f"Quarter car on ISO 8608 road {road['class']} at "
                 f"{road['speed_m_per_s']:g} m/s: body acceleration, "
                 f"{start:g}-{end:g} s", fontsize=10)
    return fig


def quarter_car_transmissibility_figure(entry, responses=None):
    """|Zs/Zr| against frequency (log-log) from the sine sweep, every
    variant, a panel per group of :func:`_study_panels` on one scale, one
    above the other, each
    with the closed form of the linear car
    (:func:`linear_transmissibility`) dashed."""
    panels = _study_panels(entry, "sweep")
    fig, axes = plt.subplots(len(panels), 1, sharex=True, sharey=True,
                             figsize=(7.0, 2.0 + 2.2 * len(panels)),
                             layout="constrained", squeeze=False)
    c = entry["linear_damping_N_s_per_m"]
    for ax, (title, runs) in zip(axes[:, 0], panels):
        for run, style in runs:
            found = run["transmissibility"]
            f = np.asarray(found["f_Hz"])
            ax.loglog(f, found["magnitude"], linewidth=1.2,
                      label=run["variant"], **style)
        grid = np.geomspace(f[0], f[-1], 400)
        ax.loglog(grid, linear_transmissibility(grid, entry["vehicle"], c),
                  color="0.45", linestyle=(0, (2, 4)), linewidth=1.6,
                  gid=CLOSED_FORM_GID,
                  label=f"closed form, linear {c:g} N s/m")
        ax.set_ylabel("|Zs / Zr|")
        # plain numbers, 0.1 and 10: a power of ten's exponent is set in a
        # smaller size than the page's 8 pt
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_formatter(PLAIN_TICKS)
        ax.legend(title=title, **{**LEGEND, "title_fontsize": 8.5})
    axes[-1, 0].set_xlabel("Frequency (Hz)")
    road = entry["roads"]["sweep"]
    fig.suptitle(f"Quarter car: transmissibility from a "
                 f"{road['f_start_Hz']:g}-{road['f_stop_Hz']:g} Hz sweep of "
                 f"{1e3 * road['amplitude_m']:g} mm, {road['duration_s']:g} s",
                 fontsize=10)
    return fig


#: The quarter-car figures: key in ``results["figures"]`` -> (file stem,
#: builder of (study entry, thinned responses)).
QUARTER_CAR_FIGURES = {
    "quarter_car.bump": ("quarter_car_bump", quarter_car_bump_figure),
    "quarter_car.road_C": ("quarter_car_road_C", quarter_car_road_figure),
    "quarter_car.transmissibility": ("quarter_car_transmissibility",
                                     quarter_car_transmissibility_figure),
}


# -- any response (mrdamper.plot) --------------------------------------------

def response_figure(response, signals=None, units=None):
    """The signals of any ``control.TimeResponseData`` against time, an
    axes per unit (``units``: signal -> unit, as
    :func:`mrdamper.reports.signals.response_signals` reads them), at most
    :data:`mrdamper.reports.styles.CURVES_PER_PANEL` curves an axes, each its
    own
    colour and line style; ``signals`` the names to draw (default: every
    output, input and state)."""
    from mrdamper.engine.simulation import signal_values
    from mrdamper.reports.signals import response_signals
    table = response_signals(response, units)
    names = list(table) if signals is None else list(signals)
    missing = [n for n in names if n not in table]
    if missing:
        raise ValueError(f"signals: no signal {', '.join(map(repr, missing))}"
                         f" in the response (its signals: "
                         f"{', '.join(table)})")
    if not names:
        raise ValueError("signals: give at least one signal to draw")
    panels = panels_of(names, {n: table[n][1] for n in names})
    fig, axes = plt.subplots(len(panels), 1, sharex=True, squeeze=False,
                             figsize=(7.0, 1.2 + 1.9 * len(panels)),
                             layout="constrained")
    for ax, (unit, members) in zip(axes[:, 0], panels):
        for k, name in enumerate(members):
            colour, dashes = variant_style(k)
            ax.plot(response.time, signal_values(response, name),
                    color=mpl_colour(colour), linestyle=dashes,
                    linewidth=1.2, label=name)
        ax.set_ylabel("" if unit == "-" else f"({unit})")
        ax.legend(**LEGEND)
    axes[-1, 0].set_xlabel(ABSCISSAE["t"])
    return fig
