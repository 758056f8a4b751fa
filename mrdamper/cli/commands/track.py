"""``mrdamper track`` and ``mrdamper tune``: the force-tracking loop of
Fig 3.21 (Eq 3.1), run with given gains or with gains searched for."""

import json
import sys

from mrdamper.cli.commands.common import (add_backend_option,
                                          add_duration_option,
                                          add_excitation_options,
                                          add_model_option, add_output_options,
                                          add_params_option, add_rate_option,
                                          check_motion_covers, check_output,
                                          check_outputs, check_size,
                                          print_notes, excitation_of,
                                          model_and_params, print_exports,
                                          print_viewers, viewers_of)
from mrdamper.constants.errors import CommandError
from mrdamper.studies.tuning import GLOBAL_POINTS, LOCAL_EVALUATIONS
from mrdamper.files.staging import write_text
from mrdamper.cli.options import (FINITE, POSITIVE, SEED, integer,
                                  rated_current)
from mrdamper.constants.thesis import (CURRENT_MAX_A, CURRENT_MIN_A,
                                       DESIRED_FORCE_AMPLITUDE_N, DURATION_S,
                                       RATED_CURRENT_A, TRACKING)

#: The most runs a stage of ``tune`` takes: a Latin hypercube of 10^6
#: points over the two gains is 0.1 % of each range apart, and at the
#: measured 12 ms a run on two cores (``tune --global-points 200``, the
#: compiled backend) 10^6 runs are some 3 hours.
MAX_TUNING_RUNS = 1_000_000

#: CSV columns of ``track``.
COLUMNS = ["t", "x", "xdot", "Fc", "F", "i", "u", "z"]

#: The options that set each scenario parameter, so that a parameter out of
#: range is reported as the option.
OPTIONS = {"i_min": "--i-min", "i_max": "--i-max", "duration": "--duration",
           "Fc_amplitude": "--force-amplitude", "Fc_period": "--period",
           "gain_b": "--gain-b", "gain_g": "--gain-g"}

#: Imin and Imax: within the damper's rated current.
CURRENT = rated_current(RATED_CURRENT_A)


def add_loop_options(parser, with_gains):
    """Options shared by ``track`` and ``tune``."""
    add_controller_options(parser, with_gains, required=True)
    add_model_option(parser, "damper inside the loop")
    add_params_option(parser)
    add_excitation_options(parser)
    add_duration_option(parser)
    add_rate_option(parser)
    add_backend_option(parser)


def add_controller_options(parser, with_gains, required):
    """The desired force's and the controller's options (Eq 3.1, Fig
    3.20): ``track``, ``tune``, and ``compare`` (where ``--waveform`` is
    optional: it makes the run a tracking run)."""
    group = parser.add_argument_group("force tracking (Eq 3.1, Fig 3.21)")
    group.add_argument("--waveform", required=required,
                       choices=sorted(TRACKING),
                       help="desired force waveform (Figs 4.7-4.9)")
    if with_gains:
        group.add_argument("--gain-b", type=FINITE, default=None,
                           help="proportional gain B, A/N (default: "
                                "Section 4.3's for the waveform)")
        group.add_argument("--gain-g", type=FINITE, default=None,
                           help="feedback gain G (default: Section 4.3's)")
    group.add_argument("--force-amplitude", type=POSITIVE,
                       default=DESIRED_FORCE_AMPLITUDE_N, metavar="N",
                       help="desired force amplitude, N")
    group.add_argument("--period", type=POSITIVE, default=None,
                       help="desired force period, s (default: the "
                            "excitation's, 2 pi / omega; required with "
                            "--motion)")
    group.add_argument("--i-min", type=CURRENT, default=CURRENT_MIN_A,
                       help="lowest current Imin, A")
    group.add_argument("--i-max", type=CURRENT, default=CURRENT_MAX_A,
                       help="highest current Imax, A")


