"""``mrdamper identify``: fit a damper model's parameters to a trace."""

import json
import sys

from mrdamper.cli.commands.common import add_hold_option, check_output
from mrdamper.constants.errors import CommandError
from mrdamper.files.staging import write_text
from mrdamper.cli.options import POSITIVE, SEED, number, rated_current
from mrdamper.constants.thesis import RATED_CURRENT_A

#: The longest wall-clock budget a fit takes: a day (the search ends
#: sooner when it converges; the longest fit ``reproduce`` runs took 6
#: minutes, the hysteretic bi-viscous model's before its speed-up).
MAX_BUDGET_S = 86_400.0


#: :data:`mrdamper.studies.identification.search.INITIAL_STATES`, likewise.
INITIAL_STATES = ("auto", "rest", "estimate")


#: ``--current``: within the damper's rated current.
CURRENT = rated_current(RATED_CURRENT_A)


def is_measured(args, source):
    """Whether ``--csv`` is read as a measured record
    (:func:`mrdamper.files.measured.read_measured`): a record the project
    carries, a file whose header has a voltage ``v`` or not the ``t, x,
    F`` of a trace, or any of
    ``--columns``, ``--sample-rate``, ``--window``."""
    from mrdamper.files.measured import header_names, is_published_record
    from mrdamper.files.readers.mat import is_mat_file
    if is_published_record(source) or args.columns or args.sample_rate \
            or args.window or args.constant_command \
            or is_mat_file(source):
        return True
    if args.current is not None or args.current_column is not None:
        return False
    names = header_names(source)        # none: read_trace names the file
    # a trace names t, x, F (and i); a record a voltage v, or its own names
    return bool(names) and ("v" in names or not {"t", "x", "F"} <= names)


def measured_record(args, source=None):
    """The measured record ``source`` (by default the first ``--csv``),
    windowed, its reader's warnings printed once each on stderr."""
    source = args.csv[0] if source is None else source
    from mrdamper.files.measured import parse_columns, parse_window
    from mrdamper.files.sources import parse_command, read_record
    columns = parse_columns(args.columns) if args.columns else None
    window = parse_window(args.window) if args.window else None
    if args.current_column is not None:
        raise CommandError("argument --current-column: names a trace's "
                           "current column; a measured record's command is "
                           "named by --columns (i=NAME[A] or v=NAME[V])")
    command = (parse_command(*args.constant_command)
               if args.constant_command else
               parse_command(str(args.current), "A", option="--current")
               if args.current is not None else None)
    record = read_record(source, columns, args.sample_rate, command)
    if window:
        record = record.window(*window)
    for line in dict.fromkeys(record.warnings):
        print(f"warning: {record.source}: {line}", file=sys.stderr,
              flush=True)
    return record


def measured_trace(args, source):
    """The trace of a measured record (:func:`measured_record`)."""
    from mrdamper.constants.choices import MEASURED_COMMAND_HOLD
    from mrdamper.studies.identification import Trace
    return Trace.from_measured(measured_record(args, source),
                               args.current_hold or MEASURED_COMMAND_HOLD)


def traces_of(args):
    """The trace of each ``--csv``, a measured record or a t,x,i,F trace
    (:func:`is_measured`), and whether any is measured; several are fitted
    together (:class:`mrdamper.studies.identification.trace.Traces`)."""
    from mrdamper.studies.identification import read_trace
    from mrdamper.studies.identification.trace import Traces
    traces, measured = [], False
    for source in args.csv:
        if is_measured(args, source):
            measured = True
            traces.append(measured_trace(args, source))
        else:
            traces.append(read_trace(
                source, current_column=args.current_column,
                current=args.current, current_hold=args.current_hold
                or "zoh"))
    if len(traces) > 1 and args.initial_state == "estimate":
        raise CommandError("argument --initial-state: estimate fits one "
                           "trace's state at its first sample; several "
                           "records each run from rest")
    return (traces[0] if len(traces) == 1 else Traces.of(traces)), measured


