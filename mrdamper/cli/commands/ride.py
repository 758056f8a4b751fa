"""``mrdamper ride``: the damper in a quarter car on a road, under a
semi-active controller, and the ride figures of the run.

The roads: an ISO 8608 class (a random profile, 100 s by default); the
bump, one haversine 50 mm high and 5 m long whose start is 10 m down the
road (:data:`mrdamper.constants.vehicle.BUMP_START_M`), so at the default
20 m/s the wheel meets it at 0.5 s and leaves it at 0.75 s, and the run
lasts 5 s (:data:`mrdamper.constants.vehicle.DURATIONS_S`; ``--duration``
must reach the bump's end, (start + length) / speed); the sweep, 60 s.

The figures are integrated over the run's steps as the solver takes them
(:func:`mrdamper.studies.suspension.ride_statistics`), so they do not
depend on ``--samples-per-second``, which sets the CSV and Rerun rows
only: each RMS is sqrt(integral of the square dt / the window's length),
the window the whole run on the bump and the sweep (from rest) and from
the Wk filter's settling time (3.9 s, at most half the run) on a random
road; the largest travel and the force range are located inside their
steps. ``--json`` also names the backend and the solver that integrated
the run (on the compiled backend the compiled integrator's method and
tolerances, the requested solver beside them).
"""

import contextlib
import json
import sys

from mrdamper.cli.commands.common import (add_params_option,
                                          add_viewer_options, check_output,
                                          check_outputs, check_size,
                                          model_and_params, print_viewers,
                                          run_progress, viewers_of)
from mrdamper.constants.errors import CommandError
from mrdamper.cli.options import POSITIVE, integer, number, rated_current
from mrdamper.constants.thesis import (CURRENT_MAX_A, CURRENT_MIN_A,
                                       RATED_CURRENT_A)

#: ``--road`` choices: the ISO 8608 classes, one bump, a sine sweep.
ROADS = ("A", "B", "C", "D", "E", "F", "G", "H", "bump", "sweep")

#: The metrics ``--json`` writes (SI units), in order.
METRICS = ("body_acceleration_rms", "body_acceleration_wk_rms",
           "suspension_travel_rms", "suspension_travel_max", "tyre_load_rms")


def read_vehicle(path):
    """The ``--vehicle`` file: a JSON object of ms, mu, ks, kt."""
    from mrdamper.studies.suspension import check_vehicle
    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle)
    except FileNotFoundError:
        raise CommandError(f"argument --vehicle: no such file: {path}")
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise CommandError(f"argument --vehicle: cannot read {path}: {err}")
    if not isinstance(data, dict):
        raise CommandError(f"argument --vehicle: {path} must hold a JSON "
                           f"object such as {{\"ms\": 300, \"mu\": 60, "
                           f"\"ks\": 16000, \"kt\": 190000}}")
    return check_vehicle(data, where=f"argument --vehicle: {path}",
                         complete=True)


def road_of(args):
    """The :class:`mrdamper.studies.roads.Road` of ``--road``, ``--speed``,
    ``--seed``, ``--duration``."""
    from mrdamper.studies.roads import Road
    if args.road in ("bump", "sweep"):
        return Road(kind=args.road, speed=args.speed, duration=args.duration)
    return Road(kind="random", road_class=args.road, speed=args.speed,
                seed=args.seed, duration=args.duration)


def gains_of(args, unit="A"):
    """The gains given on the command line (the command limits in the
    damper's command ``unit``)."""
    from mrdamper.constants.units import COMMAND_RANGES
    from mrdamper.constants.validation import check_command
    given = {"c_sky": args.c_sky, "c_ground": args.c_ground,
             "hybrid_weight": args.hybrid_weight, "gain_b": args.gain_b,
             "gain_g": args.gain_g, "i_min": args.i_min, "i_max": args.i_max,
             "force_band": args.force_band}
    gains = {k: v for k, v in given.items() if v is not None}
    floor, ceiling = COMMAND_RANGES[unit]
    for option, key in (("--i-min", "i_min"), ("--i-max", "i_max")):
        if key in gains:
            check_command(f"argument {option}", gains[key], unit)
    low = gains.get("i_min", floor)
    high = gains.get("i_max", ceiling)
    if low > high:
        raise CommandError(f"argument --i-min: {low:g} {unit} is above "
                           f"--i-max {high:g} {unit}")
    return gains


