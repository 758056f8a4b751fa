"""What the subcommands share: output paths checked before anything runs,
the model keys, parameter files."""

import os
import sys
from pathlib import Path

from mrdamper.constants.choices import MOTION_FILTERS
from mrdamper.constants.errors import CommandError
from mrdamper.files.staging import available_memory  # noqa: F401  (used below)
from mrdamper.cli.options import POSITIVE
from mrdamper.constants.thesis import TABLE_3_1

#: ``--csv -`` and the like: standard output.
STDOUT = "-"


def model_choices():
    """The model keys (``bw``, ``mbw``), without importing the diagrams."""
    return sorted(TABLE_3_1)


def check_output(option, path, folder=False, stdout=False):
    """Raise :class:`CommandError` unless ``path`` can be written as the
    output of ``option``: its folder exists and is a folder, and ``path``
    is not a folder (or, with ``folder``, not a file), and a file can be
    created in its folder (:func:`probe_folder`). ``-`` is standard output
    where ``stdout`` allows it. Nothing is left behind."""
    if path is None:
        return
    if path == STDOUT:
        if stdout:
            return
        raise CommandError(f"argument {option}: '-' (standard output) is not "
                           f"possible here; give a file name")
    target = Path(path)
    if str(path) == "":
        raise CommandError(f"argument {option}: empty path")
    if target.is_dir() and not folder:
        raise CommandError(f"argument {option}: {path} is a folder; expected "
                           f"a file name")
    if folder and target.exists() and not target.is_dir():
        raise CommandError(f"argument {option}: {path} is a file; expected "
                           f"a folder")
    parent = target.parent if str(target.parent) else Path(".")
    for above in [parent, *parent.parents]:
        if above.exists():
            if not above.is_dir():
                raise CommandError(f"argument {option}: {above} is a file, so "
                                   f"{path} cannot be written")
            break
    if not parent.is_dir():
        raise CommandError(f"argument {option}: folder {parent} does not "
                           f"exist (create it first)")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise CommandError(f"argument {option}: cannot write in folder "
                           f"{parent}")
    probe_folder(option, parent)


def probe_folder(option, folder):
    """Raise :class:`CommandError` unless a file can be created in
    ``folder``: a probe file made there and removed again (the permission
    bits do not tell, for root, or on /proc or a read-only mount)."""
    import tempfile
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".mrdamper-probe-"):
            pass
    except OSError as err:
        raise CommandError(f"argument {option}: cannot write in folder "
                           f"{folder}: {err.strerror or err}") from None


# -- inputs ------------------------------------------------------------------

def add_excitation_options(parser):
    """The excitation's options, the same on every command that simulates:
    a sine (or a sum of sines), a triangle, or a recorded motion."""
    from mrdamper.cli.options import number_list
    from mrdamper.constants.thesis import EXCITATION, STROKE_M
    group = parser.add_argument_group(
        "excitation (x = sum of X_k sin(omega_k t + phi_k) by default)")
    group.add_argument("--excitation", choices=["sine", "triangle"],
                       default=None,
                       help="shape of the piston motion (default: sine)")
    group.add_argument(
        "--amplitude", type=number_list(0.0, False, "finite numbers >= 0"),
        default=None, metavar="X[,X...]",
        help=f"displacement amplitude X, m (default {EXCITATION['X']:g}); "
             f"several, comma-separated, with as many --omega: a sum of "
             f"sines; the stroke is +-{STROKE_M:g} m")
    group.add_argument(
        "--omega", type=number_list(0.0, True, "finite numbers > 0"),
        default=None, metavar="W[,W...]",
        help=f"angular frequency, rad/s (default {EXCITATION['omega']:g})")
    group.add_argument(
        "--phase", type=number_list(), default=None, metavar="P[,P...]",
        help="phase of each sine, rad (default 0)")
    group.add_argument("--motion", metavar="FILE",
                       help="a recorded motion instead: a CSV file with "
                            "columns t (s), x (m) and optionally xdot (m/s; "
                            "else derived from x by --motion-filter), units "
                            "in the header; or a MAT file with those "
                            "variables in SI, the time t or tout")
    group.add_argument(
        "--motion-filter", choices=MOTION_FILTERS, default=None,
        help="how xdot is derived from a --motion that gives x only: the "
             "derivative of a smoothing spline whose smoothing follows the "
             "noise estimated on x (smoothing, the default), or of the "
             "cubic spline through every sample (interpolating, for a "
             "clean record); the noise estimate and the count of velocity "
             "reversals are printed")


