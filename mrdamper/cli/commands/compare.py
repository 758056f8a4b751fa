"""``mrdamper compare``: a run against a MATLAB/Simulink export, by
Simulink Data Inspector's tolerance rules (:mod:`mrdamper.files.comparison`).

Exit status 0 when every matched signal is within tolerance, 1 when any is
not, 2 for bad input (an unreadable reference, no signal matched, no time
in common, a bad option).
"""

import argparse
import sys

from mrdamper.cli.commands.common import (add_duration_option,
                                          add_excitation_options,
                                          add_model_option, add_params_option,
                                          check_output, print_notes)
from mrdamper.cli.commands.simulate import add_current_options
from mrdamper.cli.commands.track import add_controller_options
from mrdamper.constants.errors import CommandError
from mrdamper.cli.options import POSITIVE, number

NON_NEGATIVE = number(0.0, False, "a finite number >= 0")
PERCENT = number(0.0, True, "a share in (0, 100] %", 100.0)

#: What ``compare`` writes in its folder.
OUTPUTS = ("compare.json", "compare.html", "compare.pdf", "compare.rrd",
           "figures")

TOLERANCE_HELP = (
    "SDI's rules: the reference is the baseline; both signals are aligned "
    "on the union of their times, over the time both cover, by linear "
    "interpolation; the band at each point is max(abs_tol, rel_tol "
    "|reference|), and with a time tolerance tau the envelope of the "
    "reference's band over [t - tau, t + tau]; a signal is within "
    "tolerance when every aligned point lies in the band.")


def per_signal(text):
    """``--abs-tol``: one number (for a single signal compared), or
    ``F=3,x=1e-4``, one per signal in its own unit."""
    if "=" not in text:
        return NON_NEGATIVE(text)
    values = {}
    for part in text.split(","):
        name, sep, value = part.partition("=")
        if not sep or not name.strip():
            raise argparse.ArgumentTypeError(
                f"{part.strip()!r}: expected NAME=VALUE, e.g. F=3,x=1e-4")
        values[name.strip()] = NON_NEGATIVE(value.strip())
    return values


def mapping(text):
    """``--map OURS=THEIRS``."""
    ours, sep, theirs = text.partition("=")
    if not sep or not ours.strip() or not theirs.strip():
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected OURS=THEIRS, e.g. F=damper_force")
    return ours.strip(), theirs.strip()


def run_of(args):
    """The scenario to compare with: ``--scenario``, else the options of
    ``simulate`` or, with ``--waveform``, of ``track``."""
    loop_only = [o for o, v in (("--gain-b", args.gain_b),
                                ("--gain-g", args.gain_g),
                                ("--period", args.period)) if v is not None]
    if args.scenario is not None:
        from mrdamper.studies.scenarios import by_name
        known = by_name()
        if args.scenario not in known:
            raise CommandError(
                f"argument --scenario: no scenario {args.scenario!r}; "
                f"mrdamper compare --list-scenarios prints their names")
        return known[args.scenario]
    if args.waveform is None:
        if loop_only:
            raise CommandError(f"argument {loop_only[0]}: needs --waveform "
                               f"(a force-tracking run)")
        from mrdamper.cli.commands.simulate import scenario_of
        return scenario_of(args)
    if args.current is not None or args.current_profile is not None:
        raise CommandError("argument --current: not with --waveform (the "
                           "loop of Eq 3.1 commands the current)")
    from mrdamper.cli.commands.track import scenario_of
    return scenario_of(args, gain_b=args.gain_b, gain_g=args.gain_g)


def reference_rate(references):
    """The highest sampling rate among the reference's signals
    (samples/s)."""
    return max((len(s.t) - 1) / (s.t[-1] - s.t[0]) for s in references
               if len(s.t) > 1 and s.t[-1] > s.t[0])