def ride_of(args):
    """The :class:`mrdamper.studies.suspension.Ride` the options describe,
    every
    input checked."""
    from mrdamper.studies.suspension import Ride
    vehicle = read_vehicle(args.vehicle) if args.vehicle else {}
    unit = "A"
    if args.damper == "linear":
        if args.params:
            raise CommandError("argument --params: the linear damper has no "
                               "parameter file; give --damping")
        if args.current is not None:
            raise CommandError("argument --current: the linear damper takes "
                               "no current")
        damper, params = "linear", {}
    else:
        if args.damping is not None:
            raise CommandError("argument --damping: for --damper linear "
                               "only")
        model, params = model_and_params(
            _with_model(args, None if args.damper is None else args.damper))
        damper = model
        if args.params:
            from mrdamper.constants.units import UNKNOWN_COMMAND
            from mrdamper.files.paramfiles import (command_unit,
                                                   refuse_varied_command)
            unit = command_unit(args.params)
            if unit == UNKNOWN_COMMAND:
                # a passive damper: its one command, played as 0
                if args.controller != "passive":
                    refuse_varied_command(
                        args.params, f"the {args.controller} controller")
                if args.current is not None:
                    refuse_varied_command(args.params,
                                          f"--current {args.current:g}")
                unit = "A"
    if args.damper == "linear" and args.controller != "passive":
        raise CommandError(f"argument --controller: {args.controller} needs "
                           f"a damper with a current input; --damper linear "
                           f"takes --controller passive only")
    if args.current is not None and args.controller != "passive":
        raise CommandError(f"argument --current: the {args.controller} "
                           f"controller commands the current; --current is "
                           f"for --controller passive")
    extra = {}
    if args.damping is not None:
        extra["damping"] = args.damping
    from mrdamper.cli.commands.common import switching_of
    switching = switching_of(args)
    if args.force_band is not None and args.controller != "clipped-optimal":
        raise CommandError(f"argument --force-band: for --controller "
                           f"clipped-optimal only, not {args.controller}")
    if switching.active and not (args.controller == "clipped-optimal"
                                 and args.force_band == 0):
        option = "--switch-band" if args.switch_band else "--switch-dwell"
        raise CommandError(f"argument {option}: holds a latched switch, "
                           f"Dyke's step of --controller clipped-optimal "
                           f"--force-band 0; the {args.controller} "
                           f"controller has none")
    return Ride(road_of(args), controller=args.controller, damper=damper,
                damper_params=params, command_unit=unit,
                current=CURRENT_MIN_A if args.current is None
                else args.current,
                vehicle=vehicle, gains=gains_of(args, unit),
                backend=args.backend,
                samples_per_second=args.samples_per_second, name="ride",
                switching=switching, **extra)


class _with_model:
    """``args`` as :func:`model_and_params` reads it, ``--damper`` as the
    model."""

    def __init__(self, args, model):
        self.params, self.model = args.params, model


def run(args):
    import numpy as np
    from mrdamper.files.staging import csv_rows
    from mrdamper.engine.simulation import signal_values
    from mrdamper.studies.suspension import (metrics_of, ride_statistics,
                                             simulate_ride, validity_warnings)

    check_outputs(args)
    check_output("--json", args.json)
    ride = ride_of(args)
    scenario = ride.scenario()
    diagram = ride.diagram()
    columns = ["t"] + [s for s in diagram.output_labels] + (
        ["i"] if "i" in diagram.input_labels else [])
    rows = int(round(scenario.duration * scenario.samples_per_second)) + 1
    check_size(args, rows, len(columns), scenario.duration, "ride")
    if args.params:
        from mrdamper.files.paramfiles import warn_outside_fit
        limits = ride.controller_params()
        warn_outside_fit(args.params, [ride.current] if not limits else
                         [limits["i_min"], limits["i_max"]])
    report = sys.stderr if args.csv == "-" else sys.stdout
    urls = viewers_of(args)
    progress = run_progress("ride", scenario.duration)
    statistics = ride_statistics(ride, diagram)
    stream = None
    with contextlib.ExitStack() as stack:
        write_csv = log_rrd = None
        if args.csv:
            write_csv = stack.enter_context(csv_rows(args.csv, columns))
        if args.rrd or urls:
            from mrdamper.reports.traces.stream import RunStream
            from mrdamper.reports.traces.views import (RIDE_COLOURS,
                                                       ride_views)
            stream = stack.enter_context(RunStream(
                args.rrd, "ride", title=f"mrdamper ride: {ride.label()}",
                views=ride_views, colours=RIDE_COLOURS, urls=urls))
            log_rrd = stream.log
        notes = []
        for chunk in simulate_ride(ride, rows=50_000, diagram=diagram,
                                   statistics=statistics,
                                   progress=progress.at):
            values = {c: chunk.time if c == "t" else signal_values(chunk, c)
                      for c in columns}
            if write_csv:
                write_csv(np.column_stack([values[c] for c in columns]))
            if log_rrd:
                log_rrd(chunk)
            notes = chunk.notes
        metrics = metrics_of(ride, statistics)
        warnings = validity_warnings(ride, statistics)
        if args.json:
            stack.enter_context(_staged_json(args.json, {
                "metrics": {k: metrics[k] for k in METRICS},
                **ride.describe(), "backend": args.backend,
                "solver": {**statistics.solver,
                           "requested": ride.solver.as_dict()},
                "metrics_window_s": [statistics.window_start,
                                     statistics.end],
                "warnings": warnings,
                "force_range_N": [statistics.minimum("F", "run")[0],
                                  statistics.maximum("F", "run")[0]]}))
    for warning in warnings:
        print(f"mrdamper ride: warning: {warning}", file=sys.stderr)
    for note in notes:
        print(f"mrdamper ride: {note}", file=sys.stderr)
    print(f"ride: {ride.label()}, {scenario.duration:g} s", file=report)
    # the solver that ran: with the metrics' integrals carried as states,
    # its step bound (mrdamper.studies.runstatistics) where that binds
    print(f"  solver: {statistics.solver['text']} ({args.backend} backend)",
          file=report)
    units = {"body_acceleration_rms": "m/s^2",
             "body_acceleration_wk_rms": "m/s^2",
             "suspension_travel_rms": "m", "suspension_travel_max": "m",
             "tyre_load_rms": "N"}
    for key in METRICS:
        print(f"  {key:26s} {metrics[key]:.6g} {units[key]}", file=report)
    for option, path in (("--csv", args.csv), ("--json", args.json),
                         ("--rrd", args.rrd)):
        if path and path != "-":
            print(f"wrote {path}", file=report)
    print_viewers(urls, stream and stream.lost, report)
    return 0


