"""The ``mrdamper`` command line.

Bad input exits with status 2 and one line on stderr naming the option;
no output file is written then. Every such failure is an
:class:`mrdamper.errors.InputError`, caught in :func:`main` alone.
"""

import sys
from dataclasses import replace

import numpy as np

from mrdamper.commands import bench, identify, reproduce
from mrdamper.errors import CommandError, InputError
from mrdamper.files import atomic_path
from mrdamper.options import (COUNT, FINITE, NON_NEGATIVE, POSITIVE, SEED,
                              Parser)
from mrdamper.paramfiles import read_params
from mrdamper.runs import MODELS, run
from mrdamper.simulation import Scenario, SimulationError
from mrdamper.validation import ParameterError
from mrdamper.thesis import (CURRENT_MAX_A, CURRENT_MIN_A,
                             DESIRED_FORCE_AMPLITUDE_N, DURATION_S,
                             EXCITATION, TRACKING)


#: CSV columns of ``simulate``, by model.
SIMULATE_COLUMNS = {"bw": ["t", "x", "xdot", "u", "z", "F"],
                    "mbw": ["t", "x", "xdot", "u", "z", "y", "F"]}


def write_csv(path, response, columns):
    """The named signals of ``response`` as CSV, one row per output time."""
    data = np.column_stack([response.time if c == "t" else response.outputs[c]
                            for c in columns])
    with atomic_path(path) as tmp:
        np.savetxt(tmp, data, delimiter=",", header=",".join(columns),
                   comments="", fmt="%.10g")


def _params_option(args):
    """The model and parameters of ``--params`` (a file as ``identify``
    writes it): (model, params); a bad file raises
    :class:`mrdamper.paramfiles.ParamsFileError`."""
    if not args.params:
        return args.model or "bw", {}
    return read_params(args.params, args.model)


def cmd_simulate(args):
    args.model, params = _params_option(args)
    scenario = Scenario("simulate", model=args.model,
                        inputs={"i": args.current}, duration=args.duration,
                        params={**params, "X": args.amplitude,
                                "omega": args.omega})
    response = run(scenario)
    force = response.outputs["F"]
    print(f"{args.model}: {len(response.time)} samples over {args.duration:g} s,"
          f" peak force {force.max():.2f} N, min {force.min():.2f} N")
    if args.csv:
        write_csv(args.csv, response, SIMULATE_COLUMNS[args.model])
        print(f"wrote {args.csv}")
    if args.rrd:
        from reports.traces import write_run_traces
        write_run_traces(args.rrd, [(scenario, response)],
                         title=f"mrdamper simulate --model {args.model}")
        print(f"wrote {args.rrd} (open it with: rerun {args.rrd})")
    return 0


#: CSV columns of ``track``.
TRACK_COLUMNS = ["t", "x", "xdot", "Fc", "F", "i", "u", "z"]


def _tracking_options(parser, with_gains):
    """Options shared by ``track`` and ``tune``."""
    parser.add_argument("--waveform", required=True, choices=sorted(TRACKING),
                        help="desired force waveform (Figs 4.7-4.9)")
    if with_gains:
        parser.add_argument("--gain-b", type=FINITE, default=None,
                            help="proportional gain B, A/N (default: "
                                 "Section 4.3's for the waveform)")
        parser.add_argument("--gain-g", type=FINITE, default=None,
                            help="feedback gain G (default: Section 4.3's)")
    parser.add_argument("--amplitude", type=POSITIVE,
                        default=DESIRED_FORCE_AMPLITUDE_N,
                        help="desired force amplitude, N (default 950)")
    parser.add_argument("--period", type=POSITIVE, default=None,
                        help="desired force period, s (default: the "
                             "excitation's, 2 pi)")
    parser.add_argument("--model", choices=sorted(MODELS), default="bw",
                        help="damper inside the loop (default bw)")
    parser.add_argument("--duration", type=POSITIVE, default=DURATION_S,
                        help="simulated time, s (default 10)")
    parser.add_argument("--i-min", type=FINITE, default=CURRENT_MIN_A,
                        help="lowest current Imin, A (default 0)")
    parser.add_argument("--i-max", type=FINITE, default=CURRENT_MAX_A,
                        help="highest current Imax, A (default 5)")


#: The options of ``track`` and ``tune`` that set each scenario parameter,
#: so that a parameter out of range is reported as the option.
TRACKING_OPTIONS = {"i_min": "--i-min", "i_max": "--i-max",
                    "duration": "--duration", "Fc_amplitude": "--amplitude",
                    "Fc_period": "--period", "gain_b": "--gain-b",
                    "gain_g": "--gain-g"}


def _tracking_options_used(args):
    """The options ``track`` and ``tune`` pass to the scenario."""
    return {"amplitude": args.amplitude, "model": args.model,
            "duration": args.duration, "i_min": args.i_min,
            "i_max": args.i_max, "period": args.period}