def describe(result, duration):
    """The lines ``compare`` prints for one signal."""
    r = result
    first = ("never" if r.first_violation_time is None
             else f"first at t = {r.first_violation_time:.6g} s")
    line = (f"{r.name:>6s} vs {r.reference_name!r}: {r.status.upper():6s} "
            f"max |difference| {r.max_abs_difference:.4g} at t = "
            f"{r.time_of_max:.6g} s; out of tolerance {first} "
            f"({100 * r.fraction_out:.2f} % of {r.points} points); RMS "
            f"difference {r.rms_difference:.4g}; abs_tol {r.abs_tol:.3g}")
    window = (f"         compared over t in [{r.window[0]:.6g}, "
              f"{r.window[1]:.6g}] s")
    if r.reason is not None:
        window += f": OUT because {r.reason}"
    elif r.covers < 1 - 1e-9:
        window += (f": the reference covers {100 * r.covers:.0f} % of the "
                   f"run's {duration:g} s, and only that part is compared")
    return [line, window]


def span_warnings(path, pairs, duration):
    """Warnings, one per time span, for the reference signals of
    ``pairs`` whose time does not match the run's [0, duration] s: one
    that does not cover the run, or that runs on past twice its end (a
    time in ms read as s)."""
    spans = {}
    for name, s in pairs:
        spans.setdefault((float(s.t[0]), float(s.t[-1])), []).append(name)
    lines = []
    for (start, stop), names in spans.items():
        which = f"{path}: the time of {', '.join(names)}"
        if stop > 2 * duration:
            lines.append(
                f"warning: {which} runs to {stop:g} s, the run to "
                f"{duration:g} s; if the file's time is in ms, give its "
                f"unit (an SDI CSV time column's 'Unit: ms'), or set "
                f"--duration")
        elif stop < duration * (1 - 1e-9) or start > 1e-9 * duration:
            lines.append(
                f"warning: {which} spans [{start:g}, {stop:g}] s, the run "
                f"[0, {duration:g}] s; only the common part is compared")
    return lines


def run_names(scenario, chosen, names=None):
    """The signals the run of ``scenario`` will have (its diagram's
    outputs, then its inputs; ``names`` when they are known already), or
    ``chosen`` (``--signals``) after checking each is one."""
    if names is None:
        from mrdamper.engine.runs import scenario_diagram
        diagram = scenario_diagram(scenario)
        outputs = list(diagram.output_labels)
        names = outputs + [s for s in diagram.input_labels
                           if s not in outputs]
    if not chosen:
        return names
    unknown = [n for n in chosen if n not in names]
    if unknown:
        raise CommandError(f"argument --signals: {unknown[0]!r} is not a "
                           f"signal of the run (it has {', '.join(names)})")
    return list(chosen)


def run(args):
    if args.list_scenarios:
        from mrdamper.studies.scenarios import by_name
        for name in by_name():
            print(name)
        return 0
    if args.reference is None:
        raise CommandError("argument --reference: required (the MATLAB or "
                           "Simulink export to compare with)")
    check_output("--out", args.out, folder=True)
    from mrdamper.files.comparison import Tolerances
    from mrdamper.files.readers import read_reference
    tolerances = Tolerances(args.abs_tol, args.rel_tol, args.time_tol,
                            args.min_coverage / 100)
    scenario = run_of(args)
    from mrdamper.files.fmu import is_fmu
    if is_fmu(args.reference):
        return run_fmu_reference(args, scenario, tolerances)
    reading = []
    references = read_reference(args.reference, columns=args.columns,
                                variables=args.variable, notes=reading)
    from mrdamper.files.comparison import planned
    names = run_names(scenario, args.signals)
    pairs = planned(names, references, tolerances, dict(args.map or ()),
                    span=(0.0, scenario.duration))
    if args.samples_per_second is None and args.scenario is None:
        # the run's output times on the reference's grid, so the aligned
        # points are the reference's samples, not interpolations of it
        from dataclasses import replace
        scenario = replace(scenario,
                           samples_per_second=reference_rate(references))
    check_run_memory(args, scenario)
    # every check passed: what reading found, then the run
    for line in reading + span_warnings(args.reference, pairs,
                                        scenario.duration):
        print(line, file=sys.stderr)
    print_notes(args)
    from mrdamper.engine.runs import run as simulate_run
    from mrdamper.files.comparison import run_signals
    signals = run_signals(simulate_run(scenario))
    signals = {n: signals[n] for n in names}
    return report(args, scenario, signals, references, tolerances,
                  dict(args.map or ()))


