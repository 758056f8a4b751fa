"""``mrdamper reproduce``: every Chapter 4 result beside the thesis's number."""

import json
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from functools import partial
import sys
import time
from pathlib import Path

import numpy as np

from mrdamper.blocks.dynamics import saturated_peak
from mrdamper.studies import scenarios
from mrdamper.files.exports import write_matlab_folder
from mrdamper.files.staging import staged_directory, write_text
from mrdamper.studies.forensics import forensics
from mrdamper.studies.identification.study import identification_results
from mrdamper.studies.measured import MODELS as MEASURED_MODELS
from mrdamper.studies.measured import submit as submit_measured
from mrdamper.studies.numbers import rounded
from mrdamper.studies.progress import Progress
from mrdamper.studies.ridestudy import (ROADS, VARIANTS, prepare_study,
                                        quarter_car_study)
from mrdamper.engine.runs import prepare_run, run
from mrdamper.engine.simulation import DEFAULT_SOLVER
from mrdamper.studies.sweep import default_workers, process_pool, sweep
from mrdamper.constants.thesis import (APPENDIX_TRIALS, BOUC_WEN, EXCITATION,
                                       FIG_4_1_FORCE_RANGE_N, TABLE_4_1_PEAK_N,
                                       TRACKING)
from mrdamper.studies.tracking import (TUNING_BOUNDS, score_scenario,
                                       scoring_run, trace_of, tracking_score,
                                       tune_quietly)
from mrdamper.constants.vehicle import DURATIONS_S
from mrdamper.reports.validation import write_measured_figures
from mrdamper.reports.figures import (DAMPER_FIGURES, QUARTER_CAR_FIGURES,
                                      force_figure, save_figure,
                                      tracking_figure)

#: Deviation (relative) below which a thesis number counts as reproduced:
#: the thesis prints four significant figures.
REPRODUCED_WITHIN = 0.0005


def peak_force(response):
    """The largest force of a run (N)."""
    return float(np.max(response.outputs["F"]))


def compare(thesis, ours):
    """A thesis value beside ours, with the deviation and a verdict."""
    deviation = ours - thesis
    pct = 100.0 * deviation / thesis
    return {"thesis": thesis, "ours": rounded(ours),
            "deviation": rounded(deviation), "deviation_pct": rounded(pct),
            "verdict": ("reproduced" if abs(pct) <= 100 * REPRODUCED_WITHIN
                        else "not reproduced")}


class RunProgress:
    """Runs of this process, each reported as it ends
    (:class:`mrdamper.studies.progress.Progress`)."""

    def __init__(self, total, stream=sys.stderr):
        self.progress = Progress("reproduce", total, "runs", stream)

    def __call__(self, scenario):
        start = time.perf_counter()
        response = run(scenario)
        self.progress.advance(what=f"{scenario.name} in "
                                   f"{time.perf_counter() - start:.1f} s")
        return response


def table_4_1(responses):
    """Table 4.1 rows and the analysis of the thesis's 1-5 A column."""
    rows = []
    for current, thesis in TABLE_4_1_PEAK_N.items():
        scenario = scenarios.TABLE_4_1[current]
        ours = peak_force(responses[scenario.name])
        c = compare(thesis, ours)
        excitation = {**EXCITATION, **scenario.params}
        rows.append({
            "current_A": current, "thesis_peak_N": thesis, "peak_N": c["ours"],
            "deviation_N": c["deviation"], "deviation_pct": c["deviation_pct"],
            "saturated_branch_N": rounded(saturated_peak(
                BOUC_WEN, current, excitation["X"] * excitation["omega"])),
            "verdict": c["verdict"]})
    currents = np.array(list(TABLE_4_1_PEAK_N), dtype=float)
    thesis = np.array(list(TABLE_4_1_PEAK_N.values()))
    ours = np.array([r["peak_N"] for r in rows])
    thesis_slope = np.polyfit(currents[:5], thesis[:5], 1)[0]
    our_slope = np.polyfit(currents, ours, 1)[0]
    steps = np.diff(thesis)
    analysis = {
        "thesis_slope_0_to_4A_N_per_A": rounded(thesis_slope, 3),
        "our_slope_N_per_A": rounded(our_slope, 3),
        "slope_ratio": rounded(thesis_slope / our_slope, 4),
        "one_minus_exp_minus_half_pi": rounded(1 - np.exp(-np.pi / 2), 4),
        "thesis_steps_N_per_A": [rounded(s, 1) for s in steps],
        "thesis_steps_convex": bool(np.all(np.diff(steps) >= -1.0)),
        "our_steps_N_per_A": [rounded(s, 3) for s in np.diff(ours)],
    }
    return rows, analysis


