"""The ``mrdamper`` command line.

Bad input exits with status 2 and one line on stderr naming the option;
no output file is written then.
"""

import sys

import numpy as np

from diagrams.models import MODELS
from mrdamper.files import atomic_path
from mrdamper.options import NON_NEGATIVE, POSITIVE, Parser
from mrdamper.simulation import Scenario, SimulationError, simulate
from mrdamper.thesis import DURATION_S, EXCITATION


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


def cmd_simulate(args):
    scenario = Scenario("simulate", model=args.model,
                        inputs={"i": args.current}, amplitude=args.amplitude,
                        omega=args.omega, duration=args.duration)
    response = simulate(MODELS[args.model](), scenario)
    force = response.outputs["F"]
    print(f"{args.model}: {len(response.time)} samples over {args.duration:g} s,"
          f" peak force {force.max():.2f} N, min {force.min():.2f} N")
    if args.csv:
        write_csv(args.csv, response, SIMULATE_COLUMNS[args.model])
        print(f"wrote {args.csv}")
    return 0


def cmd_reproduce(args):
    from mrdamper.reproduce import reproduce
    reproduce(args.out)
    return 0


def add_simulate(sub):
    sim = sub.add_parser("simulate", help="simulate one damper model")
    sim.add_argument("--model", choices=sorted(MODELS), default="bw",
                     help="bw: Bouc-Wen (Fig 3.11); mbw: modified (Fig 3.19)")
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
    sim.set_defaults(func=cmd_simulate)


def add_reproduce(sub):
    rep = sub.add_parser("reproduce", help="reproduce every Chapter 4 result")
    rep.add_argument("--out", default="out", help="output folder (default out/)")
    rep.set_defaults(func=cmd_reproduce)


#: Each subcommand: a function that adds its parser (with ``func`` set) to
#: the subparsers. A command defined elsewhere adds its own function here.
COMMANDS = [add_simulate, add_reproduce]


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
    except SimulationError as err:
        print(f"mrdamper {args.command}: error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
