"""``mrdamper fmu``: the damper as a native FMI 2.0 FMU, model exchange and
co-simulation in one file, for Simulink's FMU Import block or any FMI
host, with no Python on the host (docs/fmu.md)."""

from mrdamper.cli.commands.common import (add_model_option, add_params_option,
                                          check_output, model_and_params)
from mrdamper.constants.errors import CommandError


def platforms_of(text):
    """``--platforms A,B`` as a list (None: every one a toolchain here
    builds), each checked before any work."""
    from mrdamper.files.fmu_export import FmuBuildError, check_platforms
    chosen = None if text is None else [p.strip() for p in text.split(",")
                                        if p.strip()]
    try:
        return check_platforms(chosen)
    except FmuBuildError as err:
        raise CommandError(f"argument --platforms: {err}") from None


def run(args):
    check_output("--out", args.out)
    if not str(args.out).lower().endswith(".fmu"):
        raise CommandError(f"argument --out: {args.out}: expected a file name "
                           f"ending in .fmu")
    platforms = platforms_of(args.platforms)
    model, overrides = model_and_params(args)
    from mrdamper.files.paramfiles import command_unit, published
    unit = command_unit(args.params) if args.params else "A"
    from mrdamper.constants.units import UNKNOWN_COMMAND
    passive = unit == UNKNOWN_COMMAND
    if passive:
        unit = "A"          # the input is kept, and meant to stay at 0
    known = published(args.params) if args.params else None
    source = (known["source"] if known else args.params) or "Table 3.1"
    from mrdamper.constants.zoo import PARAMETERS
    from mrdamper.files.fmu_export import damper_model, write_fmu
    fmu = damper_model(model, {**PARAMETERS[model], **overrides}, unit,
                       source)
    built = write_fmu(args.out, fmu, platforms)

    def named(names):
        return ", ".join(f"{n} [{fmu.units[n]}]" if fmu.units.get(n) else n
                         for n in names)
    print(f"wrote {args.out}: FMI 2.0 model exchange and co-simulation, "
          f"{model} ({source}); inputs {named(fmu.inputs)}; outputs "
          f"{named(fmu.outputs)}; {len(fmu.params)} parameters; native "
          f"binaries for {', '.join(built)} and the C sources, no Python "
          f"needed on the host (docs/fmu.md)")
    if passive:
        print(f"{args.params} was fitted at an unknown constant command: a "
              f"passive damper; leave the input i at 0 (its slopes are 0, "
              f"so i moves only the filtered u)")
    return 0


def add(sub):
    parser = sub.add_parser(
        "fmu", help="export the damper as a native FMI 2.0 FMU (model "
                    "exchange and co-simulation; Simulink's FMU Import "
                    "block)",
        epilog="example: mrdamper fmu --model mbw --out damper.fmu")
    add_model_option(parser)
    add_params_option(parser)
    parser.add_argument("--out", required=True, metavar="FILE.fmu",
                        help="the FMU to write")
    parser.add_argument(
        "--platforms", metavar="P[,P]",
        help="the binaries to build, of linux64, win64 and darwin64 (all "
             "that a toolchain here builds by default: zig's from the "
             "ziglang wheel, else the system cc for linux64)")
    parser.set_defaults(func=run)