def bw_vs_mbw(responses):
    """Figs 4.1-4.3 in numbers: the two models at 0 A."""
    bw = responses[scenarios.BW_VS_MBW["bw"].name]
    mbw = responses[scenarios.BW_VS_MBW["mbw"].name]
    diff = bw.outputs["F"] - mbw.outputs["F"]
    low, high = FIG_4_1_FORCE_RANGE_N
    peaks = (peak_force(bw), peak_force(mbw))
    return {
        "bw_peak_N": rounded(peaks[0]), "mbw_peak_N": rounded(peaks[1]),
        "rms_difference_N": rounded(np.sqrt(np.mean(diff ** 2))),
        "max_difference_N": rounded(np.max(np.abs(diff))),
        "thesis_force_range_N": list(FIG_4_1_FORCE_RANGE_N),
        "peaks_within_thesis_range": all(low <= p <= high for p in peaks),
    }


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


def on_backend(scenario, backend):
    """``scenario`` run on ``backend``
    (:class:`mrdamper.engine.simulation.Scenario`)."""
    return replace(scenario, backend=backend)


def convergence(responses, progress, backend=None):
    """Table 4.1 again with a tightened solver: how much the peaks move."""
    tight = DEFAULT_SOLVER.tightened()
    peak_changes, trace_changes = [], []
    for scenario in scenarios.TABLE_4_1.values():
        again = progress(on_backend(_with_solver(scenario, tight), backend))
        base = responses[scenario.name]
        peak_changes.append(abs(peak_force(again) - peak_force(base)))
        trace_changes.append(float(np.max(np.abs(
            again.outputs["F"] - base.outputs["F"]))))
    return {"tightened_solver": tight.as_dict(),
            "scenarios": [s.name for s in scenarios.TABLE_4_1.values()],
            "max_peak_change_N": float(f"{max(peak_changes):.3g}"),
            "max_trace_change_N": float(f"{max(trace_changes):.3g}")}


def _with_solver(scenario, solver):
    return replace(scenario, name=scenario.name + "/tightened", solver=solver)


NOTES = [
    "Units: Table 3.1's numbers are simulated as they stand in N, m, s "
    "(the printed kN units are not what the thesis simulated), with "
    "x = sin(t) m; this gives Table 4.1's 0 A row exactly.",
    "Eq 2.2 is implemented as dz/dt = -gamma |xdot| z |z|^(n-1) "
    "- beta xdot |z|^n + A xdot (the thesis prints beta x |z|^n).",
    "Eq 2.5 is implemented in Spencer's form F = c1 ydot + k1 (x - x0) with "
    "x0 = 0; by Eq 2.7 this equals the printed sum with its last term read "
    "as k1 (x - x0).",
    "Table 4.1, 1-5 A: with constant current the filtered current converges "
    "within 0.05 s (eta = 100 1/s), so each peak is alpha(I) z_max + c0(I) "
    "on the saturated branch (saturated_branch_N), 175.9 + 210.5 I N. The "
    "thesis's 0-4 A rows rise by about 166.8 N per A instead, 0.792 of the "
    "equations' slope (0.792 = 1 - exp(-pi/2)); the model is not tuned to "
    "match them.",
    "Table 4.1, 5 A: the peak force at fixed excitation is a maximum of "
    "functions affine in the current, hence convex in the current; the "
    "thesis's steps per A (thesis_steps_N_per_A) fall from about 167 to "
    "116.7 N at 5 A, which no constant-current run of these equations can "
    "give.",
]


TRACKING_NOTES = [
    "Force tracking (Figs 4.7-4.9): desired force of the excitation's period "
    "with the phase that keeps its sign on the velocity's (sine and square "
    "+pi/2, sawtooth +3pi/2); scores over the whole periods after the first "
    "(t in [2 pi, 4 pi] s for the 10 s runs, each run extended to 4 pi s "
    "for its score while its trace stays 10 s), means by the trapezoid rule "
    "over a uniform grid with both window ends on it.",
    "Square wave, B = -10, G = 100: B (Fc - G F) sign(F) = 1000 |F| - "
    "10 Fc sign(F) is far above Imax almost everywhere (time_at_imax), so "
    "Fig 4.8 shows the maximum-current force, whose peak is the 5 A open-loop "
    "peak, not a tracked 948 N.",
    "Sine, B = 0.0009, G = -0.173: the command stays near 1 A at the peak "
    "(0.0009 (950 + 0.173 F)), far from the 3.7 A a 950 N peak needs; the "
    "reported 954 N actual peak does not follow from Eq 3.1 with these gains, "
    "nor with B and G exchanged (swapped_gains).",
]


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
        progress.advance(what=f"{name} in {spent:.1f} s")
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


