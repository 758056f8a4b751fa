"""``mrdamper reproduce``: every Chapter 4 result beside the thesis's
number, the identification, the quarter-car study and the measured damper,
each a section (:mod:`mrdamper.pipelines.sections`) taken from the cache
when nothing it depends on changed, and the report built from them."""

import json
from concurrent.futures import ThreadPoolExecutor
import sys
import tempfile
import time
from pathlib import Path

from mrdamper.studies import scenarios
from mrdamper.files.exports import write_matlab_folder
from mrdamper.files.staging import staged_directory, write_text
from mrdamper.pipelines import sections, thesis
from mrdamper.pipelines.sections import SECTIONS
from mrdamper.studies.identification.study import identification_results
from mrdamper.studies.measured import CAR_MODEL, car_damper
from mrdamper.studies.measured import MODELS as MEASURED_MODELS
from mrdamper.studies.measured import submit as submit_measured
from mrdamper.studies.progress import LineStream, Progress
from mrdamper.studies.ridestudy import (ROADS, VARIANTS, prepare_study,
                                        quarter_car_study)
from mrdamper.engine.simulation import DEFAULT_SOLVER
from mrdamper.studies.sweep import default_workers, process_pool
from mrdamper.constants.thesis import TRACKING
from mrdamper.constants.vehicle import DURATIONS_S
from mrdamper.reports.validation import write_measured_figures
from mrdamper.reports.figures import (DAMPER_FIGURES, QUARTER_CAR_FIGURES,
                                      force_figure, save_figure,
                                      tracking_figure)


def backend_entry(backend):
    """Which backend integrated the runs (:mod:`mrdamper.engine.backends`) and,
    for the compiled one, the integrator's settings for the default
    solver."""
    from mrdamper.engine import backends
    backend = backends.chosen(backend)
    entry = {"backend": backend}
    if backend == "compiled" and backends.compiled_engine() is None:
        method, rtol, atol, max_step = backends.native_solver(DEFAULT_SOLVER)
        entry["compiled_integrator"] = (
            f"{backends.NATIVE_METHOD}, rtol = {rtol:g}, atol = {atol:g}, "
            f"max_step = {max_step:g} s (the tolerances "
            f"{backends.NATIVE_TIGHTENING:g} times tighter)")
    return entry



def submit_study(executor, ride_duration, stream, backend=None,
                 measured=None):
    """Start the quarter-car study (:mod:`mrdamper.studies.ridestudy`, 33
    runs) on ``executor``, its measured damper's runs once ``measured()``
    gives the damper; returns a function that waits for it and gives (its
    results entry, its thinned responses)."""
    started = time.perf_counter()
    progress = Progress("quarter car", len(ROADS) * len(VARIANTS), "runs",
                        stream)
    seconds = []

    def finished(name, spent):
        seconds.append(spent)
        progress.advance(what=f"{name} in {spent:.1f} s", seconds=spent)
    collect = quarter_car_study(executor, ride_duration, finished=finished,
                                backend=backend, measured=measured)

    def collected():
        entry, responses = collect()
        roads = ", ".join(f"{key} {road['duration_s']:g} s"
                          for key, road in entry["roads"].items())
        print(f"quarter car: {progress.total} runs ({roads}), "
              f"{sum(seconds):.1f} s in the workers, done "
              f"{time.perf_counter() - started:.1f} s after its start",
              file=stream, flush=True)
        return entry, responses
    return collected


def quarter_car_figures(out_dir, entry, responses):
    """The quarter-car study's figures (:data:`mrdamper.reports.figures.
    QUARTER_CAR_FIGURES`), saved in ``out_dir/figures``; their entries of
    ``results["figures"]``."""
    figures = {}
    for key, (stem, builder) in QUARTER_CAR_FIGURES.items():
        paths = save_figure(builder(entry, responses), out_dir / "figures",
                            stem)
        figures[key] = {"files": [str(p.relative_to(out_dir))
                                  for p in paths],
                        "built_by": f"{builder.__module__}."
                                    f"{builder.__name__}"}
    return figures



