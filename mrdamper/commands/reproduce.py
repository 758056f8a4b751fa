"""``mrdamper reproduce``: every Chapter 4 result, the traces and reports."""

from pathlib import Path

from mrdamper.commands.common import check_output
from mrdamper.errors import CommandError


def run(args):
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise CommandError(f"argument --out: {args.out} is a file; expected a "
                           f"folder (new or earlier output of reproduce)")
    check_output("--out", args.out, folder=True)
    if args.reference is not None and not Path(args.reference).is_dir():
        raise CommandError(f"argument --reference: {args.reference} is not "
                           f"a folder (of exports named after scenarios, "
                           f"e.g. table_4_1__current_2A.mat)")
    from mrdamper.reproduce import reproduce
    reproduce(args.out, reference=args.reference)
    return 0


def add(sub):
    rep = sub.add_parser(
        "reproduce", help="reproduce every Chapter 4 result",
        epilog="example: mrdamper reproduce --out out")
    rep.add_argument("--out", default="out", help="output folder")
    rep.add_argument("--reference", metavar="DIR",
                     help="also compare each run with the MATLAB or SDI "
                          "export of it in DIR, named after its scenario "
                          "with / written __ (table_4_1__current_2A.mat); "
                          "the report gains a section 'Against the "
                          "Simulink model'")
    rep.set_defaults(func=run)
