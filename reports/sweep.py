"""What ``mrdamper sweep`` draws: the characterisation maps (peak force and
equivalent damping against current and frequency, one panel per
amplitude), the force-velocity and force-displacement loop families of
the last cycle, and ``sweep.rrd``, each point's last cycle in Rerun."""

from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from mrdamper.files.staging import atomic_path
from mrdamper.reports.figures import plt, save_figure

#: The maps drawn: column -> its label.
MAPS = {"peak_force_N": "peak force (N)",
        "equivalent_damping_N_s_per_m": "equivalent damping (N s/m)"}


#: Loop panels at most: frequencies across, amplitudes down; a larger grid
#: shows values spread evenly over each axis, and says so.
LOOP_COLUMNS, LOOP_ROWS = 6, 4

#: Cells a map panel writes its values in at most (and only cells at
#: least :data:`CELL_MIN_INCHES` wide at print size).
MAX_CELLS_WITH_VALUES = 120
CELL_MIN_INCHES = 0.25

#: Tick labels a map axis writes at most, and the room one takes across
#: (x) and up (y); beyond, every k-th.
MAX_TICK_LABELS = 12
TICK_LABEL_INCHES = {"x": 0.4, "y": 0.22}

#: Force-against-current lines at most (one per frequency and amplitude).
MAX_CURRENT_LINES = 10


def _axes(rows, column):
    """The sorted distinct values of a column."""
    return sorted({row[column] for row in rows})


def tick_labels(values):
    """Labels of a grid's values, as short as keeps them apart and each
    true to 1 % of its gap to the nearest other value: 0.5:10:8 reads 0.5,
    1.86, 3.21, ..., 10, not 1.85714; 0.1:10:5:log reads 0.1, 0.316, 1,
    3.16, 10; values typed as 0.5,1,2 read as typed."""
    values = [float(v) for v in values]
    if len(values) > 1:
        gaps = np.abs(np.diff(values))
        nearest = np.minimum(np.append(gaps, np.inf),
                             np.insert(gaps, 0, np.inf))
    else:
        nearest = np.array([abs(values[0]) or 1.0])
    for digits in range(1, 16):
        labels = [f"{v:.{digits}g}" for v in values]
        if len(set(labels)) == len(labels) and all(
                abs(float(label) - v) <= 0.01 * gap
                for label, v, gap in zip(labels, values, nearest)):
            return labels
    return [f"{v:g}" for v in values]


def _short(value):
    """A cell's value in at most four characters: 460, 8.6k, 17k."""
    size = abs(value)
    if size >= 9999.5:
        return f"{value / 1000:.0f}k"
    if size >= 999.5:
        return f"{value / 1000:.1f}k"
    return f"{value:.3g}"


def _spread(values, most):
    """At most ``most`` of ``values``, evenly spread, the ends kept."""
    if len(values) <= most:
        return list(values)
    picks = np.unique(np.round(np.linspace(0, len(values) - 1, most)))
    return [values[int(k)] for k in picks]


def _ticks(ax, axis, values, inches):
    """Ticks at the grid's values, labelled by :func:`tick_labels`, every
    k-th labelled where more than :data:`MAX_TICK_LABELS`, or than fit
    one to :data:`TICK_LABEL_INCHES` along an axis ``inches`` long."""
    labels = tick_labels(values)
    most = max(2, min(MAX_TICK_LABELS,
                      int(inches / TICK_LABEL_INCHES[axis])))
    every = int(np.ceil(len(values) / most))
    labels = [text if k % every == 0 else "" for k, text in
              enumerate(labels)]
    (ax.set_xticks if axis == "x" else ax.set_yticks)(range(len(values)),
                                                       labels)


def map_figure(rows, column, label):
    """``column`` over current (x) and frequency (y), one panel per
    amplitude; each cell a point, coloured by its value, with the value
    written where the cell is large enough to read."""
    amplitudes = _axes(rows, "amplitude_m")
    currents, frequencies = _axes(rows, "current_A"), _axes(rows,
                                                           "frequency_Hz")
    width = min(4.2 * len(amplitudes), 12)
    fig, axes = plt.subplots(1, len(amplitudes), squeeze=False,
                             figsize=(width, 3.6), layout="constrained")
    values = [row[column] for row in rows]
    low, high = min(values), max(values)
    cell_inches = 0.8 * width / len(amplitudes) / len(currents)
    amplitude_labels = tick_labels(amplitudes)
    for ax, amplitude, shown in zip(axes[0], amplitudes, amplitude_labels):
        table = np.full((len(frequencies), len(currents)), np.nan)
        for row in rows:
            if row["amplitude_m"] == amplitude:
                table[frequencies.index(row["frequency_Hz"]),
                      currents.index(row["current_A"])] = row[column]
        mesh = ax.pcolormesh(np.arange(len(currents) + 1) - 0.5,
                             np.arange(len(frequencies) + 1) - 0.5, table,
                             vmin=low, vmax=high, cmap="viridis")
        ax.grid(False)
        if table.size <= MAX_CELLS_WITH_VALUES and \
                cell_inches >= CELL_MIN_INCHES:
            for (k, j), value in np.ndenumerate(table):
                if np.isfinite(value):
                    ax.text(j, k, _short(value), ha="center",
                            va="center", fontsize=7, color="white" if
                            value < (low + high) / 2 else "black")
        _ticks(ax, "x", currents, 0.8 * width / len(amplitudes))
        _ticks(ax, "y", frequencies, 2.8)
        ax.set_xlabel("current (A)")
        ax.set_ylabel("frequency (Hz)")
        ax.set_title(f"X = {shown} m")
    fig.colorbar(mesh, ax=axes[0].tolist(), label=label)
    return fig


