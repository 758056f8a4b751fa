"""``mrdamper bench``: time the ways of integrating the same run."""

from mrdamper.commands.common import check_output
from mrdamper.options import COUNT, POSITIVE
from mrdamper.thesis import DURATION_S


def run(args):
    from mrdamper.bench import run_bench
    check_output("--json", args.json)
    run_bench(args.repeat, args.duration, args.json, args.solvers)
    return 0


def add(sub):
    bench = sub.add_parser(
        "bench", help="time the plain interconnect, the compiled diagram and "
                      "a flat right-hand side",
        epilog="example: mrdamper bench --repeat 3 --json bench.json")
    bench.add_argument("--json", help="also write the results to this file")
    bench.add_argument("--repeat", type=COUNT, default=5,
                       help="runs per way; the median is reported")
    bench.add_argument("--duration", type=POSITIVE, default=DURATION_S,
                       help="simulated time per run, s")
    bench.add_argument("--solvers", action="store_true",
                       help="also compare solvers per scenario class against "
                            "a fine reference (several minutes)")
    bench.set_defaults(func=run)
