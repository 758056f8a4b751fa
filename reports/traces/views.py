"""The views of the runs a recording holds (:class:`mrdamper.reports.
traces.layout.View`): a few runs' (``simulate``, ``track``), a ride's,
any response's, the thesis's Chapter 4 figures, and the quarter-car
study's tab."""

from mrdamper.reports.styles import PALETTE, variant_style
from mrdamper.reports.traces.layout import DESIRED_COLOUR, Run, View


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