def loop_figure(rows, cycles, abscissa):
    """The last cycle's force against velocity (``abscissa`` 2) or
    displacement (1): one panel per frequency (across) and amplitude
    (down), each point's loop coloured by its current; at most
    :data:`LOOP_COLUMNS` x :data:`LOOP_ROWS` panels, spread over the
    grid."""
    currents = _axes(rows, "current_A")
    all_f, all_x = _axes(rows, "frequency_Hz"), _axes(rows, "amplitude_m")
    frequencies = _spread(all_f, LOOP_COLUMNS)
    amplitudes = _spread(all_x, LOOP_ROWS)
    f_label = dict(zip(all_f, tick_labels(all_f)))
    x_label = dict(zip(all_x, tick_labels(all_x)))
    colour = plt.cm.viridis
    norm = plt.Normalize(min(currents), max(currents) if len(currents) > 1
                         else min(currents) + 1)
    fig, axes = plt.subplots(
        len(amplitudes), len(frequencies), squeeze=False, sharey=True, figsize=(min(2.2 * len(frequencies) + 1.2, 13),
                              1.9 * len(amplitudes) + 0.9),
        layout="constrained")
    panel = {(f, x): axes[r][c] for r, x in enumerate(amplitudes)
             for c, f in enumerate(frequencies)}
    for row, cycle in zip(rows, cycles):
        ax = panel.get((row["frequency_Hz"], row["amplitude_m"]))
        if ax is not None:
            ax.plot(cycle[abscissa], cycle[3], linewidth=0.8,
                    color=colour(norm(row["current_A"])))
    for (f, x), ax in panel.items():
        ax.set_title(f"{f_label[f]} Hz, X = {x_label[x]} m", fontsize=8)
        ax.grid(True, linewidth=0.3)
        ax.tick_params(labelsize=7)
        ax.locator_params(axis="x", nbins=4)
    what = "velocity (m/s)" if abscissa == 2 else "displacement (m)"
    fig.supxlabel(what, fontsize=9)
    fig.supylabel("force (N)", fontsize=9)
    if len(frequencies) < len(all_f) or len(amplitudes) < len(all_x):
        fig.suptitle(f"{len(frequencies)} of {len(all_f)} frequencies, "
                     f"{len(amplitudes)} of {len(all_x)} amplitudes shown "
                     f"(every point is in sweep.rrd)", fontsize=9)
    bar = fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=colour),
                       ax=axes.ravel().tolist(), label="current (A)",
                       aspect=40)
    if len(currents) <= MAX_TICK_LABELS:      # else matplotlib's own
        bar.set_ticks(currents, labels=tick_labels(currents))
    return fig


def dynamic_ranges(rows):
    """For each frequency and amplitude (one peak velocity 2 pi f X): the
    force at the largest velocity at the lowest and the highest current
    of the grid, and their ratio F(Imax)/F(Imin); a list of dicts."""
    currents = _axes(rows, "current_A")
    low, high = currents[0], currents[-1]
    force = {(r["frequency_Hz"], r["amplitude_m"], r["current_A"]):
             r["force_at_peak_velocity_N"] for r in rows}
    out = []
    for f in _axes(rows, "frequency_Hz"):
        for x in _axes(rows, "amplitude_m"):
            if (f, x, low) in force and (f, x, high) in force:
                at_low, at_high = force[(f, x, low)], force[(f, x, high)]
                out.append({"frequency_Hz": f, "amplitude_m": x,
                            "velocity_m_per_s": 2 * np.pi * f * x,
                            "current_low_A": low, "current_high_A": high,
                            "force_low_N": at_low, "force_high_N": at_high,
                            "dynamic_range": (at_high / at_low if at_low
                                              else float("inf"))})
    return out