def check_run_memory(args, scenario):
    """Refuse a run whose output would not fit in memory, before it runs
    (:func:`mrdamper.cli.commands.common.check_memory`)."""
    from mrdamper.cli.commands.common import RUN_BYTES_PER_ROW, check_memory
    check_memory(args, int(round(scenario.duration
                                 * scenario.samples_per_second)) + 1,
                 scenario.duration, RUN_BYTES_PER_ROW["compare"])


def run_fmu_reference(args, scenario, tolerances):
    """``compare --reference model.fmu``: the FMU run under our run's
    inputs (:mod:`mrdamper.files.fmu`), every check made before either
    runs, then compared as a file's signals are."""
    import numpy as np
    from mrdamper.engine.runs import DAMPERS
    from mrdamper.files.comparison import Signal, planned, run_signals
    from mrdamper.files.fmu import fmu_drive, read_fmu, run_fmu
    for option, value in (("--columns", args.columns),
                          ("--variable", args.variable)):
        if value:
            raise CommandError(f"argument {option}: for a MAT or CSV "
                               f"reference, not an FMU")
    fmu = read_fmu(args.reference)
    everything = run_names(scenario, None)
    names = run_names(scenario, args.signals, everything)
    mapping = dict(args.map or ())
    inputs = {theirs.lower() for theirs in fmu.inputs}
    to_inputs = {o: t for o, t in mapping.items() if t.lower() in inputs}
    to_outputs = {o: t for o, t in mapping.items() if o not in to_inputs}
    needed = [s for s in DAMPERS[scenario.model]().input_labels
              if s in everything]
    drive = fmu_drive(fmu, everything, needed, to_inputs)
    span = np.array([0.0, scenario.duration])
    planned(names, [Signal(n, span, np.zeros(2), u, f"{fmu.path}:{n}")
                    for n, u in fmu.outputs.items()],
            tolerances, to_outputs, span=(0.0, scenario.duration))
    check_run_memory(args, scenario)
    print_notes(args)
    print(f"{args.reference}: {fmu.interface}, inputs "
          + ", ".join(f"{t} <- {o}" for t, (o, _) in drive.items())
          + f"; outputs {', '.join(fmu.outputs)}", file=sys.stderr)
    from mrdamper.engine.runs import run as simulate_run
    response = simulate_run(scenario)
    every = run_signals(response)
    references = run_fmu(fmu, response.time,
                         {n: s.values for n, s in every.items()}, drive,
                         tolerance=scenario.solver.rtol)
    signals = {n: every[n] for n in names}
    return report(args, scenario, signals, references, tolerances,
                  to_outputs)


def report(args, scenario, signals, references, tolerances, mapping):
    """Compare, write the folder, print the verdicts; the exit status."""
    from mrdamper.files.comparison import compare
    comparison = compare(signals, references, tolerances, mapping,
                         reference=str(args.reference), run=scenario.name)
    from mrdamper.files.staging import staged_directory
    from mrdamper.reports.comparison import write_comparison
    # all of the output or none of it: built beside DIR, then moved in
    with staged_directory(args.out, OUTPUTS) as build:
        write_comparison(build, comparison, json_only=args.json_only)
    out = args.out
    written = ("compare.json" if args.json_only else
               "compare.json, compare.html, compare.pdf, compare.rrd, "
               "figures/")
    for compared in comparison.signals:
        for line in describe(compared.result, scenario.duration):
            print(line)
    print(f"{comparison.status}: {len(comparison.signals)} signal"
          f"{'s' if len(comparison.signals) != 1 else ''} compared "
          f"(rel_tol {tolerances.rel_tol:g}, abs_tol {tolerances.given()}"
          f", time_tol {tolerances.time_tol:g} s); wrote {out}/{written}",
          file=sys.stdout)
    return 0 if comparison.status == "within" else 1


