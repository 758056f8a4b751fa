"""The report's quarter-car study: every controller against the passive
damper at 0 A and 5 A and a linear damper, on ISO 8608 road C at 20 m/s
and on the bump (metrics), and on the sine sweep (transmissibility); and
the measured damper (:data:`MEASURED`, a damper of a car's size) passive
at both ends of its driver's range and under skyhook.

The damper is the thesis's Bouc-Wen model with Table 3.1's column
(:data:`mrdamper.constants.thesis.BOUC_WEN`): a small damper for a car. On its
saturated branch it gives alpha(I) z_max + c0(I) v, 123 N at 0 A and
846 N at 5 A at 0.5 m/s (:func:`damper_force_range`), where a passenger
car's damper gives about 1000 N s/m x 0.5 m/s = 500 N and more in bump
and rebound; at 0 A it is much softer than the linear car damper it is
compared with.

Each run is one task for a worker process (:func:`study_run`), which
sends back its metrics and a copy of its traces thinned to
:data:`TRACE_RATE` (the figures and the Rerun tab need no more), so that
the study's memory does not grow with its 24 runs.

Durations: the random road runs for the study's ``duration`` (``mrdamper
reproduce --ride-duration``, 100 s by default), the bump for its 5 s, the
sweep for :func:`sweep_duration` (its 60 s unless the study is short).
"""

import threading
import time
from concurrent.futures import Future

import numpy as np

from mrdamper.constants.units import COMMAND_RANGES
from mrdamper.constants.vehicle import (DURATIONS_S, PASSIVE_DAMPING_N_S_PER_M,
                                        SPEED_M_PER_S)

#: The linear damper's label.
LINEAR = f"linear {PASSIVE_DAMPING_N_S_PER_M:g} N s/m"

#: The damper kind of :data:`VARIANTS` that stands for the measured
#: damper, whose parameters the study is given (:func:`study_rides`).
MEASURED = "measured"

_LOW_V, _HIGH_V = COMMAND_RANGES["V"]

#: The runs, by a short label: (controller, damper, passive command, in A
#: for Table 3.1's dampers, in V, the driver's voltage, for the measured
#: one).
VARIANTS = {
    "passive 0 A": ("passive", "bw", 0.0),
    "passive 5 A": ("passive", "bw", 5.0),
    LINEAR: ("passive", "linear", 0.0),
    "skyhook": ("skyhook", "bw", 0.0),
    "skyhook on-off": ("skyhook-on-off", "bw", 0.0),
    "groundhook": ("groundhook", "bw", 0.0),
    "hybrid": ("hybrid", "bw", 0.0),
    "clipped-optimal": ("clipped-optimal", "bw", 0.0),
    f"measured passive {_LOW_V:g} V": ("passive", MEASURED, _LOW_V),
    f"measured passive {_HIGH_V:g} V": ("passive", MEASURED, _HIGH_V),
    "measured skyhook": ("skyhook", MEASURED, _LOW_V),
}

#: The variants whose body acceleration on road C the report draws.
ROAD_FIGURE_VARIANTS = ("passive 0 A", "passive 5 A", LINEAR, "skyhook",
                        "clipped-optimal")

#: The roads, by key: the random road's class (its duration set by the
#: study), the bump and the sweep with their defaults.
ROADS = ("C", "bump", "sweep")

#: Samples per second of the traces kept for figures and Rerun.
TRACE_RATE = 200.0

#: The signals kept.
TRACE_SIGNALS = ("zr", "zs", "zu", "x", "xdot", "zs_ddot", "tyre_load", "F",
                 "Fc", "i", "u")

#: The transmissibility is reported at this many log-spaced frequencies.
TRANSMISSIBILITY_POINTS = 120


#: The shortest sweep of a short study (s).
SHORTEST_SWEEP_S = 10.0


