"""``mrdamper identify``: fit a damper model's parameters to a trace."""

import json
import sys

from mrdamper.cli.commands.common import (add_hold_option, check_output,
                                      model_choices)
from mrdamper.files.staging import write_text
from mrdamper.cli.options import POSITIVE, SEED, rated_current
from mrdamper.constants.thesis import RATED_CURRENT_A


#: :data:`mrdamper.studies.identification.search.INITIAL_STATES`, likewise.
INITIAL_STATES = ("auto", "rest", "estimate")


#: ``--current``: within the damper's rated current.
CURRENT = rated_current(RATED_CURRENT_A)


def run(args):
    """Fit, print, and write the JSON."""
    from mrdamper.studies.identification import identify, read_trace
    check_output("--out", args.out)
    trace = read_trace(args.csv, current_column=args.current_column,
                       current=args.current, current_hold=args.current_hold)
    from mrdamper.studies.executors import check_scheduler, remote_or_local
    check_scheduler(args.scheduler)
    with remote_or_local(args.scheduler) as executor:
        fit = identify(trace, args.model, fit_n=args.fit_n,
                       budget_s=args.budget, seed=args.seed,
                       initial_state=args.initial_state,
                       backend=args.backend, executor=executor, workers=args.workers,
                       progress=lambda line: print(line, file=sys.stderr,
                                                   flush=True))
    for line in fit.summary():
        print(line)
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
    parser.add_argument("--model", required=True, choices=model_choices(),
                        help="bw: Bouc-Wen (Fig 3.11); mbw: modified "
                             "(Fig 3.19)")
    parser.add_argument("--csv", required=True,
                        help="trace: a header row with the columns t,x,i,F "
                             "(s, m, A, N, or units in the header: 't [ms]', "
                             "'F (kN)'; optionally xdot, m/s), uniformly "
                             "sampled; ',' ';' or tab separated")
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
    add_hold_option(parser, "how the commanded current goes between "
                             "samples: held (zoh, as a DAC or Simulink's "
                             "From Workspace without interpolation) or "
                             "joined linearly")
    parser.add_argument("--initial-state", choices=INITIAL_STATES,
                        default="auto",
                        help="the state at the first sample: at rest, "
                             "estimated (for a trace cut from a running "
                             "test), or auto: estimated when the fit from "
                             "rest misses the trace's start")
    parser.add_argument("--fit-n", action="store_true",
                        help="fit the exponent n too (default: n = 2)")
    parser.add_argument("--budget", type=POSITIVE, default=300.0,
                        help="wall-clock budget, s")
    parser.add_argument("--seed", type=SEED, default=0,
                        help="seed of the global stage")
    from mrdamper.cli.commands.sweep import add_scheduler_options
    from mrdamper.cli.commands.common import add_backend_option
    add_backend_option(parser)
    add_scheduler_options(parser)
    parser.set_defaults(func=run)