@contextlib.contextmanager
def _staged_json(path, data):
    """Write ``data`` to ``path`` atomically when the other outputs are
    complete."""
    from mrdamper.files.staging import write_text
    yield
    write_text(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


def add(sub):
    from mrdamper.constants.vehicle import (BUMP_HEIGHT_M, BUMP_LENGTH_M,
                                            BUMP_START_M, CONTROLLER_GAINS,
                                            CONTROLLERS, DAMPER_KINDS,
                                            DURATIONS_S, INNER_LOOP_GAINS,
                                            PASSIVE_DAMPING_N_S_PER_M,
                                            QUARTER_CAR, SPEED_M_PER_S)
    bump = (f"one haversine bump {BUMP_HEIGHT_M * 1e3:g} mm high and "
            f"{BUMP_LENGTH_M:g} m long starting {BUMP_START_M:g} m down the "
            f"road (at {SPEED_M_PER_S:g} m/s from "
            f"{BUMP_START_M / SPEED_M_PER_S:g} s to "
            f"{(BUMP_START_M + BUMP_LENGTH_M) / SPEED_M_PER_S:g} s)")
    ride = sub.add_parser(
        "ride", help="the damper in a quarter car on a road",
        description="Simulate the damper in a quarter-car suspension on an "
                    "ISO 8608 road, a bump or a sine sweep, passive or under "
                    "a semi-active controller (through the Eq 3.1 "
                    "force-tracking loop for skyhook, groundhook and "
                    "hybrid), and print the ride figures. The bump is "
                    f"{bump}; its run lasts {DURATIONS_S['bump']:g} s "
                    "unless --duration says otherwise (at least until the "
                    "bump's end). The figures are integrated over the "
                    "solver's steps, whatever --samples-per-second: each "
                    "RMS over the whole run on a bump or sweep, after the "
                    "Wk filter's 3.9 s of settling (at most half the run) "
                    "on a random road; the largest travel located inside "
                    "its step.",
        epilog="examples:\n"
               "  mrdamper ride --controller skyhook --json ride.json\n"
               "  mrdamper ride --controller passive --current 5 --road bump "
               "--csv bump.csv\n"
               "  mrdamper ride --damper linear --damping 1500 --road D "
               "--speed 25 --rrd ride.rrd")
    ride.add_argument("--controller", choices=CONTROLLERS, default="passive",
                      help="the semi-active law")
    ride.add_argument("--damper", choices=DAMPER_KINDS, default=None,
                      help="bw Bouc-Wen (Fig 3.11), mbw modified (Fig 3.19), "
                           "linear viscous (default: the --params file's "
                           "model, else bw)")
    add_params_option(ride, model_option="--damper")
    ride.add_argument("--current", type=rated_current(RATED_CURRENT_A),
                      default=None, metavar="A",
                      help="the passive MR damper's constant current, A "
                           "(default 0); in V, 0-2.25, for a damper whose "
                           "--params take a driver voltage (\"command\": "
                           "\"V\", as fitted to a measured record, or "
                           "spencer1997)")
    ride.add_argument("--damping", type=POSITIVE, default=None,
                      metavar="N_S_PER_M",
                      help=f"the linear damper's c, N s/m (default "
                           f"{PASSIVE_DAMPING_N_S_PER_M:g})")
    ride.add_argument("--road", choices=ROADS, default="C",
                      help=f"ISO 8608 class A-H (random profile), {bump}, "
                           f"or a sine sweep of the road")
    ride.add_argument("--speed", type=POSITIVE, default=SPEED_M_PER_S,
                      metavar="M_PER_S", help="the vehicle's speed, m/s")
    ride.add_argument("--duration", type=POSITIVE, default=None,
                      metavar="S",
                      help="simulated time, s (default: random "
                           f"{DURATIONS_S['random']:g}, bump "
                           f"{DURATIONS_S['bump']:g}, sweep "
                           f"{DURATIONS_S['sweep']:g}); a bump's run must "
                           f"last until the bump's end, ({BUMP_START_M:g} + "
                           f"{BUMP_LENGTH_M:g}) m / --speed")
    ride.add_argument("--seed", type=integer(0, "an integer >= 0"),
                      default=0, help="the random road's seed")
    ride.add_argument("--vehicle", metavar="FILE.json",
                      help="the quarter car as a JSON object of ms, mu (kg), "
                           "ks, kt (N/m), all four (default " + ", ".join(
                               f"{k} {v:g}" for k, v in QUARTER_CAR.items())
                           + ")")
    gains = ride.add_argument_group("controller gains")
    for option, key, unit in (("--c-sky", "c_sky", "N s/m"),
                              ("--c-ground", "c_ground", "N s/m")):
        gains.add_argument(option, type=number(0.0, False, "a number >= 0"),
                           default=None, metavar="N_S_PER_M",
                           help=f"{key} (default {CONTROLLER_GAINS[key]:g} "
                                f"{unit})")
    gains.add_argument("--hybrid-weight", type=number(0.0, False,
                                                      "a number in [0, 1]",
                                                      1.0),
                       default=None, metavar="W",
                       help=f"hybrid's skyhook share w (default "
                            f"{CONTROLLER_GAINS['hybrid_weight']:g})")
    gains.add_argument("--gain-b", type=number(), default=None, metavar="B",
                       help=f"Eq 3.1's B, A/N (default "
                            f"{INNER_LOOP_GAINS['gain_b']:g}; for a damper "
                            f"commanded in V, V/N, by default scaled by "
                            f"2.25 V / 5 A)")
    gains.add_argument("--gain-g", type=number(), default=None, metavar="G",
                       help=f"Eq 3.1's G (default "
                            f"{INNER_LOOP_GAINS['gain_g']:g})")
    for option, default in (("--i-min", CURRENT_MIN_A),
                            ("--i-max", CURRENT_MAX_A)):
        gains.add_argument(option, type=rated_current(RATED_CURRENT_A),
                           default=None, metavar="A",
                           help=f"the lowest/highest current a controller "
                                f"commands (default {default:g} A, or the "
                                f"driver's 0-2.25 V range for a damper "
                                f"commanded in V)")
    gains.add_argument("--force-band", type=number(0.0, False,
                                                   "a number >= 0"),
                       default=None, metavar="N",
                       help="clipped-optimal's band of force error over "
                            "which its step from Imin to Imax is spread "
                            "(default 10 N); 0 is Dyke's step itself, a "
                            "latched switch that slides (chattering, which "
                            "stops the run) unless --switch-band or "
                            "--switch-dwell holds it")
    from mrdamper.cli.commands.common import add_switching_options
    add_switching_options(ride, "clipped-optimal's step (--force-band 0; "
                                "its signal (Fc - F) F, in N^2)")
    ride.add_argument("--samples-per-second", type=POSITIVE, default=None,
                      metavar="N",
                      help="output rate of the CSV and Rerun traces "
                           "(default: 20 per period of the road's fastest "
                           "component, at least 1000); the figures do not "
                           "depend on it")
    ride.add_argument("--csv", metavar="FILE",
                      help="write t and every signal of the run, '-' for "
                           "standard output")
    ride.add_argument("--json", metavar="FILE",
                      help="write the metrics, vehicle, damper, controller, "
                           "road, and the backend and solver that ran")
    ride.add_argument("--rrd", metavar="FILE",
                      help="write the run's traces to this Rerun file")
    add_viewer_options(ride)
    ride.add_argument("--max-output-mb", type=POSITIVE, default=1024.0,
                      metavar="MB",
                      help="refuse a run whose CSV or Rerun file would be "
                           "larger than this")
    from mrdamper.cli.commands.common import add_backend_option
    add_backend_option(ride)
    ride.set_defaults(func=run, mat=None, sdi_csv=None)