def loop_options(args):
    """The keyword arguments of
    :func:`mrdamper.studies.tracking.tracking_scenario`
    the options give (the excitation and parameter file included)."""
    model, params = model_and_params(args)
    from mrdamper.files.paramfiles import refuse_varied_command
    refuse_varied_command(args.params, "the force-tracking loop of Eq 3.1")
    if args.motion is not None and args.period is None:
        raise CommandError("argument --period: required with --motion (the "
                           "desired force's period)")
    excitation = excitation_of(
        args, hint=" (--amplitude is the excitation's, in m; the desired "
                   "force's is --force-amplitude)")
    duration = args.duration
    if duration is None:
        duration = (DURATION_S if excitation is None or excitation.kind !=
                    "motion" else float(excitation.recording.t[-1]))
    check_motion_covers(excitation, duration)
    options = {"amplitude": args.force_amplitude, "model": model,
               "duration": duration, "i_min": args.i_min,
               "i_max": args.i_max, "period": args.period,
               "damper_params": params, "excitation": excitation,
               "samples_per_second": args.samples_per_second,
               "backend": getattr(args, "backend", None)}
    if excitation is not None and excitation.kind != "motion":
        options["omega"] = excitation.omegas[0]
    return options


def scenario_of(args, **gains):
    """The scenario of ``track`` or ``tune``, checked before anything runs."""
    from mrdamper.studies.tracking import check_scorable, tracking_scenario
    from mrdamper.constants.validation import ParameterError
    try:
        scenario = tracking_scenario(
            args.waveform, name=f"track/{args.waveform}",
            **loop_options(args), **gains)
        check_scorable(scenario)
    except ParameterError as err:
        option = OPTIONS.get(err.name)
        if option is None:
            raise
        raise CommandError(f"argument {option}: {err}") from None
    if args.motion is not None:
        from mrdamper.studies.tracking import score_window
        end = score_window(scenario).end_s
        recorded = scenario.excitation.recording.t[-1]
        if end > recorded + 1e-9:
            raise CommandError(
                f"argument --period: the score takes whole periods after "
                f"the first, to t = {end:g} s, beyond the end of the "
                f"--motion recording, {recorded:g} s; give a longer "
                f"recording or a shorter --period")
    return scenario


def print_score(label, gain_b, gain_g, score, stream=None):
    print(f"{label:>14s}: B = {gain_b:<12.6g} G = {gain_g:<10.6g} RMS error "
          f"{score.rms_error_N:8.1f} N ({100 * score.relative_rms_error:5.1f}"
          f" % of desired RMS), peaks desired {score.desired_peak_N:.1f} N, "
          f"actual {score.actual_peak_N:.1f} N", file=stream or sys.stdout)


def window_line(score, duration):
    """Where the score comes from."""
    line = (f"score window: t in [{score.window_start_s:.3f}, "
            f"{score.window_end_s:.3f}] s, {score.periods} whole period"
            f"{'s' if score.periods != 1 else ''} of the desired force after "
            f"the first")
    if score.run_duration_s > duration + 1e-9:
        line += (f" (the run was extended to {score.run_duration_s:.3f} s "
                 f"for the score; the trace is the requested {duration:g} s)")
    return line


def run_track(args):
    import numpy as np
    from mrdamper.files.staging import csv_rows
    from mrdamper.engine.simulation import signal_values
    from mrdamper.studies.tracking import score_run
    check_outputs(args)
    scenario = scenario_of(args, gain_b=args.gain_b, gain_g=args.gain_g)
    rows = int(round(scenario.duration * scenario.samples_per_second)) + 1
    check_size(args, rows, len(COLUMNS), scenario.duration, "track")
    print_notes(args)
    if args.params:
        from mrdamper.files.paramfiles import warn_outside_fit
        warn_outside_fit(args.params, [scenario.params["i_min"],
                                       scenario.params["i_max"]])
    report = sys.stderr if args.csv == "-" else sys.stdout
    urls, stream = viewers_of(args), None
    if args.rrd or urls:
        # the traces logged (and streamed to the viewers) as the run
        # proceeds; the score and the other files from the whole run
        from mrdamper.reports.traces.stream import RunStream
        with RunStream(args.rrd, scenario.name, urls=urls,
                       title=f"mrdamper track --waveform {args.waveform}") \
                as stream:
            response, score = score_run(scenario, on_chunk=stream.log)
    else:
        response, score = score_run(scenario)
    p = scenario.params
    print_score(args.waveform, p["gain_b"], p["gain_g"], score, report)
    print(window_line(score, scenario.duration)
          + f"; at Imax {100 * score.time_at_imax:.1f} % of it", file=report)
    if args.csv:
        columns = [c for c in COLUMNS
                   if c == "t" or c in response.output_labels]
        with csv_rows(args.csv, columns) as write:
            write(np.column_stack([response.time if c == "t" else
                                   signal_values(response, c)
                                   for c in columns]))
        if args.csv != "-":
            print(f"wrote {args.csv}", file=report)
    if args.rrd:
        print(f"wrote {args.rrd} (open it with: rerun {args.rrd})",
              file=report)
    write_exports(args, scenario.name, response, report)
    print_viewers(urls, stream and stream.lost, report)
    return 0