def train_network(args):
    """``--model nn``: the network damper trained on a measured record,
    printed and written."""
    from mrdamper.files.paramfiles import NETWORK
    from mrdamper.studies import networks
    from mrdamper.studies.validation import validate
    if len(args.csv) > 1:
        raise CommandError(f"argument --csv: {NETWORK} is trained on one "
                           f"measured record")
    if not is_measured(args, args.csv[0]):
        raise CommandError(f"argument --model: {NETWORK} is trained on a "
                           f"measured record (--csv RECORD, e.g. ranran_50 "
                           f"--window :17.25)")
    record = measured_record(args)
    network, info = networks.train(record, backend=args.backend,
                                   seed=args.seed)
    found, = validate(NETWORK, network, record, backend=args.backend)
    print(f"{NETWORK}: {network.parameter_count} weights, trained in "
          f"{info['fit_time_s']:.1f} s (L-BFGS, {info['iterations']} "
          f"iterations) on {info['samples']} samples of {record.source}; "
          f"run free over them: RMS error {found.score.rms_N:.2f} N, R² "
          f"{found.score.r2:.4f}; command in {record.command_unit}")
    if args.out:
        write_text(args.out, json.dumps({
            "model": NETWORK, "command": record.command_unit,
            "network": network.as_json(),
            "fit": {**info, "rms_error_N": found.score.rms_N,
                    "r2": found.score.r2, "record": record.source,
                    "window_s": list(record.window_s)}}, indent=2) + "\n")
        print(f"wrote {args.out}")
    return 0


def run(args):
    """Fit, print, and write the JSON."""
    from mrdamper.studies.identification import identify
    from mrdamper.studies.identification.model import MEASURED_FD_STEP
    from mrdamper.studies.identification.trace import (FIT_SOLVER,
                                                       MEASURED_SOLVER)
    check_output("--out", args.out)
    check_output("--figure", args.figure)
    if args.figure and not args.figure.lower().endswith(
            (".png", ".svg", ".pdf")):
        raise CommandError(f"argument --figure: {args.figure}: expected a "
                           f".png, .svg or .pdf file name")
    from mrdamper.files.paramfiles import NETWORK
    if args.model == NETWORK:
        return train_network(args)
    trace, measured = traces_of(args)
    from mrdamper.studies.executors import check_scheduler, remote_or_local
    check_scheduler(args.scheduler)
    with remote_or_local(args.scheduler) as executor:
        fit = identify(trace, args.model, fit_n=args.fit_n,
                       budget_s=args.budget, seed=args.seed,
                       initial_state=args.initial_state,
                       backend=args.backend, executor=executor, workers=args.workers,
                       solver=MEASURED_SOLVER if measured else FIT_SOLVER,
                       fd_step=MEASURED_FD_STEP if measured else None,
                       progress=lambda line: print(line, file=sys.stderr,
                                                   flush=True))
    for line in fit.summary():
        print(line)
    if args.figure:
        from mrdamper.reports.validation import write_figure
        from mrdamper.studies.validation import fitted
        write_figure(args.figure, fitted(fit, trace),
                     f"{args.model} fitted to {trace.source}")
        print(f"wrote {args.figure}")
    if args.out:
        write_text(args.out, json.dumps(fit.as_json(), indent=2) + "\n")
        print(f"wrote {args.out}")
    return 0