def excitation_of(args, hint=""):
    """The :class:`mrdamper.files.inputs.Excitation` of the options, or None
    for
    the thesis's x = sin(t) m; checked against the stroke (``hint`` is
    added to that message)."""
    from mrdamper.files.inputs import Excitation, check_stroke, read_motion
    from mrdamper.constants.thesis import EXCITATION
    shape = [o for o, v in (("--excitation", args.excitation),
                            ("--amplitude", args.amplitude),
                            ("--omega", args.omega), ("--phase", args.phase))
             if v is not None]
    motion_filter = getattr(args, "motion_filter", None)
    if args.motion is None and motion_filter is not None:
        raise CommandError("argument --motion-filter: needs --motion (it "
                           "derives a recorded motion's velocity)")
    if args.motion is not None:
        if shape:
            raise CommandError(f"argument --motion: not allowed with "
                               f"{shape[0]} (the motion is the recording's)")
        excitation = read_file("--motion", read_motion, args.motion,
                               motion_filter or MOTION_FILTERS[0])
        notes = list(excitation.recording.notes)
        if motion_filter is not None and not any(
                "--motion-filter" in n for n in notes):
            notes.append(f"{args.motion} gives xdot; --motion-filter is not "
                         f"used")
        args.input_notes = notes
        return excitation
    if not shape:
        return None
    amplitudes = args.amplitude or (EXCITATION["X"],)
    omegas = args.omega or (EXCITATION["omega"],)
    if len(amplitudes) == 1 and len(omegas) > 1:
        amplitudes = amplitudes * len(omegas)
    if len(omegas) == 1 and len(amplitudes) > 1:
        omegas = omegas * len(amplitudes)
    phases = args.phase or ()
    if len(amplitudes) != len(omegas) or (phases and
                                          len(phases) != len(omegas)):
        raise CommandError(
            f"argument --amplitude: {len(amplitudes)} amplitudes, "
            f"{len(omegas)} angular frequencies"
            + (f" and {len(phases)} phases" if phases else "")
            + "; a sum of sines needs as many of each")
    kind = args.excitation or "sine"
    if kind == "triangle" and (len(omegas) > 1 or phases):
        raise CommandError("argument --excitation: a triangle has one "
                           "--amplitude and one --omega, and no --phase")
    excitation = Excitation(kind, tuple(amplitudes), tuple(omegas),
                            tuple(phases))
    problem = check_stroke(excitation)
    if problem:
        raise CommandError(f"argument --amplitude: {problem}{hint}")
    return excitation


def print_notes(args):
    """Print what reading the inputs found (how a motion's velocity was
    derived, warnings), once every check has passed and the work starts:
    a refused request stays one line."""
    for note in getattr(args, "input_notes", ()):
        print(f"mrdamper {args.command}: {note}", file=sys.stderr)
    args.input_notes = []


def check_motion_covers(excitation, duration):
    """Refuse a run a recorded motion does not cover, from t = 0 to
    ``duration``: outside its samples the playback would hold x and xdot,
    a motion that is not one."""
    if excitation is None or excitation.kind != "motion":
        return
    t = excitation.recording.t
    if t[0] > 1e-9:
        raise CommandError(
            f"argument --motion: {excitation.recording.source}: the first "
            f"sample is at t = {t[0]:g} s; the run starts at 0 (shift the "
            f"times so that the motion starts at 0)")
    if duration > t[-1] + 1e-9:
        raise CommandError(
            f"argument --duration: {duration:g} s is beyond the end of the "
            f"--motion recording, {t[-1]:g} s")


def check_profile_covers(current, duration, option="--current-profile"):
    """Refuse a recorded current profile that does not cover the run,
    from t = 0 to ``duration``: before its first sample the command would
    be made up, after its last it would be held as no recording says."""
    if current is None or not current.recorded:
        return
    first, last = current.times[0], current.times[-1]
    if first > 1e-9:
        raise CommandError(
            f"argument {option}: its first sample is at t = {first:g} s; "
            f"the run starts at 0 (add a sample at t = 0)")
    if duration > last + 1e-9:
        raise CommandError(
            f"argument {option}: its last sample is at t = {last:g} s, "
            f"before the run's end at {duration:g} s (add a sample at the "
            f"end, or shorten --duration)")


def read_file(option, reader, *args):
    """``reader(*args)``, a file's error named as ``option``'s."""
    from mrdamper.files.recordings import RecordingError
    try:
        return reader(*args)
    except RecordingError as err:
        raise CommandError(f"argument {option}: {err}") from None