def _tracking_scenario(args, **gains):
    """The scenario of ``track`` or ``tune``, checked before anything runs."""
    from mrdamper.tracking import check_scorable, tracking_scenario
    try:
        scenario = tracking_scenario(
            args.waveform, name=f"track/{args.waveform}",
            **_tracking_options_used(args), **gains)
        check_scorable(scenario)
        return scenario
    except ParameterError as err:
        option = TRACKING_OPTIONS.get(err.name)
        if option is None:
            raise
        raise CommandError(f"argument {option}: {err}") from None


def _print_score(label, gain_b, gain_g, score):
    print(f"{label:>14s}: B = {gain_b:<12.6g} G = {gain_g:<10.6g} RMS error "
          f"{score.rms_error_N:8.1f} N ({100 * score.relative_rms_error:5.1f}"
          f" % of desired RMS), peaks desired {score.desired_peak_N:.1f} N, "
          f"actual {score.actual_peak_N:.1f} N")


def cmd_track(args):
    from mrdamper.tracking import tracking_score
    _, params = _params_option(args)
    scenario = _tracking_scenario(args, gain_b=args.gain_b,
                                  gain_g=args.gain_g)
    scenario = replace(scenario, params={**params, **scenario.params})
    response = run(scenario)
    score = tracking_score(response, scenario)
    p = scenario.params
    _print_score(args.waveform, p["gain_b"], p["gain_g"], score)
    print(f"score window: t >= {score.window_start_s:.3f} s; at Imax "
          f"{100 * score.time_at_imax:.1f} % of it")
    if args.csv:
        write_csv(args.csv, response, TRACK_COLUMNS)
        print(f"wrote {args.csv}")
    return 0


def cmd_tune(args):
    from mrdamper.tracking import best_trial, tune
    base = _tracking_scenario(args)
    options = _tracking_options_used(args)
    tuned = tune(args.waveform, seed=args.seed,
                 global_points=args.global_points,
                 local_evaluations=args.local_evaluations,
                 progress=lambda line: print(line, file=sys.stderr, flush=True),
                 **options)
    (no, b, g, score), _ = best_trial(args.waveform, **options)
    print(f"score window: t >= {tuned['score'].window_start_s:.3f} s "
          f"({base.name})")
    _print_score("tuned", tuned["gain_b"], tuned["gain_g"], tuned["score"])
    _print_score(f"best trial {no}", b, g, score)
    return 0


def add_track(sub):
    track = sub.add_parser("track", help="force tracking (Eq 3.1, Fig 3.21)")
    _tracking_options(track, with_gains=True)
    track.add_argument("--csv", help="write t,x,xdot,Fc,F,i,u,z to this file")
    track.add_argument("--params", help="the damper's parameters from this "
                                        "JSON file (as identify writes it; "
                                        "its model must be --model's)")
    track.set_defaults(func=cmd_track)


def add_tune(sub):
    tune = sub.add_parser("tune", help="find gains B, G minimising the RMS "
                                       "tracking error")
    _tracking_options(tune, with_gains=False)
    tune.add_argument("--seed", type=SEED, default=0,
                      help="seed of the global stage (default 0)")
    tune.add_argument("--global-points", type=COUNT, default=16,
                      help="runs in the seeded global stage (default 16)")
    tune.add_argument("--local-evaluations", type=COUNT, default=24,
                      help="runs at most in the local stage (default 24)")
    tune.set_defaults(func=cmd_tune)


def add_simulate(sub):
    sim = sub.add_parser("simulate", help="simulate one damper model")
    sim.add_argument("--model", choices=sorted(MODELS), default=None,
                     help="bw: Bouc-Wen (Fig 3.11); mbw: modified (Fig 3.19)"
                          " (default bw, or the --params file's model)")
    sim.add_argument("--current", type=NON_NEGATIVE, default=0.0,
                     help="constant commanded current, A (default 0)")
    sim.add_argument("--amplitude", type=NON_NEGATIVE,
                     default=EXCITATION["X"],
                     help="excitation amplitude X of x = X sin(omega t), m")
    sim.add_argument("--omega", type=POSITIVE, default=EXCITATION["omega"],
                     help="excitation angular frequency, rad/s")
    sim.add_argument("--duration", type=POSITIVE, default=DURATION_S,
                     help="simulated time, s")
    sim.add_argument("--csv", help="write t,x,xdot,u,z,F (and y) to this file")
    sim.add_argument("--rrd", help="write the run's traces to this Rerun file")
    sim.add_argument("--params", help="simulate the parameters of this JSON "
                                      "file ({\"model\": ..., \"params\": "
                                      "{...}}, as identify writes it)")
    sim.set_defaults(func=cmd_simulate)


#: Each subcommand: a function that adds its parser (with ``func`` set) to
#: the subparsers.
COMMANDS = [add_simulate, reproduce.add, add_track, add_tune, bench.add,
            identify.add]


def build_parser():
    parser = Parser(prog="mrdamper", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True,
                                parser_class=Parser)
    for add in COMMANDS:
        add(sub)
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except InputError as err:
        print(f"mrdamper {args.command}: error: {err}", file=sys.stderr)
        return 2
    except SimulationError as err:
        print(f"mrdamper {args.command}: error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
