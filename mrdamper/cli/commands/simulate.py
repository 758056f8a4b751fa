"""``mrdamper simulate``: one damper model under any excitation and current."""

import sys

from mrdamper.cli.commands.common import (add_backend_option,
                                          add_duration_option, add_hold_option,
                                          run_progress, add_excitation_options,
                                          check_motion_covers,
                                          check_profile_covers,
                                          add_model_option, add_output_options,
                                          add_params_option, add_rate_option,
                                          check_outputs, check_size,
                                          print_notes, excitation_of,
                                          model_and_params, print_exports,
                                          print_viewers, read_file, viewers_of)
from mrdamper.constants.errors import CommandError
from mrdamper.cli.options import current_setting
from mrdamper.constants.thesis import DURATION_S, RATED_CURRENT_A

#: CSV columns of ``simulate``, by model.
COLUMNS = {"bw": ["t", "x", "xdot", "i", "u", "z", "F"],
           "mbw": ["t", "x", "xdot", "i", "u", "z", "y", "F"]}

#: The CSV columns of a model of :data:`mrdamper.engine.runs.DAMPERS`
#: beside the thesis's two: a force map has no hysteretic variable.
OTHER_COLUMNS = ["t", "x", "xdot", "i", "u", "F"]


def current_of(args):
    """(constant current or None, :class:`mrdamper.files.inputs.Current` or
    None) of ``--current`` and ``--current-profile``."""
    from mrdamper.files.inputs import Current, read_current
    if args.current_profile is not None:
        if args.current is not None:
            raise CommandError("argument --current-profile: not allowed with "
                               "--current")
        return None, read_file("--current-profile", read_current,
                               args.current_profile, args.current_hold)
    if isinstance(args.current, tuple):
        return None, Current.from_steps(args.current)
    return (0.0 if args.current is None else args.current), None


def check_command_unit(args):
    """Refuse a measured record's command voltage (``--current-profile
    RECORD``) for parameters that take a current, and the other way
    round; and a typed ``--current`` outside the range of the command the
    parameters take (0-2.25 V for a driver voltage)."""
    from mrdamper.constants.units import UNKNOWN_COMMAND
    from mrdamper.files.paramfiles import command_unit, refuse_varied_command
    params = command_unit(args.params) if args.params else "A"
    if params == UNKNOWN_COMMAND:
        # a passive damper: run at its one command, played as 0
        if args.current_profile is not None:
            refuse_varied_command(args.params, "--current-profile")
        if args.current is not None:
            refuse_varied_command(args.params, "--current")
        return
    if args.current_profile is None:
        if args.current is None:
            return
        from mrdamper.constants.validation import check_command
        for level in ([v for _, v in args.current]
                      if isinstance(args.current, tuple) else [args.current]):
            check_command("argument --current", level, params)
        return
    from mrdamper.files.inputs import command_unit_of
    profile = command_unit_of(args.current_profile)
    if profile != params:
        taken = (f"{args.params}'s parameters take" if args.params
                 else "Table 3.1's parameters take")
        raise CommandError(
            f"argument --current-profile: {args.current_profile}'s command "
            f"is in {profile}; {taken} a command in {params} (fit the model "
            f"to the record with identify, and give its --params)")


def scenario_of(args):
    """The run the options describe, every input checked."""
    from mrdamper.engine.simulation import Scenario
    model, params = model_and_params(args)
    excitation = excitation_of(args)
    level, current = current_of(args)
    check_command_unit(args)
    duration = args.duration
    if duration is None:
        duration = (float(excitation.recording.t[-1])
                    if excitation is not None and excitation.kind == "motion"
                    else float(current.times[-1])
                    if current is not None and current.recorded
                    and current.times[-1] > 0 else DURATION_S)
    check_motion_covers(excitation, duration)
    check_profile_covers(current, duration)
    scenario = Scenario(
        "simulate", model=model, duration=duration,
        inputs={} if level is None else {"i": level},
        samples_per_second=args.samples_per_second, params=params,
        excitation=excitation, current=current,
        backend=getattr(args, "backend", None))
    return scenario