def write_exports(args, name, response, report):
    """``--sdi-csv`` and ``--mat`` of a whole run."""
    if args.sdi_csv:
        from mrdamper.files.exports import write_sdi_csv
        write_sdi_csv(args.sdi_csv, (name, response))
    if args.mat:
        from mrdamper.files.exports import write_mat
        write_mat(args.mat, [(name, response)])
    print_exports(args, report)


def run_tune(args):
    from mrdamper.studies.tracking import best_trial, tune
    check_output("--out", args.out)
    base = scenario_of(args)
    options = loop_options(args)
    from mrdamper.studies.executors import check_scheduler, remote_or_local
    check_scheduler(args.scheduler)
    print_notes(args)
    with remote_or_local(args.scheduler) as executor:
        tuned = tune(args.waveform, seed=args.seed,
                     global_points=args.global_points,
                     local_evaluations=args.local_evaluations,
                     executor=executor, workers=args.workers,
                     progress=lambda line: print(line, file=sys.stderr,
                                                 flush=True),
                     **options)
    (no, b, g, score), _ = best_trial(args.waveform, **options)
    print(window_line(tuned["score"], base.duration))
    print(f"{tuned['evaluations']} runs: {tuned['global_evaluations']} "
          f"global, {tuned['local_evaluations']} local")
    print_score("tuned", tuned["gain_b"], tuned["gain_g"], tuned["score"])
    print_score(f"best trial {no}", b, g, score)
    result = {"waveform": args.waveform, "model": base.model,
              "gain_b": tuned["gain_b"], "gain_g": tuned["gain_g"],
              "score": tuned["score"].as_dict(),
              "evaluations": tuned["evaluations"],
              "converged": tuned["converged"],
              "best_trial": {"no": no, "gain_b": b, "gain_g": g,
                             "score": score.as_dict()},
              "options": {k: v for k, v in vars(args).items()
                          if k not in ("func", "command")
                          and isinstance(v, (int, float, str, type(None)))}}
    write_text(args.out, json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


def add(sub):
    track = sub.add_parser(
        "track", help="force tracking (Eq 3.1, Fig 3.21)",
        description="Run the force-tracking loop of Fig 3.21: the "
                    "controller of Eq 3.1 around the damper, for a desired "
                    "force of the given waveform.",
        epilog="examples:\n"
               "  mrdamper track --waveform sine --csv sine.csv\n"
               "  mrdamper track --waveform square --gain-b 0.05 --gain-g "
               "0.9 --amplitude 0.5 --omega 2 --rrd square.rrd")
    add_loop_options(track, with_gains=True)
    add_output_options(track, ",".join(COLUMNS))
    track.set_defaults(func=run_track)

    tune = sub.add_parser(
        "tune", help="find gains B, G minimising the RMS tracking error",
        description="Search the gains B, G of Eq 3.1 that minimise the RMS "
                    "tracking error over whole periods of the desired force.",
        epilog="example:\n  mrdamper tune --waveform sawtooth --out "
               "sawtooth.json")
    add_loop_options(tune, with_gains=False)
    tune.add_argument("--seed", type=SEED, default=0,
                      help="seed of the global stage")
    runs = integer(1, f"a whole number in [1, {MAX_TUNING_RUNS:,}] (a "
                      f"search of two gains; {MAX_TUNING_RUNS:,} runs are "
                      f"hours on two cores)", MAX_TUNING_RUNS)
    tune.add_argument("--global-points", type=runs, default=GLOBAL_POINTS,
                      help="runs in the seeded global stage (at most "
                           f"{MAX_TUNING_RUNS:,})")
    tune.add_argument("--local-evaluations", type=runs,
                      default=LOCAL_EVALUATIONS,
                      help="runs in the local stage (Nelder-Mead), at most "
                           "this many: it stops sooner when it meets no new "
                           "point")
    tune.add_argument("--out", default="tune.json", metavar="FILE.json",
                      help="write the tuned gains and scores to this file")
    from mrdamper.cli.commands.sweep import add_scheduler_options
    add_scheduler_options(tune)
    tune.set_defaults(func=run_tune)
