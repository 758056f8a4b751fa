"""Figures of many variants stay readable: the quarter car's eleven
variants drawn as small multiples of at most six curves a panel, each
variant its own colour and line style, the same colour in the Rerun
traces; checked on the drawn matplotlib artists of a synthetic study."""

from types import SimpleNamespace

import matplotlib.colors as mcolors
import numpy as np
import pytest

from mrdamper.studies.ridestudy import VARIANTS, run_name
from mrdamper.constants.vehicle import QUARTER_CAR
from mrdamper.reports.figures import (BUMP_PANELS, CLOSED_FORM_GID,
                                      quarter_car_bump_figure,
                                      quarter_car_transmissibility_figure)
from mrdamper.reports.styles import CURVES_PER_PANEL, panels_of


def synthetic_study():
    """Every variant on the bump and the sweep, with made-up traces (each
    variant's own), as the study's results entry and responses hold them."""
    t = np.linspace(0.0, 1.0, 50)
    f = np.geomspace(0.5, 20.0, 40)
    entry = {"runs": [], "roads": {
        "bump": {"height_m": 0.05, "speed_m_per_s": 10.0},
        "sweep": {"f_start_Hz": 0.5, "f_stop_Hz": 20.0,
                  "amplitude_m": 0.005, "duration_s": 60.0}},
        "linear_damping_N_s_per_m": 1500.0, "vehicle": dict(QUARTER_CAR)}
    responses = {}
    for k, label in enumerate(VARIANTS):
        for road in ("bump", "sweep"):
            run = {"road": road, "variant": label,
                   "name": run_name(road, label)}
            if road == "sweep":
                run["transmissibility"] = {"f_Hz": list(f),
                                           "magnitude": list(1 + k + 0 * f)}
            entry["runs"].append(run)
        responses[run_name("bump", label)] = SimpleNamespace(
            time=t, output_labels=[s for s, _, _ in BUMP_PANELS],
            outputs={s: np.sin(t * (k + 1)) for s, _, _ in BUMP_PANELS},
            input_labels=[], inputs={})
    return entry, responses


def variant_lines(ax):
    return [line for line in ax.get_lines()
            if line.get_label() in VARIANTS]


@pytest.mark.parametrize("build", [quarter_car_bump_figure,
                                   quarter_car_transmissibility_figure])
def test_at_most_six_variants_a_panel_each_its_own_style(build):
    import matplotlib.pyplot as plt
    entry, responses = synthetic_study()
    fig = build(entry, responses)
    try:
        styles, drawn = {}, set()
        for ax in fig.axes:
            lines = variant_lines(ax)
            assert len(lines) <= CURVES_PER_PANEL, (
                ax.get_title(), [l.get_label() for l in lines])
            for line in lines:
                styles.setdefault(line.get_label(), set()).add(
                    (mcolors.to_hex(line.get_color()), line.get_linestyle()))
                drawn.add(line.get_label())
        assert drawn == set(VARIANTS)
        # one style per variant wherever it is drawn, and no colour shared
        assert all(len(s) == 1 for s in styles.values()), styles
        colours = [next(iter(s))[0] for s in styles.values()]
        assert len(set(colours)) == len(colours), colours
        if build is quarter_car_transmissibility_figure:
            # every panel keeps the closed form to read the curves against
            assert all(any(l.get_gid() == CLOSED_FORM_GID
                           for l in ax.get_lines()) for ax in fig.axes)
    finally:
        plt.close(fig)


def test_panels_split_groups_in_equal_chunks():
    labels = [f"v{k}" for k in range(13)]
    groups = {l: "a" if k < 8 else "b" for k, l in enumerate(labels)}
    panels = panels_of(labels, groups)
    assert [(g, len(m)) for g, m in panels] == [("a", 4), ("a", 4),
                                                 ("b", 5)]
    assert [l for _, m in panels for l in m] == labels


def test_the_viewer_colours_the_variants_as_the_figures_do():
    from mrdamper.reports.styles import mpl_colour, variant_style
    from mrdamper.reports.traces.views import quarter_car_views
    entry, responses = synthetic_study()
    bump = {name: r for name, r in responses.items()}
    runs, _ = quarter_car_views(bump)
    fig = quarter_car_bump_figure(entry, responses)
    import matplotlib.pyplot as plt
    try:
        drawn = {l.get_label(): mcolors.to_hex(l.get_color())
                 for ax in fig.axes for l in variant_lines(ax)}
    finally:
        plt.close(fig)
    for run in runs:
        label = run.label.split(": ", 1)[1]
        assert mcolors.to_hex(mpl_colour(run.colour)) == drawn[label], label