def sweep_duration(duration):
    """The sweep's duration (s) in a study whose random road runs for
    ``duration`` s: min(60, max(10, duration)), the sweep's own 60 s
    (:data:`mrdamper.constants.vehicle.DURATIONS_S`) for the default 100 s
    study, and
    no longer than the random road in a short one (a test's), down to
    10 s. The linear car's H1 transmissibility from a sweep from rest does
    not depend on the sweep's rate (it is the ratio of the record's Fourier
    transforms); the MR damper's, a nonlinear damper's, does: only the 60 s
    sweep is the report's."""
    return min(DURATIONS_S["sweep"], max(SHORTEST_SWEEP_S, float(duration)))


def road_for(key, duration):
    """The road of the study named ``key``; ``duration`` (s) is the random
    road's (and sets the sweep's, :func:`sweep_duration`)."""
    from mrdamper.studies.roads import Road
    if key == "bump":
        return Road(kind=key, speed=SPEED_M_PER_S)
    if key == "sweep":
        return Road(kind=key, speed=SPEED_M_PER_S,
                    duration=sweep_duration(duration))
    return Road(kind="random", road_class=key, speed=SPEED_M_PER_S, seed=0,
                duration=duration)


def run_name(key, label):
    """The name of the run of variant ``label`` on road ``key``, the
    start of its entity paths in the traces:
    ``quarter_car/<road>/<variant>``, the variant's words joined by ``_``
    and a ``/`` in it written ``_per_`` (``quarter_car/C/passive_0_A``,
    ``quarter_car/bump/linear_1000_N_s_per_m``)."""
    return f"quarter_car/{key}/" + "_".join(
        label.replace("/", " per ").split())


def study_rides(duration, backend=None, measured=None):
    """The runs of the study: (road key, variant label, Ride), on
    ``backend`` (:class:`mrdamper.engine.simulation.Scenario`): those of
    Table 3.1's dampers and the linear one, or with ``measured`` (the
    measured damper: ``model``, ``params``, ``command_unit``, as
    :class:`mrdamper.studies.measured.CarDamper`) those of the measured
    damper."""
    from mrdamper.studies.suspension import Ride
    rides = []
    for key in ROADS:
        road = road_for(key, duration)
        for label, (controller, damper, current) in VARIANTS.items():
            if (damper == MEASURED) != (measured is not None):
                continue
            which = {"damper": damper} if damper != MEASURED else {
                "damper": measured.model,
                "damper_params": dict(measured.params),
                "command_unit": measured.command_unit}
            rides.append((key, label, Ride(
                road, controller=controller, current=current,
                backend=backend, name=run_name(key, label), **which)))
    return rides


def measured_entry(measured):
    """What the report says of the measured damper in the car: its model,
    where its parameters come from, its command and the preload the car
    runs without (:meth:`mrdamper.studies.suspension.Ride.preload`)."""
    from mrdamper.studies.suspension import Ride
    ride = Ride(road_for("bump", DURATIONS_S["bump"]), damper=measured.model,
                damper_params=dict(measured.params),
                command_unit=measured.command_unit)
    return {"model": measured.model, "source": measured.source,
            "command_unit": measured.command_unit,
            "command_range": list(ride.command_range()),
            "params": dict(measured.params),
            "preload_N": ride.preload()}


#: The stroke rates (m/s) at which the report sets the damper's force
#: range beside the linear car damper's.
FORCE_RANGE_VELOCITIES = (0.1, 0.5, 1.0)


def damper_force_range(velocities=FORCE_RANGE_VELOCITIES):
    """The Bouc-Wen damper's force on its saturated branch at 0 A and 5 A
    (N), alpha(I) z_max + c0(I) v (Eqs 2.1-2.3), at each of
    ``velocities`` (m/s), with Table 3.1's column."""
    from mrdamper.blocks.dynamics import saturated_peak
    from mrdamper.constants.thesis import (BOUC_WEN, CURRENT_MAX_A,
                                           CURRENT_MIN_A)
    return {f"{v:g} m/s": {
        f"{i:g} A": float(saturated_peak(BOUC_WEN, i, v))
        for i in (CURRENT_MIN_A, CURRENT_MAX_A)} for v in velocities}