def damper_figures(out_dir, responses):
    """Figs 4.1-4.9 from the section ``thesis``'s ``responses``, saved in
    ``out_dir/figures``; their entries of ``results["figures"]``."""
    curves = {
        "bw_vs_mbw": [("BW", responses[scenarios.BW_VS_MBW["bw"].name]),
                      ("MBW", responses[scenarios.BW_VS_MBW["mbw"].name])],
        "currents": [(f"{current} A", responses[s.name])
                     for current, s in scenarios.TABLE_4_1.items()],
    }
    figures = {}
    for number, (abscissa, which) in DAMPER_FIGURES.items():
        stem = "fig" + number.replace(".", "_")
        paths = save_figure(force_figure(number, curves[which], abscissa),
                            out_dir / "figures", stem)
        figures[number] = {"files": [str(p.relative_to(out_dir)) for p in paths],
                           "built_by": "mrdamper.reports.figures.force_figure"}
    for waveform, scenario in scenarios.TRACKING_RUNS.items():
        number = TRACKING[waveform]["figure"]
        stem = "fig" + number.replace(".", "_")
        paths = save_figure(
            tracking_figure(number, responses[scenario.name]),
            out_dir / "figures", stem)
        figures[number] = {
            "files": [str(p.relative_to(out_dir)) for p in paths],
            "built_by": "mrdamper.reports.figures.tracking_figure"}
    return figures


def section_keys(chosen, ride_duration, backend=None,
                 measured_models=MEASURED_MODELS):
    """The digest of each section of ``chosen``
    (:func:`mrdamper.pipelines.sections.digest`), by name, over its
    options: the backend that runs it (every section), the measured
    models (``measured``), the random road's duration and where the car's
    measured damper comes from (``quarter-car``: the digest of the
    section ``measured`` when it runs too and fits
    :data:`~mrdamper.studies.measured.CAR_MODEL`, else the published
    set)."""
    from mrdamper.engine.backends import chosen as chosen_backend
    backend = chosen_backend(backend)
    known = sections.project_modules()
    options = {"thesis": {"backend": backend},
               "identification": {"backend": backend},
               "measured": {"backend": backend,
                            "models": list(measured_models)}}
    keys = {name: sections.digest(name, options[name], known)
            for name in options if name in chosen}
    if "quarter-car" in chosen:
        damper = (keys["measured"] if "measured" in chosen
                  and CAR_MODEL in measured_models else "published")
        keys["quarter-car"] = sections.digest(
            "quarter-car", {"backend": backend, "ride_duration": ride_duration,
                            "car_damper": damper}, known)
    return keys


