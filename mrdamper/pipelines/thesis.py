"""The section ``thesis`` of ``mrdamper reproduce``: the thesis's Chapter 4
in numbers (Table 4.1, Figs 4.1-4.3 as numbers, Section 4.3's force
tracking with the thesis's gains and exchanged, the appendix trials, the
tuned gains, the convergence check and the forensics of the thesis's
numbers), each beside the thesis's number; the runs it draws Figs 4.1-4.9
from and the traces are its responses.

:mod:`mrdamper.pipelines.reproduce` runs it on the pool it shares with the
other sections (:func:`chapter_4_runs`, :func:`submit_tunings`,
:func:`thesis_results`) and caches what it gives
(:mod:`mrdamper.pipelines.sections`).
"""

import json
import sys
import time
from dataclasses import replace
from functools import partial

import numpy as np

from mrdamper.blocks.dynamics import saturated_peak
from mrdamper.constants.thesis import (APPENDIX_TRIALS, BOUC_WEN, EXCITATION,
                                       FIG_4_1_FORCE_RANGE_N, TABLE_4_1_PEAK_N,
                                       TRACKING)
from mrdamper.engine.runs import prepare_run, run
from mrdamper.engine.simulation import DEFAULT_SOLVER
from mrdamper.studies import scenarios
from mrdamper.studies.forensics import forensics
from mrdamper.studies.numbers import rounded
from mrdamper.studies.progress import Progress
from mrdamper.studies.sweep import sweep
from mrdamper.studies.tracking import (TUNING_BOUNDS, score_scenario,
                                       scoring_run, trace_of, tracking_score,
                                       tune_quietly)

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
        spent = time.perf_counter() - start
        self.progress.advance(what=f"{scenario.name} in {spent:.1f} s",
                              seconds=spent)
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


#: The scenarios this process runs first: Figs 4.1-4.3 and Table 4.1.
FIRST_RUNS = list(scenarios.BW_VS_MBW.values()) + list(
    scenarios.TABLE_4_1.values())


def run_progress(stream):
    """The progress of this process's runs: :data:`FIRST_RUNS`, Table 4.1
    again for the convergence check, and Figs 4.7-4.9's runs."""
    return RunProgress(len(FIRST_RUNS) + len(scenarios.TABLE_4_1)
                       + len(scenarios.TRACKING_RUNS), stream)


def prepare(executor, backend=None):
    """Prepare on ``executor`` the compiled code of Figs 4.7-4.9's scoring
    runs (the worker processes run the trials on them): the futures."""
    return [executor.submit(prepare_run, scoring_run(on_backend(s, backend)))
            for s in scenarios.TRACKING_RUNS.values()]


def chapter_4_runs(progress, backend=None):
    """The runs of :data:`FIRST_RUNS` in this process, by scenario name."""
    return {s.name: progress(on_backend(s, backend)) for s in FIRST_RUNS}


def thesis_results(responses, progress, stream, executor=None,
                   tunings=None, backend=None):
    """The section from :func:`chapter_4_runs`' ``responses`` on: Table
    4.1, Figs 4.1-4.3's numbers, the tracking (on ``executor`` with the
    ``tunings`` of :func:`submit_tunings`, see :func:`tracking_results`),
    the convergence check and the forensics.

    Returns
    -------
    entries : dict
        The section's entries of ``results.json``, in their order.
    responses : dict
        Every run of the section by scenario name (Figs 4.1-4.9's, the
        traces' and the MATLAB folder's).
    """
    rows, analysis = table_4_1(responses)
    tracking, tracking_responses = tracking_results(
        progress, stream, executor=executor, tunings=tunings,
        backend=backend)
    converged = convergence(responses, progress, backend)
    # the set-up hypotheses against every thesis number (a few seconds)
    forensic = forensics(stream=stream, backend=backend)
    entries = {
        "convergence": converged,
        "table_4_1": rows,
        "table_4_1_analysis": analysis,
        "bw_vs_mbw": bw_vs_mbw(responses),
        "notes": NOTES,
        **tracking,
        "forensics": forensic,
    }
    return entries, {**responses, **tracking_responses}