def add_params_option(parser, model_option="--model"):
    parser.add_argument(
        "--params", metavar="FILE.json|spencer1997",
        help="the damper's parameters from this JSON file ({\"model\": ..., "
             "\"params\": {...}}, as identify writes it; any subset, the "
             f"rest Table 3.1's), or spencer1997, Spencer et al. 1997's "
             f"published set for the damper of the measured records "
             f"(commanded in V); its model is used unless {model_option} is "
             f"given")


def add_model_option(parser, what="damper model"):
    parser.add_argument(
        "--model", choices=model_choices(), default=None,
        help=f"{what}: bw Bouc-Wen (Fig 3.11), mbw modified (Fig 3.19) "
             f"(default: the --params file's model, else bw)")


def model_and_params(args):
    """(model, parameter overrides) of ``--model`` and ``--params``."""
    if not args.params:
        return args.model or "bw", {}
    from mrdamper.files.paramfiles import read_params
    return read_params(args.params, args.model)


def add_duration_option(parser):
    """``--duration``: the simulated time, default 10 s or a recorded
    motion's length."""
    from mrdamper.constants.thesis import DURATION_S
    parser.add_argument("--duration", type=POSITIVE, default=None,
                        help=f"simulated time, s (default {DURATION_S:g}, "
                             f"or the --motion recording's length, else "
                             f"the --current-profile's)")


def add_hold_option(parser, help_text, default="zoh"):
    """``--current-hold``: how a recorded current is played back."""
    from mrdamper.constants.choices import CURRENT_HOLDS
    parser.add_argument("--current-hold", choices=CURRENT_HOLDS,
                        default=default, help=help_text)


def add_backend_option(parser):
    """``--backend``: which code integrates the runs
    (:mod:`mrdamper.engine.backends`)."""
    from mrdamper.constants.choices import BACKENDS
    parser.add_argument(
        "--backend", choices=BACKENDS, default=None,
        help="integrate with the diagrams generated as compiled code inside "
             "a compiled integrator (compiled, numba: the default where "
             "numba imports) or with SciPy (python)")


def add_rate_option(parser):
    parser.add_argument(
        "--samples-per-second", type=POSITIVE, default=None,
        metavar="RATE",
        help="output rate (default: at least 1000, and 200 per period of "
             "the fastest excitation)")


# -- outputs -----------------------------------------------------------------

def add_output_options(parser, columns):
    parser.add_argument("--csv", metavar="FILE",
                        help=f"write {columns} to this file, '-' for "
                             f"standard output")
    parser.add_argument("--rrd", metavar="FILE",
                        help="write the run's traces to this Rerun file")
    add_viewer_options(parser)
    parser.add_argument("--mat", metavar="FILE.mat",
                        help="write the run to this MAT file (v7), as "
                             "Simulink's Structure With Time (time, "
                             "signals.values, .label, .blockName, "
                             ".dimensions, .units)")
    parser.add_argument("--sdi-csv", metavar="FILE.csv",
                        help="write the run to this CSV file in the layout "
                             "Simulink Data Inspector imports (a time "
                             "column, Unit: and Interp: rows)")
    parser.add_argument("--max-output-mb", type=POSITIVE, default=1024.0,
                        metavar="MB",
                        help="refuse a run whose CSV, Rerun, MAT or SDI CSV "
                             "file would be larger than this")