def run_sections(todo, done, finished, stream=sys.stderr,
                 ride_duration=DURATIONS_S["random"], backend=None,
                 measured_models=MEASURED_MODELS):
    """Run the sections ``todo`` on one pool, each given to
    ``finished(name, result, pool)`` as it ends, with the pool for what
    follows from it (``done`` holds the sections
    taken from the cache: the quarter car takes its measured damper from
    ``done["measured"]`` when that section does not run).

    One pool for everything that runs in parallel. First the compiled
    code of every diagram the pool will run, each prepared once, while
    this process runs the thesis's first scenarios (and compiles the
    integrator); then the sweeps, the longest tasks first: the three
    tunings, the measured models' fits, the identification's two fits
    (submitted from a thread), the quarter-car study's runs, then the
    trials. The thread pool is the outer one, so that an interrupt stops
    the process pool's workers first and the background thread then ends.
    """
    workers = default_workers()
    with ThreadPoolExecutor(max_workers=1) as background, \
            process_pool(workers) as pool:
        prepared = []
        if "quarter-car" in todo:
            prepared += prepare_study(pool, ride_duration, backend)
        if "thesis" in todo:
            prepared += thesis.prepare(pool, backend)
        print(f"workers: {workers} processes started, preparing "
              f"{len(prepared)} diagrams", file=stream, flush=True)
        if "thesis" in todo:
            progress = thesis.run_progress(stream)
            responses = thesis.chapter_4_runs(progress, backend)
            # the longest tasks first, so that the short ones fill the gaps
            tunings = thesis.submit_tunings(pool, backend)
        if "measured" in todo:
            measured = submit_measured(pool, measured_models, backend)
            damper = measured.car_damper
        elif "measured" in done:
            damper = lambda: done["measured"]["car_damper"]   # noqa: E731
        else:
            damper = car_damper
        if "identification" in todo:
            identification = background.submit(
                identification_results, stream, executor=pool,
                backend=backend)
        if "quarter-car" in todo:
            # the measured damper's rides wait for its fit (or take the
            # published set when the section does not fit it)
            study = submit_study(pool, ride_duration, stream, backend,
                                 measured=damper)
        if "thesis" in todo:
            entries, responses = thesis.thesis_results(
                responses, progress, stream, executor=pool,
                tunings=tunings, backend=backend)
            finished("thesis", {"entries": entries, "responses": responses},
                     pool)
        if "identification" in todo:
            finished("identification", {"entries": {
                "identification": identification.result()}}, pool)
        if "quarter-car" in todo:
            entry, ride_responses = study()
            finished("quarter-car", {"entries": {"quarter_car": entry},
                                     "responses": ride_responses}, pool)
        if "measured" in todo:
            measured_damper, overlays = measured()
            # the fit times are the report's, not results.json's (two runs
            # give the same bytes)
            fit_times = {row["model"]: row.pop("fit_time_s")
                         for row in measured_damper["rows"]}
            finished("measured", {
                "entries": {"measured_damper": measured_damper},
                "overlays": overlays, "fit_times": fit_times,
                "car_damper": measured.car_damper()}, pool)
        for future in prepared:   # a failure to prepare is a failure
            future.result()


def draw_figures(out_dir, name, result):
    """Section ``name``'s figures drawn from its ``result`` in
    ``out_dir/figures``: Figs 4.1-4.9 (``thesis``), the quarter car's,
    the measured damper's overlays. Returns what ``results.json`` says of
    them (``results["figures"]``'s entries, or for ``measured`` the list
    of ``results["measured_damper"]["figures"]``)."""
    if name == "thesis":
        return damper_figures(out_dir, result["responses"])
    if name == "quarter-car":
        return quarter_car_figures(out_dir, result["entries"]["quarter_car"],
                                   result["responses"])
    return write_measured_figures(out_dir,
                                  result["entries"]["measured_damper"],
                                  result["overlays"])


def figure_files(out_dir, name, result):
    """Section ``name``'s figures drawn from its ``result``
    (:func:`draw_figures`) in a temporary folder inside ``out_dir``: what
    :func:`section_figures` caches, ``{"said": what results.json says of
    them, "files": {path relative to out_dir: bytes}}``. Module-level, so
    that a worker process draws them."""
    with tempfile.TemporaryDirectory(dir=out_dir) as drawn:
        drawn = Path(drawn)
        said = draw_figures(drawn, name, result)
        return {"said": said, "files": {
            str(p.relative_to(drawn)): p.read_bytes()
            for p in sorted(drawn.rglob("*")) if p.is_file()}}


def figures_cached(name, key):
    """Whether the cache holds section ``name``'s figures for the result
    under the digest ``key`` (:func:`section_figures` reads them)."""
    return sections.path(f"{name}.figures",
                         sections.figures_digest(name, key)).exists()