def submit_tunings(executor, backend=None):
    """Start the three tunings (the longest tasks) on ``executor``."""
    return [executor.submit(tune_quietly, w, backend) for w in TRACKING]


def tracking_results(progress, stream, executor=None, tunings=None,
                     backend=None):
    """Section 4.3 with the thesis's gains (and exchanged), the appendix
    trials, and tuned gains; returns the results and the Figs 4.7-4.9 runs.

    With an ``executor`` the sweeps run on it, and ``tunings`` are futures
    of :func:`submit_tunings` started on it earlier."""
    print(f"tune: {len(TRACKING)} waveforms", file=stream, flush=True)
    if executor is None:
        tunings = sweep(partial(tune_quietly, backend=backend), TRACKING)
    trial_list = [on_backend(s, backend)
                  for runs in scenarios.TRIALS.values() for s in runs]
    mapper = map if executor is None else executor.map   # submits at once
    swapped_scores = mapper(score_scenario, [
        on_backend(s, backend)
        for s in scenarios.SWAPPED_GAIN_RUNS.values()])
    trial_scores = mapper(score_scenario, trial_list)
    # one run each for the trace (the requested 10 s) and the score (over
    # whole periods, the run extended for it)
    responses, scores = {}, {}
    for scenario in scenarios.TRACKING_RUNS.values():
        scored = scoring_run(on_backend(scenario, backend))
        response = progress(scored)
        responses[scenario.name] = trace_of(response, scored)
        scores[scenario.name] = tracking_score(response, scored)
    swapped = dict(zip(scenarios.SWAPPED_GAIN_RUNS, swapped_scores))
    rows = []
    for waveform, scenario in scenarios.TRACKING_RUNS.items():
        score = scores[scenario.name]
        thesis = TRACKING[waveform]
        desired = compare(thesis["desired_peak_N"], score.desired_peak_N)
        actual = compare(thesis["actual_peak_N"], score.actual_peak_N)
        rows.append({
            "waveform": waveform, "figure": thesis["figure"],
            "gain_b": thesis["gain_b"], "gain_g": thesis["gain_g"],
            "thesis_desired_peak_N": thesis["desired_peak_N"],
            "thesis_actual_peak_N": thesis["actual_peak_N"],
            "desired_peak_N": desired["ours"], "actual_peak_N": actual["ours"],
            "desired_peak_deviation_pct": desired["deviation_pct"],
            "actual_peak_deviation_pct": actual["deviation_pct"],
            "rms_error_N": rounded(score.rms_error_N),
            "relative_rms_error": rounded(score.relative_rms_error),
            "time_at_imax": rounded(score.time_at_imax),
            "score_window_start_s": rounded(score.window_start_s),
            "score_window_end_s": rounded(score.window_end_s),
            "score_periods": score.periods,
            "score_run_duration_s": rounded(score.run_duration_s),
            "verdict": actual["verdict"],
            "swapped_gains_actual_peak_N": rounded(
                swapped[waveform].actual_peak_N),
        })

    trial_scores = dict(zip((s.name for s in trial_list), trial_scores))
    print(f"trials: {len(trial_list)} runs of the appendix table",
          file=stream, flush=True)
    trials = []
    for waveform, runs in scenarios.TRIALS.items():
        for (no, b, g), s in zip(APPENDIX_TRIALS[waveform], runs):
            score = trial_scores[s.name]
            trials.append({
                "waveform": waveform, "no": no, "gain_b": b, "gain_g": g,
                "rms_error_N": rounded(score.rms_error_N),
                "relative_rms_error": rounded(score.relative_rms_error),
                "actual_peak_N": rounded(score.actual_peak_N),
                "time_at_imax": rounded(score.time_at_imax)})

    tuned = []
    for waveform, result in zip(TRACKING, tunings):
        if hasattr(result, "result"):
            result = result.result()
        best = min((t for t in trials if t["waveform"] == waveform),
                   key=lambda t: t["rms_error_N"])
        thesis_row = next(r for r in rows if r["waveform"] == waveform)
        tuned.append({
            "waveform": waveform, "gain_b": rounded(result["gain_b"], 9),
            "gain_g": rounded(result["gain_g"], 9),
            "rms_error_N": rounded(result["score"].rms_error_N),
            "relative_rms_error": rounded(result["score"].relative_rms_error),
            "actual_peak_N": rounded(result["score"].actual_peak_N),
            "best_trial_no": best["no"],
            "best_trial_rms_error_N": best["rms_error_N"],
            "thesis_gains_rms_error_N": thesis_row["rms_error_N"],
            "evaluations": result["evaluations"],
            "local_evaluations": result["local_evaluations"],
            "score_window_start_s": rounded(result["score"].window_start_s),
            "score_window_end_s": rounded(result["score"].window_end_s),
            "method": f"seeded Latin hypercube of "
                      f"{result['global_evaluations']} points over "
                      f"(log10 B, G) then bounded Nelder-Mead of "
                      f"{result['local_evaluations']} runs; bounds "
                      + json.dumps(TUNING_BOUNDS)})
    return {"tracking": rows, "trials": trials, "tuned": tuned,
            "tracking_notes": TRACKING_NOTES}, responses