def force_current_figure(rows):
    """The force at the largest velocity against the current, one line
    per frequency and amplitude (that is, at a fixed peak velocity
    2 pi f X), labelled with its dynamic range F(Imax)/F(Imin); at most
    :data:`MAX_CURRENT_LINES` lines, spread over the velocities."""
    currents = _axes(rows, "current_A")
    ranges = sorted(dynamic_ranges(rows),
                    key=lambda d: d["velocity_m_per_s"])
    shown = _spread(ranges, MAX_CURRENT_LINES)
    colours = plt.cm.plasma(np.linspace(0, 0.85, max(len(shown), 1)))
    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    for colour, d in zip(colours, shown):
        by_current = {r["current_A"]: r["force_at_peak_velocity_N"]
                      for r in rows if r["frequency_Hz"] == d["frequency_Hz"]
                      and r["amplitude_m"] == d["amplitude_m"]}
        ax.plot(currents, [by_current[c] for c in currents], marker="o",
                markersize=3, color=colour,
                label=f"v = {d['velocity_m_per_s']:.3g} m/s: "
                      f"F({d['current_high_A']:g} A)/F("
                      f"{d['current_low_A']:g} A) = "
                      f"{d['dynamic_range']:.3g}")
    if len(currents) <= MAX_TICK_LABELS:      # else matplotlib's own
        ax.set_xticks(currents, tick_labels(currents))
    ax.set_xlabel("current (A)")
    ax.set_ylabel("force at the largest velocity (N)")
    title = "force at a fixed peak velocity v = 2 pi f X"
    if len(shown) < len(ranges):
        title += f" ({len(shown)} of {len(ranges)} velocities)"
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(True, linewidth=0.3)
    return fig


def write_sweep_figures(directory, rows, cycles):
    """The maps, the loop panels and the force against current, as SVG
    and PNG in ``directory``."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for column, label in MAPS.items():
        paths += save_figure(map_figure(rows, column, label), directory,
                             f"map_{column}")
    paths += save_figure(loop_figure(rows, cycles, 2), directory,
                         "loops_force_velocity")
    paths += save_figure(loop_figure(rows, cycles, 1), directory,
                         "loops_force_displacement")
    paths += save_figure(force_current_figure(rows), directory,
                         "force_current")
    return paths


def point_entity(row):
    """``/points/<current>A/<frequency>Hz/<amplitude>m``."""
    parts = ["points", f"{row['current_A']:g}A", f"{row['frequency_Hz']:g}Hz",
             f"{row['amplitude_m']:g}m"]
    return "/" + "/".join(rr.escape_entity_path_part(p) for p in parts)


#: The loops' views: both axes scaled to [-1, 1], with a margin.
BOUNDS = rrb.VisualBounds2D(x_range=[-1.08, 1.08], y_range=[-1.08, 1.08])


def write_sweep_traces(path, points, results, title):
    """``sweep.rrd``: each point's last cycle, its force against time
    from the cycle's start and its force-velocity and force-displacement
    loops as 2D line strips (``.../F_vs_xdot``, ``.../F_vs_x``), with a
    blueprint of the three; written to a temporary file and renamed."""
    rows = [row for row, _ in results]
    forces = [abs(v) for row in rows for v in (row["peak_force_N"],
                                               row["min_force_N"])]
    scale = 1.0 / max(max(forces), 1e-12)
    blueprint = rrb.Blueprint(rrb.Tabs(
        rrb.Grid(
            rrb.TimeSeriesView(name="force over the last cycle (N)",
                               origin="/points",
                               plot_legend=rrb.PlotLegend(visible=False)),
            rrb.Spatial2DView(name="force against velocity (scaled)",
                              origin="/", contents=[
                                  f"{point_entity(row)}/F_vs_xdot"
                                  for row in rows], visual_bounds=BOUNDS),
            rrb.Spatial2DView(name="force against displacement (scaled)",
                              origin="/", contents=[
                                  f"{point_entity(row)}/F_vs_x"
                                  for row in rows], visual_bounds=BOUNDS),
            name="last cycles", grid_columns=3),
        rrb.TextDocumentView(name="about", origin="/about")),
        collapse_panels=False)
    with atomic_path(path) as tmp:
        rec = rr.RecordingStream("mrdamper")
        try:
            rec.save(tmp, default_blueprint=blueprint)
            rec.log("/about", rr.TextDocument(
                f"# {title}\n\n{len(rows)} points. Each point's last cycle "
                f"at `/points/<current>A/<frequency>Hz/<amplitude>m`: `F` "
                f"(N) against the timeline `cycle_time` (s from the cycle's "
                f"start), and `F_vs_xdot`, `F_vs_x`, the loops with each "
                f"axis scaled to its largest value over the sweep (force by "
                f"{scale:.3g} 1/N).\n", media_type="text/markdown"),
                static=True)
            largest = {k: max(max(np.max(np.abs(c[k])) for _, c in results),
                              1e-12) for k in (1, 2)}
            for row, cycle in results:
                base = point_entity(row)
                rec.send_columns(
                    f"{base}/F", indexes=[rr.TimeColumn(
                        "cycle_time", duration=cycle[0])],
                    columns=rr.Scalars.columns(scalars=cycle[3]))
                for k, leaf in ((2, "F_vs_xdot"), (1, "F_vs_x")):
                    points = np.column_stack([cycle[k] / largest[k],
                                              -cycle[3] * scale])
                    rec.log(f"{base}/{leaf}", rr.LineStrips2D(
                        [points], radii=rr.Radius.ui_points(1.0)),
                        static=True)
            rec.flush()
        finally:
            rec.disconnect()
    return path