def section_figures(out_dir, name, result, key, fresh=False, drawn=None):
    """Section ``name``'s figures written into ``out_dir``: ``drawn`` (what
    :func:`figure_files` gave, drawn in a worker while other sections
    ran), else the files drawn for the same result and the same drawing
    code copied from the cache
    (:func:`mrdamper.pipelines.sections.figures_digest`), else drawn here
    (``fresh``: never from the cache); what is drawn is cached anew."""
    figures_key = sections.figures_digest(name, key)
    label = f"{name}.figures"
    cached = None if drawn is not None or fresh else \
        sections.load(label, figures_key)
    found = drawn or cached or figure_files(out_dir, name, result)
    if cached is None:
        sections.store(label, figures_key, found)
    for relative, content in found["files"].items():
        target = out_dir / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(content)
    return found["said"]


def section_outputs(out_dir, name, result, key, stream=sys.stderr,
                    fresh=False, drawn=None):
    """What the report needs of section ``name``'s ``result`` (under the
    digest ``key``) written into ``out_dir``: its figures
    (:func:`section_figures`, ``drawn`` already or not) and the thesis's
    MATLAB folder. Returns (the section's entries of ``results.json``, its
    entries of ``results["figures"]``)."""
    entries, figures = dict(result["entries"]), {}
    if name in sections.FIGURES:
        figures = section_figures(out_dir, name, result, key, fresh, drawn)
    if name == "thesis":
        started = time.perf_counter()
        written = write_matlab_folder(out_dir / "matlab", result["responses"])
        print(f"matlab: matlab/runs.mat and {len(written) - 1} SDI CSV "
              f"files in {time.perf_counter() - started:.1f} s",
              file=stream, flush=True)
    elif name == "measured":
        entries["measured_damper"] = {**entries["measured_damper"],
                                      "figures": figures}
        figures = {}
        for row in entries["measured_damper"]["rows"]:
            print(f"measured damper: {row['model']}: held-out RMS "
                  f"{row['held_out']['rms_N']:.1f} N", file=stream,
                  flush=True)
    return entries, figures


def write_results(out_dir, stream=sys.stderr,
                  ride_duration=DURATIONS_S["random"], backend=None,
                  measured_models=MEASURED_MODELS, chosen=tuple(SECTIONS),
                  fresh=False):
    """Take each section of ``chosen`` (names of
    :data:`~mrdamper.pipelines.sections.SECTIONS`) from the cache, or,
    when nothing there has its digest (:func:`section_keys`) or ``fresh``,
    run it (:func:`run_sections`; the quarter car's random road
    ``ride_duration`` s long, every run on ``backend``, None: the default,
    :func:`mrdamper.engine.backends.chosen`) and cache it; then write
    ``results.json``, the figures and the MATLAB folder into ``out_dir``.
    Returns the results, the thesis's responses by scenario name, the
    quarter-car study's thinned responses by run name
    (``quarter_car/<road>/<variant>``, for the traces only: they are no
    scenarios), and what the report shows that ``results.json`` leaves
    out (the measured fits' times).

    A section's progress says ``section NAME: cached`` or ``running``,
    and ``cached as FILE`` once its result is kept. ``out_dir`` is
    :func:`reproduce`'s staging folder, moved into place only when
    complete.
    """
    started = time.perf_counter()
    out_dir = Path(out_dir)
    keys = section_keys(chosen, ride_duration, backend, measured_models)
    done = {}
    for name in chosen:
        found = None if fresh else sections.load(name, keys[name], stream)
        if found is not None:
            done[name] = found
            print(f"section {name}: cached ({keys[name][:12]})",
                  file=stream, flush=True)
    todo = [name for name in chosen if name not in done]
    for name in todo:
        print(f"section {name}: running ({keys[name][:12]})", file=stream,
              flush=True)

    drawing = {}

    def finished(name, result, pool):
        done[name] = result
        kept = sections.store(name, keys[name], result)
        print(f"section {name}: done, cached as {kept.name}", file=stream,
              flush=True)
        # its figures drawn by a worker while the other sections run
        if name in sections.FIGURES and (
                fresh or not figures_cached(name, keys[name])):
            drawing[name] = pool.submit(figure_files, str(out_dir), name,
                                        result)
    if todo:
        run_sections(todo, done, finished, stream, ride_duration, backend,
                     measured_models)
    results = {"sections": [n for n in SECTIONS if n in chosen], "solver": {
        **DEFAULT_SOLVER.as_dict(), **backend_entry(backend),
        "restarts": "at every velocity reversal and input edge",
        "closed_loop": "the switching of Eq 3.1 located and restarted at "
                       "(F through 0, the force error through 0 and "
                       "+-Imin/B, +-Imax/B)"}}
    figures = {}
    for name in (n for n in SECTIONS if n in chosen):
        drawn = drawing[name].result() if name in drawing else None
        entries, more = section_outputs(out_dir, name, done[name],
                                        keys[name], stream, fresh, drawn)
        results.update(entries)
        figures.update(more)
    results["figures"] = figures
    write_text(out_dir / "results.json", json.dumps(results, indent=2) + "\n")
    print(f"reproduce: results.json and {2 * len(figures)} figure files in "
          f"{time.perf_counter() - started:.1f} s", file=stream, flush=True)
    return (results, done.get("thesis", {}).get("responses", {}),
            done.get("quarter-car", {}).get("responses", {}),
            {"measured_fit_s": done.get("measured", {}).get("fit_times",
                                                            {})})