def run(args):
    import numpy as np
    from mrdamper.engine.runs import scenario_diagram
    from mrdamper.engine.simulation import chunks, signal_values

    check_outputs(args)
    scenario = scenario_of(args)
    columns = COLUMNS.get(scenario.model, OTHER_COLUMNS)
    rows = int(round(scenario.duration * scenario.samples_per_second)) + 1
    check_size(args, rows, len(columns), scenario.duration, "simulate")
    print_notes(args)
    report = sys.stderr if args.csv == "-" else sys.stdout
    if args.params:
        from mrdamper.files.paramfiles import warn_outside_fit
        currents = ([scenario.inputs["i"]] if scenario.current is None
                    else list(scenario.current.values))
        warn_outside_fit(args.params, currents)
    diagram = scenario_diagram(scenario)
    urls = viewers_of(args)
    progress = run_progress("simulate", scenario.duration)
    peak, low, count = -np.inf, np.inf, 0
    outputs = _outputs(args, columns, scenario, urls)
    with outputs as (write_csv, log_rrd, exports):
        for chunk in chunks(diagram, scenario, progress=progress.at):
            force = chunk.outputs["F"]
            peak, low = max(peak, force.max()), min(low, force.min())
            count += len(chunk.time)
            if write_csv:
                write_csv(np.column_stack(
                    [chunk.time if c == "t" else signal_values(chunk, c)
                     for c in columns]))
            if log_rrd:
                log_rrd(chunk)
            for export in exports:
                export(chunk)
    print(f"{scenario.model}: {count} samples over {scenario.duration:g} s "
          f"({scenario.samples_per_second:g} per second), peak force "
          f"{peak:.2f} N, min {low:.2f} N", file=report)
    if args.csv and args.csv != "-":
        print(f"wrote {args.csv}", file=report)
    if args.rrd:
        print(f"wrote {args.rrd} (open it with: rerun {args.rrd})",
              file=report)
    print_exports(args, report)
    print_viewers(urls, outputs.stream and outputs.stream.lost, report)
    return 0


class _outputs:
    """The writers of a run (CSV, Rerun file and viewers, SDI CSV, MAT),
    all complete or none: yields the CSV writer, the Rerun logger and the
    list of export writers, each called with every chunk."""

    def __init__(self, args, columns, scenario, urls=()):
        import contextlib
        self.stack = contextlib.ExitStack()
        self.args, self.columns, self.scenario = args, columns, scenario
        self.urls, self.stream = urls, None

    def __enter__(self):
        from mrdamper.files.staging import csv_rows
        write_csv = log_rrd = None
        if self.args.csv:
            write_csv = self.stack.enter_context(
                csv_rows(self.args.csv, self.columns))
        if self.args.rrd or self.urls:
            from mrdamper.reports.traces.stream import RunStream
            self.stream = self.stack.enter_context(RunStream(
                self.args.rrd, self.scenario.name,
                title=f"mrdamper simulate --model {self.scenario.model}",
                urls=self.urls))
            log_rrd = self.stream.log
        exports = []
        if self.args.sdi_csv:
            from mrdamper.files.exports import sdi_csv_writer
            exports.append(self.stack.enter_context(
                sdi_csv_writer(self.args.sdi_csv)))
        if self.args.mat:
            # entered last, so it is written first when the run is done;
            # if it fails, the other files are not kept either
            from mrdamper.files.exports import mat_writer
            exports.append(self.stack.enter_context(
                mat_writer(self.args.mat, self.scenario.name)))
        return write_csv, log_rrd, exports

    def __exit__(self, *error):
        return self.stack.__exit__(*error)


def add(sub):
    sim = sub.add_parser(
        "simulate", help="simulate one damper model",
        description="Simulate one damper model (Fig 3.11 or 3.19) under an "
                    "excitation and a commanded current.",
        epilog="examples:\n"
               "  mrdamper simulate --model bw --current 2 --csv run.csv\n"
               "  mrdamper simulate --amplitude 0.03,0.01 --omega 2,7 "
               "--current 0@0,2@1.5,5@3 --duration 4 --csv -\n"
               "  mrdamper simulate --motion motion.csv --current-profile "
               "current.csv --rrd run.rrd")
    add_model_option(sim)
    add_params_option(sim)
    add_excitation_options(sim)
    add_current_options(sim)
    add_duration_option(sim)
    add_rate_option(sim)
    add_backend_option(sim)
    add_output_options(sim, "t,x,xdot,i,u,z,F (y for mbw, before F)")
    sim.set_defaults(func=run)


def add_current_options(parser):
    """The commanded current's options (``simulate``, ``compare``)."""
    group = parser.add_argument_group("commanded current")
    group.add_argument(
        "--current", type=current_setting(RATED_CURRENT_A), default=None,
        metavar="A | A@T,A@T...",
        help=f"a constant current, A (default 0), or steps: A from time T "
             f"(s) on, e.g. 0@0,2@1.5,5@3; within [0, {RATED_CURRENT_A:g}] "
             f"A, the damper's rated current")
    group.add_argument("--current-profile", metavar="FILE",
                       help="a recorded current instead: columns t (s), i "
                            "(A); or t, v (V, a driver's command voltage, "
                            "for --params fitted to one); a CSV file, units "
                            "in the header, or a MAT file with those "
                            "variables in SI, the time t or tout")
    add_hold_option(group, "how the recorded current is played back "
                           "between samples: zoh holds each sample (as a "
                           "DAC or Simulink's From Workspace without "
                           "interpolation), linear interpolates")
