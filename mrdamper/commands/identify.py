"""``mrdamper identify``: fit a damper model's parameters to a trace."""

import json
import sys

from mrdamper.commands.common import check_output, model_choices
from mrdamper.files import write_text
from mrdamper.options import POSITIVE, SEED


def run(args):
    """Fit, print, and write the JSON."""
    from mrdamper.identification import identify, read_trace
    check_output("--out", args.out)
    trace = read_trace(args.csv)
    fit = identify(trace, args.model, fit_n=args.fit_n,
                   budget_s=args.budget, seed=args.seed,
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
                             "(s, m, A, N; optionally xdot, m/s), uniformly "
                             "sampled")
    parser.add_argument("--out", help="write the fitted parameters to this "
                                      "JSON file (read back by simulate "
                                      "--params)")
    parser.add_argument("--fit-n", action="store_true",
                        help="fit the exponent n too (default: n = 2)")
    parser.add_argument("--budget", type=POSITIVE, default=300.0,
                        help="wall-clock budget, s")
    parser.add_argument("--seed", type=SEED, default=0,
                        help="seed of the global stage")
    parser.set_defaults(func=run)