def release_memory():
    """Collect what is no longer referenced and give the freed heap back
    to the system (glibc's ``malloc_trim``, where the C library has it),
    so that the report's layout starts from what is still in use."""
    import ctypes
    import gc
    gc.collect()
    try:
        ctypes.CDLL(None).malloc_trim(0)
    except (AttributeError, OSError):
        pass


#: What the report's process imports as it starts, while the sections
#: run (:func:`report_process`).
REPORT_MODULES = ("mrdamper.reports.report", "weasyprint")


def report_process():
    """A pool of one process started afresh (``spawn``) for the report
    (:func:`report_apart`), importing :data:`REPORT_MODULES` at once: 3 s
    of imports that the sections' run then hides."""
    import multiprocessing
    return process_pool(1, context=multiprocessing.get_context("spawn"),
                        preload=REPORT_MODULES)


def report_apart(out_dir, results, pool, stream=sys.stderr, timings=None):
    """Write the report (:func:`mrdamper.reports.report.report_lines`) in
    the process of ``pool`` (:func:`report_process`), and print its
    progress lines on ``stream``. Laying out the PDF
    takes a few hundred MB; in this process they would come on top of
    everything the sections left (the largest process of a first
    ``reproduce`` reached 1.07 GiB so), in a new one on top of its imports
    alone."""
    from mrdamper.reports.report import report_lines
    lines = pool.submit(report_lines, str(out_dir), results, timings).result()
    for line in lines:
        print(line, file=stream, flush=True)


#: What ``reproduce`` writes into its folder (``against_simulink`` only
#: with ``--reference``: :data:`WITH_REFERENCE`).
OUTPUTS = ("results.json", "figures", "traces.rrd", "matlab",
           "against_simulink", "report.html", "report.pdf")
WITH_REFERENCE = ("against_simulink",)


#: Where ``reproduce --reference`` writes each scenario's comparison.
AGAINST_SIMULINK = "against_simulink"


def reference_files(folder):
    """The reference files of ``reproduce --reference``, by scenario:
    each file of ``folder`` named after a scenario, ``/`` written ``__``
    (``table_4_1__current_2A.mat``, ``tracking__sine.csv``), read at once
    (:func:`mrdamper.files.readers.read_reference`), so a bad file is
    refused
    before anything runs. Returns (scenario name -> (file name, signals),
    the names of the files that name no scenario)."""
    from mrdamper.files.readers import read_reference
    known = scenarios.by_name()
    found, unmatched = {}, []
    for path in sorted(Path(folder).iterdir()):
        if not path.is_file() or path.name.startswith("."):
            continue
        name = path.stem.replace("__", "/")
        if name not in known:
            unmatched.append(path.name)
            continue
        found[name] = (path.name, read_reference(path))
    return found, unmatched


