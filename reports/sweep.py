"""What ``mrdamper sweep`` draws: the characterisation maps (peak force and
equivalent damping against current and frequency, one panel per
amplitude), the force-velocity and force-displacement loop families of
the last cycle, and ``sweep.rrd``, each point's last cycle in Rerun."""

from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from mrdamper.files.staging import atomic_path
from reports.figures import plt, save_figure

#: The maps drawn: column -> its label.
MAPS = {"peak_force_N": "peak force (N)",
        "equivalent_damping_N_s_per_m": "equivalent damping (N s/m)"}


def _axes(rows, column):
    """The sorted distinct values of a column."""
    return sorted({row[column] for row in rows})


def _short(value):
    """A cell's value in at most four characters: 460, 8.6k, 17k."""
    size = abs(value)
    if size >= 9999.5:
        return f"{value / 1000:.0f}k"
    if size >= 999.5:
        return f"{value / 1000:.1f}k"
    return f"{value:.3g}"


def map_figure(rows, column, label):
    """``column`` over current (x) and frequency (y), one panel per
    amplitude; each cell a point, coloured by its value."""
    amplitudes = _axes(rows, "amplitude_m")
    currents, frequencies = _axes(rows, "current_A"), _axes(rows,
                                                           "frequency_Hz")
    fig, axes = plt.subplots(1, len(amplitudes), squeeze=False,
                             figsize=(min(4.2 * len(amplitudes), 12), 3.6),
                             layout="constrained")
    values = [row[column] for row in rows]
    low, high = min(values), max(values)
    for ax, amplitude in zip(axes[0], amplitudes):
        table = np.full((len(frequencies), len(currents)), np.nan)
        for row in rows:
            if row["amplitude_m"] == amplitude:
                table[frequencies.index(row["frequency_Hz"]),
                      currents.index(row["current_A"])] = row[column]
        mesh = ax.pcolormesh(np.arange(len(currents) + 1) - 0.5,
                             np.arange(len(frequencies) + 1) - 0.5, table,
                             vmin=low, vmax=high, cmap="viridis")
        ax.grid(False)
        if table.size <= 120:               # the values, where they fit
            for (k, j), value in np.ndenumerate(table):
                if np.isfinite(value):
                    ax.text(j, k, _short(value), ha="center",
                            va="center", fontsize=6.5, color="white" if
                            value < (low + high) / 2 else "black")
        ax.set_xticks(range(len(currents)), [f"{c:g}" for c in currents])
        ax.set_yticks(range(len(frequencies)), [f"{f:g}" for f in
                                                frequencies])
        ax.set_xlabel("current (A)")
        ax.set_ylabel("frequency (Hz)")
        ax.set_title(f"X = {amplitude:g} m")
    fig.colorbar(mesh, ax=axes[0].tolist(), label=label)
    return fig


def loop_figure(rows, cycles, abscissa):
    """The last cycle's force against velocity (``abscissa`` 2) or
    displacement (1) of every point, coloured by current."""
    currents = _axes(rows, "current_A")
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(currents)))
    fig, ax = plt.subplots(figsize=(6.4, 4.0), layout="constrained")
    shown = set()
    for row, cycle in zip(rows, cycles):
        k = currents.index(row["current_A"])
        ax.plot(cycle[abscissa], cycle[3], color=colours[k], linewidth=0.8,
                label=None if k in shown else f"{row['current_A']:g} A")
        shown.add(k)
    ax.set_xlabel("velocity (m/s)" if abscissa == 2 else "displacement (m)")
    ax.set_ylabel("force (N)")
    ax.legend(title="current", loc="center left", bbox_to_anchor=(1.0, 0.5),
              fontsize=8)
    ax.grid(True, linewidth=0.3)
    return fig


def write_sweep_figures(directory, rows, cycles):
    """The maps and loop families, as SVG and PNG in ``directory``."""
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