def viewer_url(text):
    """``--connect URL``: the form of a Rerun viewer's address."""
    import argparse
    from mrdamper.reports.live import check_url
    try:
        return check_url(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def add_viewer_options(parser):
    """``--spawn`` and ``--connect``: the run streamed to a Rerun viewer as
    it is computed, with the traces of ``--rrd`` and their blueprint."""
    from mrdamper.cli.options import integer
    from mrdamper.reports.live import DEFAULT_PORT, DEFAULT_URL
    parser.add_argument(
        "--spawn", nargs="?", const=DEFAULT_PORT, default=None,
        type=integer(1, "a port number in [1, 65535]", 65535),
        metavar="PORT",
        help=f"start a Rerun viewer (the rerun executable on PATH, as "
             f"rerun.spawn does) listening on PORT (default {DEFAULT_PORT}; "
             f"one already there is used) and stream the run to it as it "
             f"is computed, with the --rrd file's views")
    parser.add_argument(
        "--connect", nargs="?", const=DEFAULT_URL, default=None,
        type=viewer_url, metavar="URL",
        help=f"stream the run as it is computed to the Rerun viewer "
             f"already running at URL (default {DEFAULT_URL}); with --rrd, "
             f"the file is written too")


def viewers_of(args):
    """The URLs of the viewers of ``--spawn`` and ``--connect``, each
    reachable (a spawned one started) or :class:`CommandError`: call it
    when the inputs are checked, before the run."""
    from mrdamper.constants.errors import ViewerError
    from mrdamper.reports import live
    urls = []
    if getattr(args, "connect", None) or getattr(args, "spawn", None):
        live.quiet_connection_log()
    if getattr(args, "connect", None):
        problem = live.reachable(args.connect)
        if problem is not None:
            raise CommandError(f"argument --connect: no Rerun viewer at "
                               f"{args.connect}: {problem} (start one with "
                               f"'rerun', or give --spawn)")
        urls.append(args.connect)
    if getattr(args, "spawn", None):
        try:
            urls.append(live.spawn(args.spawn))
        except ViewerError as err:
            raise CommandError(f"argument --spawn: {err}") from None
    return list(dict.fromkeys(urls))


def print_viewers(urls, lost, report):
    """The line that names the viewers fed, or the error of viewers that
    stopped receiving the run (raised after the files are complete)."""
    if not urls:
        return
    if lost is not None:
        from mrdamper.reports.live import lost_viewer
        raise lost_viewer(urls, lost)
    print(f"streamed the run to the Rerun viewer at "
          f"{', '.join(urls)}", file=report)


def check_outputs(args):
    """The output options, checked before anything runs."""
    check_output("--csv", args.csv, stdout=True)
    given = [("--csv", args.csv)]
    for option, path in (("--rrd", args.rrd), ("--mat", args.mat),
                         ("--sdi-csv", args.sdi_csv)):
        check_output(option, path)
        for other, earlier in given:
            if path is not None and earlier is not None and (
                    path == earlier or _same_file(path, earlier)):
                raise CommandError(f"argument {option}: the same file as "
                                   f"{other}")
        given.append((option, path))


def print_exports(args, report):
    """The lines that name the MATLAB and SDI files written."""
    if args.mat:
        print(f"wrote {args.mat} (in MATLAB: load('{args.mat}'))",
              file=report)
    if args.sdi_csv:
        print(f"wrote {args.sdi_csv} (in MATLAB: Simulink.sdi.createRun("
              f"'run', 'file', '{args.sdi_csv}'))", file=report)


def _same_file(a, b):
    """Whether paths ``a`` and ``b`` name one file (``run.mat`` and
    ``./run.mat``); standard output is no file."""
    if STDOUT in (a, b):
        return False
    return Path(a).resolve() == Path(b).resolve()


#: Estimated bytes of one value in the CSV (``%.10g`` and a separator) and
#: in the Rerun file (a scalar with its time, and the force-velocity and
#: force-displacement curves), measured on ``simulate --duration 2000``
#: (9.2 and 24 bytes).
CSV_BYTES_PER_VALUE = 10
RRD_BYTES_PER_VALUE = 25

#: The same for the MAT file (a double before compression; compressed, 3.6
#: to 3.8 bytes) and the SDI CSV (the shortest digits that read back as the
#: same double, and a separator: 13.4 to 13.5 bytes), measured on
#: ``simulate --duration 100`` and ``--duration 1000 --current 2``.
MAT_BYTES_PER_VALUE = 8
SDI_CSV_BYTES_PER_VALUE = 14

#: The MAT file is written from the whole run in memory: the run's values
#: (8 bytes each), then the file's uncompressed and compressed bytes, about
#: three times the values in all (``simulate --duration 1000 --mat``: 56 MB
#: of values, 166 MB more at the peak than without --mat).
MAT_MEMORY_FACTOR = 3


#: Bytes of memory per output time of a run, by command: the growth of
#: the peak resident memory from 10^6 to 4 x 10^6 output times, without an
#: output file, measured on the 2-core machine (simulate 105, ride 35,
#: track 327 as it holds its run for the score, compare 925 as it holds,
#: aligns and draws its run), a fifth added; a sweep's worker holds one
#: point's run as simulate does.
RUN_BYTES_PER_ROW = {"simulate": 126, "ride": 42, "track": 392,
                     "compare": 1110, "sweep": 126}


def check_memory(args, rows, duration, per_row):
    """Refuse, before the run, one whose ``rows`` output times would not
    fit in the memory available at ``per_row`` bytes each
    (:func:`available_memory`: the machine's, a ``ulimit -v`` cap, a
    control group's), naming ``--samples-per-second`` and the highest
    rate that fits over ``duration``."""
    need = rows * per_row
    free = available_memory()
    if free is None or need <= free:
        return
    rate = getattr(args, "samples_per_second", None)
    highest = free / per_row / duration
    given = (f"{rate:g} per second over {duration:g} s" if rate else
             f"{duration:g} s at the default rate")
    raise CommandError(
        f"argument --samples-per-second: {given} is {rows:,} output times, "
        f"about {need / 1e6:,.0f} MB in memory, more than the "
        f"{free / 1e6:,.0f} MB available; at most {highest:,.0f} per second "
        f"over {duration:g} s (or a shorter --duration)")


def check_size(args, rows, columns, duration=None, command=None):
    """Refuse, before the run, an output larger than ``--max-output-mb``,
    with the size it would have, a MAT file whose run would not fit in the
    memory available, and then a run whose output times would not
    (:func:`check_memory` at ``command``'s :data:`RUN_BYTES_PER_ROW`,
    given the run's ``duration``)."""
    limit = args.max_output_mb * 1e6
    for option, path, per_value in (
            ("--csv", args.csv, CSV_BYTES_PER_VALUE),
            ("--rrd", args.rrd, RRD_BYTES_PER_VALUE),
            ("--mat", args.mat, MAT_BYTES_PER_VALUE),
            ("--sdi-csv", args.sdi_csv, SDI_CSV_BYTES_PER_VALUE)):
        size = rows * columns * per_value
        if path is not None and size > limit:
            raise CommandError(
                f"argument {option}: the output would be about "
                f"{size / 1e6:,.0f} MB ({rows:,} rows of {columns} signals), "
                f"more than --max-output-mb {args.max_output_mb:g}; shorten "
                f"--duration, lower --samples-per-second or raise "
                f"--max-output-mb")
    if args.mat is not None:
        from mrdamper.files.exports import MAT_V7_VARIABLE_BYTES
        size = rows * columns * MAT_BYTES_PER_VALUE
        if size >= MAT_V7_VARIABLE_BYTES:
            raise CommandError(
                f"argument --mat: the run would be about {size / 1e6:,.0f} "
                f"MB of values ({rows:,} rows of {columns} signals); a MAT "
                f"v7 file holds less than 2 GB per variable (MATLAB's "
                f"limit; beyond it needs v7.3); shorten --duration, lower "
                f"--samples-per-second or write --sdi-csv")
        need = size * MAT_MEMORY_FACTOR
        free = available_memory()
        if free is not None and need > free:
            raise CommandError(
                f"argument --mat: the MAT file is written from the whole run "
                f"in memory, about {need / 1e6:,.0f} MB ({rows:,} rows of "
                f"{columns} signals), more than the {free / 1e6:,.0f} MB "
                f"available; shorten --duration or lower "
                f"--samples-per-second (--csv and --sdi-csv are written as "
                f"the run proceeds)")
    if duration is not None:
        check_memory(args, rows, duration, RUN_BYTES_PER_ROW[command])


def run_progress(label, duration):
    """The progress of one long run (:class:`mrdamper.studies.progress.
    Progress`): the simulated time, a line every 2 s once the run has
    taken 3 s."""
    from mrdamper.studies.progress import Progress
    return Progress(label, duration, "s simulated", after_s=3.0, every_s=2.0)


def add_switching_options(parser, what):
    """``--switch-band`` and ``--switch-dwell``: how a latched switch
    changes state (:class:`mrdamper.engine.restarts.Switching`), for
    ``what`` (the switches of the command that latch)."""
    from mrdamper.cli.options import number
    group = parser.add_argument_group(
        "switching (a hard switch that slides stops the run as chattering; "
        "these go through it as a sampled or real controller would)")
    group.add_argument("--switch-band", type=number(0.0, False,
                                                    "a number >= 0"),
                       default=0.0, metavar="BAND",
                       help=f"switching hysteresis of {what}: it turns on "
                            f"where its signal rises through BAND above its "
                            f"level, off where it falls through BAND below "
                            f"(in the signal's units; default 0, exact)")
    group.add_argument("--switch-dwell", type=number(0.0, False,
                                                     "a number >= 0"),
                       default=0.0, metavar="S",
                       help=f"minimum dwell time of {what}, s: after a "
                            f"switch it holds for S (e.g. the controller's "
                            f"sample time), then takes the side its signal "
                            f"is on (default 0, none)")


def switching_of(args):
    """The :class:`mrdamper.engine.restarts.Switching` of the options."""
    from mrdamper.engine.restarts import Switching
    return Switching(band=args.switch_band, dwell=args.switch_dwell)