def against_simulink(out_dir, references, unmatched, responses, stream):
    """Compare each referenced scenario's run with its reference
    (:mod:`mrdamper.files.comparison`, SDI's rules at the default tolerances),
    write ``out_dir/against_simulink/<file stem>/`` as ``mrdamper
    compare`` does, and return the results' entry."""
    from mrdamper.files.comparison import compare, run_signals
    from mrdamper.reports.comparison import write_comparison
    entries = []
    for name, (file_name, signals) in references.items():
        if name not in responses:
            unmatched.append(file_name)
            continue
        comparison = compare(run_signals(responses[name]), signals,
                             reference=file_name, run=name)
        folder = Path(out_dir) / AGAINST_SIMULINK / Path(file_name).stem
        folder.mkdir(parents=True)
        written = write_comparison(folder, comparison)
        entries.append({**comparison.as_json(), "figures": [
            str(p.relative_to(out_dir)) for p in written
            if p.suffix == ".svg"]})
        print(f"against Simulink: {name} against {file_name}: "
              f"{comparison.status}", file=stream, flush=True)
    return {"comparisons": entries, "unmatched_files": sorted(unmatched)}


def reproduce(out_dir, stream=sys.stderr, reference=None,
              ride_duration=DURATIONS_S["random"], backend=None,
              measured_models=MEASURED_MODELS, chosen=tuple(SECTIONS),
              fresh=False):
    """Take the sections ``chosen`` (every one by default) from the cache
    or run them (:func:`write_results`; ``fresh``: run them all, and
    cache them again), the quarter-car study's random road
    ``ride_duration`` s long (:mod:`mrdamper.studies.ridestudy`), and
    write ``results.json``, ``figures/``, ``traces.rrd`` (Rerun, the
    study's runs included), ``matlab/`` (``runs.mat``, one Simulink
    Structure With Time per scenario, and an SDI CSV file per scenario:
    :func:`mrdamper.files.exports.write_matlab_folder`; the study's runs are no
    scenarios and are not there), ``report.html`` and ``report.pdf`` in
    ``out_dir``; with ``reference`` (a folder of MATLAB or SDI exports
    named after scenarios, :func:`reference_files`), also
    ``against_simulink/``, a comparison per referenced scenario, and the
    report's section "Against the Simulink model". What comes of a
    section left out of ``chosen`` is not there (a ``thesis`` alone
    gives the Chapter 4 report and no quarter car).

    The whole output is built in a temporary folder beside ``out_dir`` and
    moved in only once every file of it is complete
    (:func:`mrdamper.files.staging.staged_directory`): if a scenario or a stage
    fails, ``out_dir`` is left as it was and the error propagates.
    """
    from mrdamper.reports.traces.writer import write_reproduction_traces

    # its sections' threads print progress at once
    stream = LineStream(stream)
    out_dir = Path(out_dir)
    references, unmatched = ({}, []) if reference is None \
        else reference_files(reference)
    with report_process() as reporter, \
            staged_directory(out_dir, OUTPUTS) as build:
        results, responses, ride_responses, timings = write_results(
            build, stream, ride_duration=ride_duration, backend=backend,
            measured_models=measured_models, chosen=chosen, fresh=fresh)
        if reference is not None:
            results["against_simulink"] = against_simulink(
                build, references, unmatched, responses, stream)
            write_text(build / "results.json",
                       json.dumps(results, indent=2) + "\n")
        started = time.perf_counter()
        write_reproduction_traces(build / "traces.rrd", responses,
                                  ride_responses)
        print(f"traces: traces.rrd in {time.perf_counter() - started:.1f} s",
              file=stream, flush=True)
        # the report reads results.json's numbers and the figures' files:
        # the runs' responses are given back, and it is laid out in a
        # process of its own
        del responses, ride_responses
        release_memory()
        report_apart(build, results, reporter, stream, timings)
    print(f"reproduce: wrote {', '.join(OUTPUTS)} in {out_dir}", file=stream,
          flush=True)
    return results