def add(sub):
    parser = sub.add_parser(
        "compare", help="compare a run with a MATLAB/Simulink export "
                        "(SDI's tolerance rules)",
        description="Compare a run of this project with a MATLAB or "
                    "Simulink export (MAT v4/v6/v7/v7.3 with a Structure "
                    "With Time, an Array, a To File matrix or a workspace "
                    "save; or Simulink "
                    "Data Inspector's CSV), signal by signal, as Simulink "
                    "Data Inspector does. " + TOLERANCE_HELP + " Exit status "
                    "0: every matched signal within tolerance; 1: one is "
                    "not; 2: bad input.",
        epilog="examples:\n"
               "  mrdamper compare --reference out.mat --model bw "
               "--current 0@0,3@2 --duration 5\n"
               "  mrdamper compare --reference sdi.csv --scenario "
               "table_4_1/current_2A --time-tol 0.005\n"
               "  mrdamper compare --list-scenarios")
    parser.add_argument("--reference", metavar="FILE",
                        help="the export to compare with (the format is "
                             "read from the file's content), or an FMU "
                             "(model.fmu) run under the run's inputs, "
                             "which --map pairs with its inputs by name")
    parser.add_argument("--scenario", metavar="NAME",
                        help="compare with this run of reproduce (instead "
                             "of the run the options describe)")
    parser.add_argument("--list-scenarios", action="store_true",
                        help="print the names --scenario takes and exit")
    parser.add_argument("--columns", metavar="t,x,F",
                        type=lambda text: [c.strip() for c in text.split(",")],
                        help="names of an Array export's columns, time "
                             "first")
    parser.add_argument("--variable", action="append", metavar="NAME",
                        help="read only this variable of a MAT file "
                             "(repeatable; with the time beside it): a "
                             "workspace save's vector, an Array or To File "
                             "matrix (name its columns with --columns), or "
                             "a Structure With Time; the others are ignored "
                             "and need no common time")
    parser.add_argument("--signals", metavar="F,x",
                        type=lambda text: [c.strip() for c in text.split(",")],
                        help="compare only these signals of the run "
                             "(default: every one the reference matches)")
    parser.add_argument("--map", action="append", type=mapping,
                        metavar="OURS=THEIRS",
                        help="pair our signal OURS with the reference's "
                             "THEIRS (repeatable; otherwise signals are "
                             "matched by name, case-insensitively)")
    parser.add_argument("--abs-tol", type=per_signal, default=None,
                        metavar="F=3,x=1e-4",
                        help="absolute tolerance of each signal, in its "
                             "unit (the run's: N, m, m/s, A); one bare "
                             "number only when one signal is compared "
                             "(default: 1e-3 times the reference's peak "
                             "|value|, per signal)")
    parser.add_argument("--min-coverage", type=PERCENT, default=90.0,
                        metavar="PERCENT",
                        help="a reference that covers less of the run's "
                             "time than this is out, with the reason "
                             "(default: 90)")
    parser.add_argument("--rel-tol", type=NON_NEGATIVE, default=1e-3,
                        help="relative tolerance")
    parser.add_argument("--time-tol", type=NON_NEGATIVE, default=0.0,
                        help="time tolerance tau, s")
    parser.add_argument("--out", default="compare-out", metavar="DIR",
                        help="output folder (compare.json, compare.html, "
                             "compare.pdf, compare.rrd, figures/)")
    parser.add_argument("--json-only", action="store_true",
                        help="write compare.json alone, without the "
                             "figures, the page, the PDF and the Rerun "
                             "recording (for scripts and CI: the verdicts "
                             "in a fraction of the time)")
    add_model_option(parser)
    add_params_option(parser)
    add_excitation_options(parser)
    add_current_options(parser)
    add_duration_option(parser)
    parser.add_argument(
        "--samples-per-second", type=POSITIVE, default=None, metavar="RATE",
        help="the run's output rate (default: the reference's sampling "
             "rate, so that the aligned points are its samples; with "
             "--scenario, the scenario's)")
    add_controller_options(parser, with_gains=True, required=False)
    parser.set_defaults(func=run)