def damper_entry():
    """What the report says of the study's damper: the model and its
    parameters, its force range on the saturated branch
    (:func:`damper_force_range`) beside the linear car damper's c v, and
    its two parts at 0 A and 5 A, the yield force alpha(I) z_max (N) and
    the viscous c0(I) (N s/m)."""
    from mrdamper.blocks.dynamics import hysteresis_bound
    from mrdamper.constants.thesis import (BOUC_WEN, CURRENT_MAX_A,
                                           CURRENT_MIN_A)
    p = BOUC_WEN
    currents = (CURRENT_MIN_A, CURRENT_MAX_A)
    return {
        "model": "bw", "params": "Table 3.1, Bouc-Wen column",
        "saturated_force_N": damper_force_range(),
        "linear_force_N": {f"{v:g} m/s": PASSIVE_DAMPING_N_S_PER_M * v
                           for v in FORCE_RANGE_VELOCITIES},
        "yield_force_N": {f"{i:g} A": float(
            (p["alpha_a"] + p["alpha_b"] * i) * hysteresis_bound(p))
            for i in currents},
        "viscous_N_s_per_m": {f"{i:g} A": float(p["c0a"] + p["c0b"] * i)
                              for i in currents},
    }


def metrics_discard(road):
    """The start (s) the ride metrics leave out on ``road``, as
    :func:`mrdamper.studies.suspension.metrics_discard` takes it: the Wk
    filter's settling time on a random road (at most half the run), none
    from rest."""
    from mrdamper.studies.ridemetrics import WK_SETTLING_S
    if road.kind != "random":
        return 0.0
    return min(WK_SETTLING_S, 0.5 * road.duration)


def thinned(response, rate=TRACE_RATE):
    """``response``'s :data:`TRACE_SIGNALS` at ``rate`` samples per second
    (every k-th output time), as a ``control.TimeResponseData``."""
    import control as ct
    from mrdamper.engine.simulation import signal_values
    t = response.time
    step = max(1, int(round(1.0 / (rate * (t[1] - t[0])))))
    names = [s for s in TRACE_SIGNALS
             if signal_values(response, s) is not None]
    values = np.array([signal_values(response, s)[::step] for s in names])
    return ct.TimeResponseData(t[::step], values, output_labels=names,
                               sysname=response.sysname, issiso=False)


def study_run(ride):
    """One run of the study, in a worker: its entry of the results (with
    the crossings its integration located), its thinned traces and the
    seconds it took."""
    from mrdamper.studies.ridemetrics import transmissibility
    from mrdamper.engine.simulation import discontinuities, signal_values
    from mrdamper.studies.suspension import (metrics_of, ride_statistics,
                                             run_ride, validity_warnings)
    started = time.perf_counter()
    diagram = ride.diagram()
    statistics = ride_statistics(ride, diagram)
    response = run_ride(ride, diagram=diagram, statistics=statistics)
    current = signal_values(response, "i")     # None: the linear damper
    if "i" in statistics.signals:              # the controller's current
        current = statistics.mean("i", "run")
    elif current is not None:                  # the passive damper's input
        current = float(np.mean(current))
    entry = {"metrics": metrics_of(ride, statistics),
             "force_peak_N": statistics.peak("F", "run"),
             "suspension_travel_end_m": float(
                 signal_values(response, "x")[-1]),
             "command_mean": current,
             "located_crossings": [
                 c.describe() for c in
                 discontinuities(diagram, ride.scenario()).crossings],
             "warnings": validity_warnings(ride, statistics)}
    if ride.road.kind == "sweep":
        f, magnitude = transmissibility(
            response.time, signal_values(response, "zr"),
            signal_values(response, "zs"), band=(ride.road.f_start,
                                                 ride.road.f_stop),
            segments=1)
        grid = np.geomspace(ride.road.f_start * 1.2, ride.road.f_stop / 1.2,
                            TRANSMISSIBILITY_POINTS)
        entry["transmissibility"] = {
            "f_Hz": grid.tolist(),
            "magnitude": np.interp(grid, f, magnitude).tolist()}
    return entry, thinned(response), time.perf_counter() - started