def add(sub):
    parser = sub.add_parser(
        "identify", help="fit a damper model's parameters to a measured "
                         "trace (Section 3.5)",
        epilog="example: mrdamper identify --model bw --csv trace.csv "
               "--out fit.json")
    from mrdamper.constants.zoo import DESCRIPTIONS
    from mrdamper.files.paramfiles import NETWORK
    parser.add_argument("--model", required=True,
                        choices=list(DESCRIPTIONS) + [NETWORK],
                        help="; ".join(f"{k}: {v}"
                                       for k, v in DESCRIPTIONS.items())
                        + "; nn: a neural network (lags of the inputs, two "
                          "tanh layers; a measured record only)")
    parser.add_argument("--csv", required=True, action="append",
                        help="trace: a header row with the columns t,x,i,F "
                             "(s, m, A, N, or units in the header: 't [ms]', "
                             "'F (kN)'; optionally xdot, m/s), uniformly "
                             "sampled; ',' ';' or tab separated; or a "
                             "measured record: one the project carries "
                             "(ranran_50, ransim_u), a CSV file of one or "
                             "a MAT file (v4 to v7.3; see --columns); "
                             "repeatable: one parameter set fitted to "
                             "several records, each run from rest")
    parser.add_argument("--columns", metavar="MAP",
                        help="a measured record's columns: SIGNAL=SOURCE"
                             "[UNIT],... of t, x, xdot, v (command voltage) "
                             "or i (current), F, e.g. "
                             "x=D[cm],xdot=V[cm/s],v=Y[V],F=F[N]; in a MAT "
                             "file SOURCE is a variable or a column of one, "
                             "t=tout,x=rec(:,1)[mm],F=rec(:,3)[N]")
    parser.add_argument("--command", nargs="+", metavar="VALUE",
                        dest="constant_command",
                        help="a measured record's constant command, where "
                             "it has no command column: VALUE UNIT, a "
                             "driver voltage (0.88 V) or a current (2 A, "
                             "500 mA), within the damper's range (0-2.25 V, "
                             "0-5 A); or unknown (constant, not recorded: "
                             "the fit is a passive damper)")
    parser.add_argument("--sample-rate", type=POSITIVE, metavar="HZ",
                        help="a measured record's sampling rate, where its "
                             "printed time is rounded and it has no fs "
                             "column")
    parser.add_argument("--window", metavar="A:B",
                        help="fit on the record's A to B s only (either may "
                             "be left out; the run starts 1 s before A, "
                             "unscored)")
    parser.add_argument("--figure", metavar="FILE",
                        help="draw the fit, measured and fitted force "
                             "against time, velocity and displacement, a "
                             "row per record, to this .png, .svg or .pdf")
    parser.add_argument("--out", help="write the fitted parameters to this "
                                      "JSON file (read back by simulate "
                                      "--params)")
    current = parser.add_mutually_exclusive_group()
    current.add_argument("--current-column", metavar="NAME",
                         help="the column of the commanded current, where "
                              "it is not 'i' (e.g. u)")
    current.add_argument("--current", type=CURRENT, metavar="A",
                         help="a constant commanded current, for a trace "
                              "without a current column (e.g. simulate's "
                              "output at --current A)")
    add_hold_option(parser, "how the command goes between samples: held "
                             "(zoh, as a DAC or Simulink's From Workspace "
                             "without interpolation; the default for a "
                             "t,x,i,F trace), joined linearly, or by the "
                             "cubic spline (a measured analog command: the "
                             "default for a measured record)", default=None)
    parser.add_argument("--initial-state", choices=INITIAL_STATES,
                        default="auto",
                        help="the state at the first sample: at rest, "
                             "estimated (for a trace cut from a running "
                             "test), or auto: estimated when the fit from "
                             "rest misses the trace's start")
    parser.add_argument("--fit-n", action="store_true",
                        help="fit the exponent n too (default: n = 2)")
    parser.add_argument("--budget", type=number(
                            0.0, True, f"a finite number in (0, "
                            f"{MAX_BUDGET_S:g}] s (a day: the longest fit "
                            f"measured took 6 minutes)", MAX_BUDGET_S),
                        default=300.0, help="wall-clock budget, s (at most "
                                            "a day)")
    parser.add_argument("--seed", type=SEED, default=0,
                        help="seed of the global stage")
    from mrdamper.cli.commands.sweep import add_scheduler_options
    from mrdamper.cli.commands.common import add_backend_option
    add_backend_option(parser)
    add_scheduler_options(parser)
    parser.set_defaults(func=run)
