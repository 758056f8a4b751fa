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
    from mrdamper.reproduce import reproduce
    reproduce(args.out)
    return 0


def add(sub):
    rep = sub.add_parser(
        "reproduce", help="reproduce every Chapter 4 result",
        epilog="example: mrdamper reproduce --out out")
    rep.add_argument("--out", default="out", help="output folder")
    rep.set_defaults(func=run)
