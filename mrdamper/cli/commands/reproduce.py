"""``mrdamper reproduce``: every Chapter 4 result, the quarter-car study,
the traces and reports."""

from pathlib import Path

from mrdamper.cli.commands.common import check_output
from mrdamper.constants.errors import CommandError, InputError
from mrdamper.cli.options import POSITIVE
from mrdamper.constants.vehicle import DURATIONS_S


def check_ride_duration(seconds):
    """Refuse a ``--ride-duration`` the random road cannot have (longer
    than its playback grid allows), before anything runs."""
    from mrdamper.constants.iso8608 import N_HIGH
    from mrdamper.studies.ridestudy import road_for
    from mrdamper.studies.roads import MAX_SAMPLES, SAMPLES_PER_PERIOD
    from mrdamper.constants.vehicle import SPEED_M_PER_S
    try:
        road_for("C", seconds)
    except InputError:
        # the grid is SAMPLES_PER_PERIOD samples per period of the fastest
        # harmonic, N_HIGH v; rounded down to tens of seconds
        longest = 10 * int(MAX_SAMPLES / (SAMPLES_PER_PERIOD * N_HIGH
                                          * SPEED_M_PER_S) / 10)
        raise CommandError(
            f"argument --ride-duration: {seconds:g} s of random road at "
            f"{SPEED_M_PER_S:g} m/s needs more than {MAX_SAMPLES} playback "
            f"samples; expected at most about {longest} s") from None


def measured_models(text):
    """The models of ``--measured-models`` (``all``, ``none`` or a comma
    list), each checked."""
    from mrdamper.studies.measured import MODELS
    if text == "all":
        return MODELS
    if text == "none":
        return ()
    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in MODELS]
    if unknown or not names:
        named = ", ".join(unknown) or repr(text)
        raise CommandError(f"argument --measured-models: {named}: expected "
                           f"all, none or a comma list of "
                           f"{', '.join(MODELS)}")
    return tuple(m for m in MODELS if m in names)


def only_sections(text):
    """The sections of ``--only`` (a comma list of
    :data:`mrdamper.pipelines.sections.SECTIONS`), each checked, in the
    order the report holds them; every section without it."""
    from mrdamper.pipelines.sections import SECTIONS
    if text is None:
        return tuple(SECTIONS)
    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in SECTIONS]
    if unknown or not names:
        named = ", ".join(unknown) or repr(text)
        raise CommandError(f"argument --only: {named}: expected a comma "
                           f"list of the sections {', '.join(SECTIONS)}")
    return tuple(n for n in SECTIONS if n in names)


def check_cache():
    """Refuse a section cache that cannot be written, before anything
    runs (:func:`mrdamper.pipelines.sections.unwritable`)."""
    from mrdamper.pipelines.sections import unwritable
    problem = unwritable()
    if problem is not None:
        raise InputError(problem)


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
    check_ride_duration(args.ride_duration)
    models = measured_models(args.measured_models)
    chosen = only_sections(args.only)
    check_cache()
    from mrdamper.pipelines.reproduce import reproduce
    reproduce(args.out, reference=args.reference,
              ride_duration=args.ride_duration, backend=args.backend,
              measured_models=models, chosen=chosen, fresh=args.fresh)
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
    rep.add_argument("--ride-duration", metavar="S", type=POSITIVE,
                     default=DURATIONS_S["random"],
                     help="seconds of ISO 8608 road C in the report's "
                          "quarter-car study (the sweep takes min(60, "
                          "max(10, S)) s, the bump 5 s); a short study "
                          "is for tests")
    from mrdamper.models import registry
    rep.add_argument("--measured-models", metavar="LIST", default="all",
                     help="the models the section 'Against a measured "
                          "damper' fits to the measured record: all (the "
                          "default), none (the published anchors only), or "
                          "a comma list of mbw, bw, "
                          + ", ".join(registry()) + ", nn")
    from mrdamper.pipelines.sections import SECTIONS
    rep.add_argument("--only", metavar="SECTION[,SECTION]",
                     help="run these sections alone, and the report of "
                          "them: " + ", ".join(SECTIONS)
                          + " (default: every one)")
    rep.add_argument("--fresh", action="store_true",
                     help="run every section again, whatever the cache "
                          "holds, and cache it anew (by default a section "
                          "whose code, options and package versions are "
                          "unchanged is taken from $MRDAMPER_CACHE/"
                          "sections)")
    from mrdamper.cli.commands.common import add_backend_option
    add_backend_option(rep)
    rep.set_defaults(func=run)