def damper_figures(out_dir, responses, tracking_responses):
    """Figs 4.1-4.9 saved in ``out_dir/figures``; their entries of
    ``results["figures"]``."""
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
            tracking_figure(number, tracking_responses[scenario.name]),
            out_dir / "figures", stem)
        figures[number] = {
            "files": [str(p.relative_to(out_dir)) for p in paths],
            "built_by": "mrdamper.reports.figures.tracking_figure"}
    return figures


def write_results(out_dir, stream=sys.stderr,
                  ride_duration=DURATIONS_S["random"], backend=None,
                  measured_models=MEASURED_MODELS):
    """Run every scenario and the quarter-car study (its random road
    ``ride_duration`` s long) on ``backend`` (None: the default,
    :func:`mrdamper.engine.backends.chosen`), write ``results.json``, the
    figures and the MATLAB folder into ``out_dir``; return the results,
    every scenario's response by scenario name, and the quarter-car study's
    thinned responses by run name (``quarter_car/<road>/<variant>``, for
    the traces only: they are no scenarios).

    The figures of Chapter 4 and the MATLAB folder are written while the
    worker processes run the study; ``results.json`` last, once every
    result is in. ``out_dir`` is :func:`reproduce`'s staging folder, moved
    into place only when complete.
    """
    started = time.perf_counter()
    out_dir = Path(out_dir)
    all_scenarios = list(scenarios.BW_VS_MBW.values()) + list(
        scenarios.TABLE_4_1.values())
    progress = RunProgress(len(all_scenarios) + len(scenarios.TABLE_4_1)
                           + len(scenarios.TRACKING_RUNS), stream)
    # One pool for everything that runs in parallel. First the compiled
    # code of every diagram the pool will run, each prepared once, while
    # this process runs the first scenarios (and compiles the integrator);
    # then the sweeps, the longest tasks first: the three tunings, the
    # identification's two fits (submitted from a thread), the quarter-car
    # study's runs, then the trials. The thread pool is the outer one, so that
    # an interrupt stops the process pool's workers first and the
    # background thread then ends.
    workers = default_workers()
    with ThreadPoolExecutor(max_workers=1) as background, \
            process_pool(workers) as pool:
        prepared = prepare_study(pool, ride_duration, backend) + [
            pool.submit(prepare_run, scoring_run(on_backend(s, backend)))
            for s in scenarios.TRACKING_RUNS.values()]
        print(f"workers: {workers} processes started, preparing "
              f"{len(prepared)} diagrams", file=stream, flush=True)
        responses = {s.name: progress(on_backend(s, backend))
                     for s in all_scenarios}
        rows, analysis = table_4_1(responses)
        # the longest tasks first, so that the short ones fill the gaps
        tunings = submit_tunings(pool, backend)
        measured = submit_measured(pool, measured_models, backend)
        identification = background.submit(identification_results, stream,
                                           executor=pool, backend=backend)
        # the measured damper's rides wait for its fit (or take the
        # published set when the section does not fit it)
        study = submit_study(pool, ride_duration, stream, backend,
                             measured=measured.car_damper)
        tracking, tracking_responses = tracking_results(
            progress, stream, executor=pool, tunings=tunings,
            backend=backend)
        converged = convergence(responses, progress, backend)
        # the set-up hypotheses against every thesis number (a few seconds)
        forensic = forensics(stream=stream, backend=backend)
        # while the workers run the study: what needs only this process's
        # runs (the figures of Chapter 4, the MATLAB folder)
        figures = damper_figures(out_dir, responses, tracking_responses)
        started_matlab = time.perf_counter()
        written = write_matlab_folder(out_dir / "matlab",
                                      {**responses, **tracking_responses})
        print(f"matlab: matlab/runs.mat and {len(written) - 1} SDI CSV "
              f"files in {time.perf_counter() - started_matlab:.1f} s",
              file=stream, flush=True)
        identified = identification.result()
        quarter_car, ride_responses = study()
        measured_damper, overlays = measured()
        for future in prepared:   # a failure to prepare is a failure
            future.result()
    results = {
        "solver": {**DEFAULT_SOLVER.as_dict(), **backend_entry(backend),
                   "restarts": "at every velocity reversal and input edge",
                   "closed_loop": "the switching of Eq 3.1 located and "
                                  "restarted at (F through 0, the force "
                                  "error through 0 and +-Imin/B, +-Imax/B)"},
        "convergence": converged,
        "table_4_1": rows,
        "table_4_1_analysis": analysis,
        "bw_vs_mbw": bw_vs_mbw(responses),
        "notes": NOTES,
        **tracking,
        "forensics": forensic,
    }
    results["identification"] = identified
    results["quarter_car"] = quarter_car
    measured_damper["figures"] = write_measured_figures(
        out_dir, measured_damper, overlays)
    # the fit times are the report's, not results.json's (two runs give
    # the same bytes)
    fit_times = {row["model"]: row.pop("fit_time_s")
                 for row in measured_damper["rows"]}
    results["measured_damper"] = measured_damper
    for row in measured_damper["rows"]:
        print(f"measured damper: {row['model']}: held-out RMS "
              f"{row['held_out']['rms_N']:.1f} N", file=stream, flush=True)

    figures.update(quarter_car_figures(out_dir, quarter_car, ride_responses))
    results["figures"] = figures
    write_text(out_dir / "results.json", json.dumps(results, indent=2) + "\n")
    print(f"reproduce: results.json and {2 * len(figures)} figure files in "
          f"{time.perf_counter() - started:.1f} s", file=stream, flush=True)
    return (results, {**responses, **tracking_responses}, ride_responses,
            {"measured_fit_s": fit_times})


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
              measured_models=MEASURED_MODELS):
    """Run every scenario and the quarter-car study
    (:mod:`mrdamper.studies.ridestudy`, its random road ``ride_duration`` s
    long)
    and write ``results.json``, ``figures/``, ``traces.rrd`` (Rerun, the
    study's runs included), ``matlab/`` (``runs.mat``, one Simulink
    Structure With Time per scenario, and an SDI CSV file per scenario:
    :func:`mrdamper.files.exports.write_matlab_folder`; the study's runs are no
    scenarios and are not there), ``report.html`` and ``report.pdf`` in
    ``out_dir``; with ``reference`` (a folder of MATLAB or SDI exports
    named after scenarios, :func:`reference_files`), also
    ``against_simulink/``, a comparison per referenced scenario, and the
    report's section "Against the Simulink model".

    The whole output is built in a temporary folder beside ``out_dir`` and
    moved in only once every file of it is complete
    (:func:`mrdamper.files.staging.staged_directory`): if a scenario or a stage
    fails, ``out_dir`` is left as it was and the error propagates.
    """
    from mrdamper.reports.report import write_report
    from mrdamper.reports.traces.writer import write_reproduction_traces

    out_dir = Path(out_dir)
    references, unmatched = ({}, []) if reference is None \
        else reference_files(reference)
    with staged_directory(out_dir, OUTPUTS) as build:
        results, responses, ride_responses, timings = write_results(
            build, stream, ride_duration=ride_duration, backend=backend,
            measured_models=measured_models)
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
        write_report(build, results, stream=stream, timings=timings)
    print(f"reproduce: wrote {', '.join(OUTPUTS)} in {out_dir}", file=stream,
          flush=True)
    return results
