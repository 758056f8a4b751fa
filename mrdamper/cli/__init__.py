"""The mrdamper command line: the Bouc-Wen MR damper thesis, reproduced.

Bad input exits with status 2 and one line on stderr naming the option;
no output file is written then. Every such failure is an
:class:`mrdamper.constants.errors.InputError`, caught in :func:`main` alone. The
subcommands live in :mod:`mrdamper.cli.commands`, one module each; only the
command that runs imports the numerical libraries.
"""

import sys
from importlib import metadata

from mrdamper.cli.commands import (bench, compare, fmu, identify, reproduce,
                                   ride, simulate, sweep, track, validate)
from mrdamper.constants.errors import InputError
from mrdamper.cli.options import Parser

#: Each subcommand module's ``add``, in the order ``--help`` lists them.
COMMANDS = [simulate.add, track.add, ride.add, sweep.add, reproduce.add,
            identify.add, validate.add, compare.add, fmu.add, bench.add]

EXAMPLES = """examples:
  mrdamper reproduce --out out          every Chapter 4 result and the report
  mrdamper simulate --current 2 --csv run.csv
  mrdamper track --waveform sine --rrd sine.rrd
  mrdamper ride --controller skyhook --json ride.json
  mrdamper validate --params spencer1997 --csv ranran_50 --window 20.95:
  mrdamper fmu --model mbw --out damper.fmu   the damper for Simulink
  mrdamper <command> --help             the options of one command"""


def version():
    """The installed package's version."""
    try:
        return metadata.version("mrdamper")
    except metadata.PackageNotFoundError:
        return "unknown"


def build_parser():
    parser = Parser(prog="mrdamper",
                    description="The Bouc-Wen MR damper thesis (Sanusi), "
                                "reproduced: simulate the damper models, "
                                "track a force, put the damper in a "
                                "quarter car, identify parameters, "
                                "reproduce every Chapter 4 result.",
                    epilog=EXAMPLES)
    parser.add_argument("--version", action="version",
                        version=f"mrdamper {version()}")
    sub = parser.add_subparsers(dest="command", parser_class=Parser,
                                metavar="COMMAND")
    for add in COMMANDS:
        add(sub)
    return parser


class Terminated(BaseException):
    """SIGTERM, raised where the command is, so that it unwinds as from
    Ctrl-C: its temporary files removed, its worker processes stopped."""


#: The stops (a KeyboardInterrupt, a Terminated) the signal handlers of
#: :func:`main` raised in this process, in order.
SIGNALLED = []


def _terminate(signum, frame):
    SIGNALLED.append(Terminated())
    raise SIGNALLED[-1]


def _interrupt(signum, frame):
    SIGNALLED.append(KeyboardInterrupt())
    raise SIGNALLED[-1]


#: The exit status and the line of a stopped command, by what stopped it:
#: 128 + the signal's number, as a shell reports it.
STOPPED = {KeyboardInterrupt: (128 + 2, "interrupted (Ctrl-C)"),
           Terminated: (128 + 15, "terminated (SIGTERM)")}


def resolve_backend(command, backend):
    """The backend a command runs on: ``backend`` (``--backend``), else
    the default (:func:`mrdamper.engine.backends.chosen`); ``"python"``
    after saying once, in one line, why the compiled backend asked for
    cannot run here. The command passes it down to every run it makes."""
    from mrdamper.engine.backends import chosen, compiled_engine
    name = chosen(backend)
    if name == "compiled":
        reason = compiled_engine()
        if reason is not None:
            print(f"mrdamper {command}: the compiled backend is not "
                  f"available ({reason}); running the Python backend",
                  file=sys.stderr)
            return "python"
    return name


def _show_warning(command, show):
    """Warnings of the backends as one line naming the command; others as
    Python shows them."""
    def showwarning(message, category, filename, lineno, file=None,
                    line=None):
        if category.__name__ == "BackendUnavailable":
            print(f"mrdamper {command}: {message}", file=sys.stderr)
        else:
            show(message, category, filename, lineno, file, line)
    return showwarning


def _stopped(command, stop):
    """The one line and the exit status of a command stopped by ``stop``
    (:data:`STOPPED`)."""
    code, what = STOPPED[type(stop)]
    print(f"\nmrdamper {command}: {what}; its unfinished outputs removed",
          file=sys.stderr)
    return code


def _stop_behind(err, signalled=()):
    """The Ctrl-C or SIGTERM behind ``err``, or None: a signal that comes
    while compiled code runs is raised when it returns, as the cause of a
    ``SystemError`` ("returned a result with an exception set"); one that
    comes while numba unboxes a call's arguments can be lost in the
    ``TypeError`` numba raises then, so the last of ``signalled`` (the
    stops the handlers raised during the command) stands for it."""
    seen = set()
    while err is not None and id(err) not in seen:
        seen.add(id(err))
        if isinstance(err, (KeyboardInterrupt, Terminated)):
            return err
        err = err.__cause__ or err.__context__
    return signalled[-1] if signalled else None


def main(argv=None):
    import signal
    if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
        signal.signal(signal.SIGTERM, _terminate)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _interrupt)
    SIGNALLED.clear()
    parser = build_parser()
    args = parser.parse_args(argv)
    #: the command as typed, for outputs that quote how they were made
    args.command_line = ["mrdamper", *(sys.argv[1:] if argv is None
                                       else argv)]
    if args.command is None:
        parser.print_help()
        return 0
    import os
    if hasattr(args, "backend"):
        args.backend = resolve_backend(args.command, args.backend)
    import warnings
    show = warnings.showwarning
    warnings.showwarning = _show_warning(args.command, show)
    try:
        return args.func(args)
    except BrokenPipeError:
        # the reader of standard output stopped (``| head``): not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except InputError as err:
        print(f"mrdamper {args.command}: error: {err}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, Terminated) as stop:
        return _stopped(args.command, stop)
    except Exception as err:
        from mrdamper.constants.errors import ViewerError
        from mrdamper.engine.simulation import SimulationError
        stop = _stop_behind(err, SIGNALLED)
        if stop is not None:
            return _stopped(args.command, stop)
        if not isinstance(err, (SimulationError, ViewerError)):
            raise
        print(f"mrdamper {args.command}: error: {err}", file=sys.stderr)
        return 1
    finally:
        warnings.showwarning = show


if __name__ == "__main__":
    sys.exit(main())