def prepare_study(executor, duration=DURATIONS_S["random"], backend=None):
    """Submit to ``executor`` the preparation of every distinct diagram of
    the study (:func:`mrdamper.studies.suspension.prepare_ride`: two
    currents of one passive damper share one), so that its runs, submitted
    after, find their compiled code; returns the futures."""
    from mrdamper.studies.suspension import prepare_ride
    distinct = {}
    for key, _, ride in study_rides(duration, backend):
        distinct.setdefault((key, ride.controller, ride.damper), ride)
    return [executor.submit(prepare_ride, ride) for ride in distinct.values()]


def quarter_car_study(executor, duration=DURATIONS_S["random"],
                      finished=None, backend=None, measured=None):
    """Start the runs of Table 3.1's dampers and the linear one on
    ``executor`` (on ``backend``, see
    :class:`mrdamper.engine.simulation.Scenario`), and the measured
    damper's runs as soon as ``measured()`` gives the damper (it may wait
    for its fit: a thread waits for it, so that those runs join the queue
    when the fit ends rather than when the caller collects;
    :func:`study_rides`); returns a function that waits for every run and
    gives (the results' ``quarter_car`` entry, the thinned responses by
    run name). Without ``measured`` the study has no measured damper.

    ``finished(name, seconds)``, if given, is called as each run ends (in
    the executor's thread), for progress lines."""
    rides = study_rides(duration, backend)
    futures = []

    def start(some):
        for _, _, ride in some:
            future = executor.submit(study_run, ride)
            futures.append(future)
            if finished is not None:
                future.add_done_callback(
                    lambda f, name=ride.name: report(f, name))

    def report(future, name):
        if not future.cancelled() and future.exception() is None:
            finished(name, future.result()[2])
    start(rides)
    waiting = Future()

    def start_measured():
        try:
            damper = measured()
            if damper is not None:
                more = study_rides(duration, backend, damper)
                start(more)
                rides.extend(more)
        except BaseException as err:     # given to collect(), raised there
            waiting.set_exception(err)
        else:
            waiting.set_result(damper)
    if measured is None:
        waiting.set_result(None)
    else:
        threading.Thread(target=start_measured, name="measured-rides",
                         daemon=True).start()

    def collect():
        from mrdamper.constants.vehicle import QUARTER_CAR
        damper = waiting.result()
        order = {(key, label): k for k, (key, label) in enumerate(
            (key, label) for key in ROADS for label in VARIANTS)}
        from mrdamper.engine.restarts import SimulationError
        runs, responses, failed = [], {}, []
        for (key, label, ride), future in sorted(
                zip(rides, futures), key=lambda p: order[p[0][:2]]):
            try:
                entry, response, _ = future.result()
            except SimulationError as err:
                # a run the model cannot finish (a sliding mode of Eq 3.1
                # with the measured damper's published set) is reported
                # with its reason, and the study goes on without it
                failed.append({"road": key, "variant": label,
                               "name": ride.name, "error": str(err)})
                continue
            responses[ride.name] = response
            runs.append({"road": key, "variant": label,
                         "controller": ride.controller,
                         "damper": ride.damper,
                         "command_unit": ride.command_unit,
                         "name": ride.name, **entry})
        on_c = {run["variant"] for run in runs if run["road"] == "C"}
        first = rides[0][2]
        return {
            "damper": damper_entry(),
            "measured_damper": None if damper is None
            else measured_entry(damper),
            "vehicle": dict(QUARTER_CAR),
            "linear_damping_N_s_per_m": PASSIVE_DAMPING_N_S_PER_M,
            "controller_params": {label: ride.controller_params() for
                                  key, label, ride in rides
                                  if key == "C" and label in on_c},
            "failed_runs": failed,
            "roads": {key: road_for(key, duration).describe()
                      for key in ROADS},
            "solver": first.solver.as_dict(),
            "samples_per_second": {key: ride.samples_per_second for
                                   key, label, ride in rides
                                   if label == "passive 0 A"},
            "trace_samples_per_second": TRACE_RATE,
            "metrics_discard_s": {key: metrics_discard(road_for(key, duration))
                                  for key in ROADS},
            "runs": runs,
        }, responses
    return collect
