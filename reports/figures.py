"""Chapter 4 figures, drawn like the thesis's so they can be laid beside it."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from mrdamper.files import atomic_path  # noqa: E402
from mrdamper.thesis import FIGURE_CAPTIONS  # noqa: E402

plt.rcParams.update({
    "svg.fonttype": "none",          # text stays text in the SVG
    "svg.hashsalt": "mrdamper",      # stable ids: the same run, the same file
    "figure.figsize": (7.0, 4.5),
    "axes.grid": True,
})

#: Abscissa of each figure: signal name and axis label.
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


def signal(response, name):
    """A named signal of a time response (``t`` for time)."""
    return response.time if name == "t" else response.outputs[name]


def force_figure(number, curves, abscissa):
    """Force against ``abscissa`` for each ``(label, response)`` in ``curves``,
    titled with the thesis's caption of Figure ``number``."""
    fig, ax = plt.subplots()
    for label, response in curves:
        ax.plot(signal(response, abscissa), response.outputs["F"],
                label=label, linewidth=1.2)
    ax.set_xlabel(ABSCISSAE[abscissa])
    ax.set_ylabel("Force (N)")
    ax.set_title(f"Figure {number} {FIGURE_CAPTIONS[number]}", fontsize=10)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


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


def tracking_figure(number, response):
    """Desired and actual force against time (Figs 4.7-4.9)."""
    fig, ax = plt.subplots()
    ax.plot(response.time, response.outputs["Fc"], label="Desired force",
            linewidth=1.2)
    ax.plot(response.time, response.outputs["F"], label="Actual force",
            linewidth=1.2)
    ax.set_xlabel(ABSCISSAE["t"])
    ax.set_ylabel("Force (N)")
    ax.set_title(f"Figure {number} {FIGURE_CAPTIONS[number]}", fontsize=10)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig
