"""``mrdamper validate``: a damper model driven by a measured record's
inputs and scored on its measured force."""

import json
import sys

from mrdamper.cli.commands.common import (add_backend_option, check_output,
                                          print_viewers, viewers_of,
                                          add_viewer_options)
from mrdamper.constants.errors import CommandError
from mrdamper.cli.options import POSITIVE

#: The scores ``validate`` averages over several records and windows.
MEAN_SCORES = ("rms_N", "nrmse", "r2", "peak_error_N", "mean_error_N")


def params_of(text):
    """(model, parameters, command unit, where they come from) of
    ``--params``: a parameter file, or the name of a published set the
    project carries (:func:`mrdamper.files.paramfiles.published`)."""
    from mrdamper.constants.zoo import PARAMETERS
    from mrdamper.files.paramfiles import (NETWORK, command_unit, published,
                                           read_network, read_params)
    known = published(text)
    origin = known["source"] if known else text
    weights = read_network(text)
    if weights is not None:
        from mrdamper.studies.networks import Network
        try:
            network = Network.from_json(weights)
        except (TypeError, ValueError) as err:
            raise CommandError(f"argument --params: {text}: key 'network': "
                               f"not a trained network ({err})") from None
        return NETWORK, network, command_unit(text), origin
    model, params = read_params(text)
    return (model, {**PARAMETERS[model], **params}, command_unit(text),
            origin)


def windows_of(args):
    from mrdamper.files.measured import parse_window
    return [parse_window(w) for w in (args.window or [":"])]


def run(args):
    from mrdamper.files.measured import parse_columns
    from mrdamper.files.sources import parse_command, read_record
    from mrdamper.constants.units import UNKNOWN_COMMAND
    for option in ("--json", "--rrd", "--figure"):
        check_output(option, getattr(args, option[2:]))
    if args.figure and not args.figure.lower().endswith(
            (".png", ".svg", ".pdf")):
        raise CommandError(f"argument --figure: {args.figure}: expected a "
                           f".png, .svg or .pdf file name")
    model, params, unit, origin = params_of(args.params)
    columns = parse_columns(args.columns) if args.columns else None
    windows = windows_of(args)
    command = (parse_command(*args.constant_command)
               if args.constant_command else None)
    records = []
    for source in args.csv:             # every record read and checked
        record = read_record(source, columns, args.sample_rate, command)
        if record.command_unit != unit:
            raise CommandError(
                f"argument --params: {origin}: fitted at an unknown constant "
                f"command (a passive damper); {source} has a command in "
                f"{record.command_unit}: validate it on records of that "
                f"command, with --command unknown"
                if unit == UNKNOWN_COMMAND else
                f"argument --command: {source}'s command is unknown; "
                f"{origin} takes a command in {unit}: give it (--command "
                f"VALUE {unit})" if record.command_unit == UNKNOWN_COMMAND
                else f"argument --params: {origin}: for a command in {unit}; "
                f"{source}'s command is in {record.command_unit}")
        for start, end in windows:
            record.window(start, end)   # every window checked before a run
        records.append(record)
    urls = viewers_of(args)
    for source, record in zip(args.csv, records):
        for line in record.warnings:
            print(f"{source}: {line}", file=sys.stderr)
    from mrdamper.engine.backends import chosen, solver_ran
    from mrdamper.studies.validation import VALIDATION_SOLVER, validate
    ran = solver_ran(VALIDATION_SOLVER, chosen(args.backend) == "compiled")
    several = len(records) > 1
    named = ", ".join(args.csv)
    print(f"{model} with {origin}, driven by {named}'s x, xdot and "
          f"command (never its force); {chosen(args.backend)} backend, "
          f"{ran['text']}")
    width = max(len(s) for s in args.csv) if several else 0
    print(f"{'record':<{width}} " * several
          + f"{'window (s)':>18} {'samples':>8} {'RMS (N)':>9} {'NRMSE':>7} "
          f"{'R²':>7} {'peak err (N)':>13} {'mean err (N)':>13}")
    found, rows = [], []
    for source, record in zip(args.csv, records):
        for v in validate(model, params, record, windows,
                          backend=args.backend):
            found.append(v)
            s = v.score
            rows.append({"record": source, **s.as_json()})
            window = f"{s.window_s[0]:.4g} to {s.window_s[1]:.4g}"
            print(f"{source:<{width}} " * several
                  + f"{window:>18} {s.samples:>8} {s.rms_N:>9.2f} "
                  f"{s.nrmse:>7.4f} {s.r2:>7.4f} {s.peak_error_N:>13.1f} "
                  f"{s.mean_error_N:>13.1f}")
    import numpy as np
    mean = {key: float(np.mean([row[key] for row in rows]))
            for key in MEAN_SCORES}
    if several:
        print(f"{'mean of ' + str(len(rows)):<{width + 19}} "
              f"{'':>8} {mean['rms_N']:>9.2f} {mean['nrmse']:>7.4f} "
              f"{mean['r2']:>7.4f} {mean['peak_error_N']:>13.1f} "
              f"{mean['mean_error_N']:>13.1f}")
    title = f"{model} ({origin}) against {named}"
    if args.figure:
        from mrdamper.reports.validation import write_figure
        write_figure(args.figure, found, title)
        print(f"wrote {args.figure}")
    if args.rrd or urls:
        from mrdamper.reports.validation import write_validation_traces
        traces = write_validation_traces(args.rrd, found, title, urls)
        if args.rrd:
            print(f"wrote {args.rrd}")
        print_viewers(urls, traces.lost, sys.stdout)
    if args.json:
        from mrdamper.files.staging import write_text
        write_text(args.json, json.dumps({
            "model": model, "params": params.as_json()
            if hasattr(params, "as_json") else params,
            "params_from": origin,
            "command_unit": unit,
            "record": args.csv[0] if not several else list(args.csv),
            "record_warnings": {source: list(record.warnings) for
                                source, record in zip(args.csv, records)}
            if several else list(records[0].warnings),
            "backend": chosen(args.backend), "solver": ran,
            "windows": rows, "mean": mean}, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


def add(sub):
    parser = sub.add_parser(
        "validate", help="drive a damper model with a measured record's "
                         "inputs and score it on the measured force",
        epilog="example: mrdamper validate --params spencer1997 --csv "
               "ranran_50 --window 20.95:")
    parser.add_argument(
        "--params", required=True, metavar="FILE.json|spencer1997",
        help="the model and its parameters: a file as identify writes it, "
             "or spencer1997 (Spencer et al. 1997's published set for the "
             "prototype damper of the carried records)")
    parser.add_argument(
        "--csv", required=True, metavar="RECORD", action="append",
        help="the measured record: a CSV file (.csv or .csv.gz; header "
             "names the columns, units in brackets: 'D [cm]'), a MAT file "
             "(v4 to v7.3: variables, or columns of one, see --columns) or "
             "a record the project carries (ranran_50, ransim_u); "
             "repeatable: a row per record and their mean")
    parser.add_argument(
        "--columns", metavar="SIGNAL=SOURCE[UNIT],...",
        help="map the project's signals to the file's columns, e.g. "
             "x=D[cm],xdot=V[cm/s],v=Y[V],F=F[N] (v a command voltage, i a "
             "current; not needed for the published NEES layout); in a MAT "
             "file SOURCE is a variable or a column of one, "
             "t=tout,x=rec(:,1)[mm],F=rec(:,3)[N]")
    parser.add_argument(
        "--command", nargs="+", metavar="VALUE",
        dest="constant_command",
        help="a constant command, for a record without a command column: "
             "VALUE UNIT, a driver voltage (0.88 V) or a current (2 A, 500 "
             "mA), within the damper's range (0-2.25 V, 0-5 A); or unknown "
             "(constant, not recorded: a passive damper)")
    parser.add_argument(
        "--sample-rate", type=POSITIVE, metavar="HZ",
        help="the sampling rate, for a record whose printed time is rounded "
             "and that has no fs column")
    parser.add_argument(
        "--window", action="append", metavar="START:END",
        help="score over this part of the record, s (repeatable; either "
             "end may be left out); the run starts 1 s before START")
    parser.add_argument("--json", metavar="FILE",
                        help="write the scores to this JSON file")
    parser.add_argument("--figure", metavar="FILE",
                        help="write the overlays (force against time, "
                             "velocity, displacement) to this .png, .svg or "
                             ".pdf")
    parser.add_argument("--rrd", metavar="FILE",
                        help="write the overlays to this Rerun file")
    add_viewer_options(parser)
    add_backend_option(parser)
    parser.set_defaults(func=run)
