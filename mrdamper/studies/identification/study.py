"""Identification at work, for ``mrdamper reproduce``: Table 3.1's Bouc-Wen
column recovered from a noisy trace, and the Bouc-Wen model fitted to the
modified model's output."""

import math
from dataclasses import replace
from functools import partial

import numpy as np

from mrdamper.studies.identification.excitation import rich_excitation
from mrdamper.studies.identification.model import (FITTED, INVARIANTS,
                                                   invariants)
from mrdamper.studies.identification.search import identify
from mrdamper.studies.identification.trace import simulated_trace
from mrdamper.studies.numbers import rounded
from mrdamper.engine.runs import MODELS
from mrdamper.engine.simulation import Scenario, simulate
from mrdamper.studies.sweep import sweep
from mrdamper.constants.thesis import TABLE_3_1
from mrdamper.constants.units import UNITS

#: The excitation of the report's identification runs: a large slow stroke
#: reaching the thesis's 1 m/s (x = sin(t) m) and two small fast ones for
#: the pre-yield region and the reversals, with the current stepped through
#: 0-5 A in 0.5 A steps.
REPORT_EXCITATION = {"duration": 5.0, "rate": 1000, "seed": 11,
                     "amplitudes_m": (0.25, 0.02, 0.004),
                     "frequencies_hz": (0.6, 1.7, 3.3),
                     "levels_A": tuple(0.5 * k for k in range(11)),
                     "hold_s": 0.4}

#: White force noise added to the report's Table 3.1 Bouc-Wen trace (N RMS).
REPORT_NOISE_N = 1.0


def _rows(names, true, fit_values, fit_std, units, determined=None):
    rows = []
    for name in names:
        t, v, s = float(true[name]), float(fit_values[name]), fit_std[name]
        row = {"parameter": name, "unit": units.get(name, ""), "true": t,
               "recovered": v,
               "std": float(s) if math.isfinite(s) else None,
               "deviation_pct": (float(100 * (v - t) / t) if t else None)}
        if determined is not None:
            row["determined"] = determined(name)
        rows.append(row)
    return rows


def report_signals():
    """The sampled :data:`REPORT_EXCITATION`."""
    ex = REPORT_EXCITATION
    return rich_excitation(ex["duration"], ex["rate"], ex["seed"],
                           ex["amplitudes_m"], ex["frequencies_hz"],
                           ex["levels_A"], ex["hold_s"])


#: The report's two fits: the trace each is made from.
REPORT_FITS = {
    "table": ("bw", REPORT_NOISE_N),     # Table 3.1 bw column + noise
    "mbw": ("mbw", 0.0),                 # Table 3.1 mbw column, noise-free
}


def report_fit(which, backend=None):
    """One of the report's fits (:data:`REPORT_FITS`), in one process, on
    ``backend``: the Bouc-Wen model identified from the trace of that
    model's Table 3.1 column (a module-level function, so the two run in
    parallel)."""
    model, noise = REPORT_FITS[which]
    trace = simulated_trace(model, report_signals(), noise_N=noise, seed=1,
                            source=f"Table 3.1 {model}", backend=backend)
    scale_A = TABLE_3_1["bw"]["A"]
    return identify(trace, "bw", budget_s=60.0, seed=0, starts=1,
                    global_points=16, workers=1, scale_A=scale_A,
                    backend=backend)


def identification_results(stream=None, workers=None, executor=None,
                           backend=None):
    """Identification at work, for ``mrdamper reproduce``.

    1. Bouc-Wen data simulated from Table 3.1's column (through the
       project's diagram) under :data:`REPORT_EXCITATION`, plus
       :data:`REPORT_NOISE_N` of white noise, identified from a cold start:
       every parameter beside the true one (A held at the true value, so
       the representative is directly comparable), the invariant
       combinations, and which parameters the data determine.
    2. The Bouc-Wen model fitted to the modified model's output (Table 3.1's
       modified column, noise-free, same excitation): the RMS error says
       how close the two models are at their best (Section 4.1.1: "almost
       no huge differences"), beside the RMS difference of the two Table
       3.1 columns on the same excitation and on the thesis's x = sin(t) m
       at 0 A (Figs 4.1-4.3).

    The two fits run in parallel (:func:`mrdamper.studies.sweep.sweep`),
    each in one process; every run on ``backend``
    (:class:`mrdamper.engine.simulation.Scenario`).

    Returns
    -------
    dict
        JSON-able.
    """
    def say(line):
        if stream is not None:
            print(f"identification: {line}", file=stream, flush=True)

    ex = REPORT_EXCITATION
    signals = report_signals()
    fit, best = sweep(partial(report_fit, backend=backend), list(REPORT_FITS),
                      executor=executor, workers=workers)

    # 1. Table 3.1's Bouc-Wen column, recovered.
    table = TABLE_3_1["bw"]
    say(f"Bouc-Wen from Table 3.1 + {REPORT_NOISE_N:g} N noise: RMS error "
        f"{fit.rms_error_N:.3f} N, {fit.evaluations} runs in "
        f"{fit.elapsed_s:.1f} s")
    undetermined = set(fit.undetermined)
    recovery = {
        "scale": fit.scale,
        "parameters": _rows(FITTED["bw"], table, fit.params, fit.std, UNITS,
                            lambda name: (None if name not in fit.fitted
                                          else name not in undetermined)),
        "invariants": _rows(list(INVARIANTS), invariants(table),
                            fit.invariants, fit.invariants_std, INVARIANTS),
        "rms_error_N": fit.rms_error_N, "noise_N": REPORT_NOISE_N,
        "rms_force_N": fit.rms_force_N, "warnings": fit.warnings,
        "evaluations": fit.evaluations,
        "converged": fit.converged,
    }

    # 2. Bouc-Wen fitted to the modified model's output.
    say(f"Bouc-Wen fitted to the modified model: RMS error "
        f"{best.rms_error_N:.3f} N, {best.evaluations} runs in "
        f"{best.elapsed_s:.1f} s")
    modified = simulated_trace("mbw", signals, backend=backend)
    table_bw = simulated_trace("bw", signals, backend=backend)
    again = simulated_trace("bw", signals, best.params, backend=backend)
    error = again.F - modified.F
    thesis = Scenario("bw_vs_mbw/fitted", model="bw", backend=backend)
    sine = {name: simulate(MODELS[name](), replace(thesis, model=name)
                           ).outputs["F"] for name in ("bw", "mbw")}
    sine_fitted = simulate(MODELS["bw"](),
                           replace(thesis, params=best.params)).outputs["F"]
    closeness = {
        "rms_error_N": rounded(np.sqrt(np.mean(error ** 2))),
        "max_error_N": rounded(np.max(np.abs(error))),
        "rms_mbw_force_N": rounded(best.rms_force_N),
        "relative_rms_error": rounded(np.sqrt(np.mean(error ** 2))
                                     / best.rms_force_N),
        "table_columns_rms_difference_N": rounded(np.sqrt(np.mean(
            (table_bw.F - modified.F) ** 2))),
        "sine_0A_table_columns_rms_difference_N": rounded(np.sqrt(np.mean(
            (sine["bw"] - sine["mbw"]) ** 2))),
        "sine_0A_fitted_rms_difference_N": rounded(np.sqrt(np.mean(
            (sine_fitted - sine["mbw"]) ** 2))),
        "parameters": [{"parameter": p, "unit": UNITS[p],
                        "fitted": best.params[p], "table_bw": table[p]}
                       for p in FITTED["bw"]],
        "invariants": [{"name": k, "unit": INVARIANTS[k],
                        "fitted": best.invariants[k],
                        "table_bw": invariants(table)[k],
                        "table_mbw": invariants(TABLE_3_1["mbw"])[k]}
                       for k in INVARIANTS],
        "warnings": best.warnings,
        "evaluations": best.evaluations,
    }
    return {
        "method": ("variable projection: the linear coefficients by bounded "
                   "linear least squares inside a seeded Sobol global stage "
                   "and scipy.optimize.least_squares over the hysteresis "
                   "rate, beta/gamma and eta; the force simulated through "
                   "the damper diagram driven by the recorded x, xdot, i "
                   "(mrdamper.diagrams.recorded); confidence from the "
                   "Jacobian"),
        "excitation": {"duration_s": ex["duration"], "rate_hz": ex["rate"],
                       "amplitudes_m": list(ex["amplitudes_m"]),
                       "frequencies_hz": list(ex["frequencies_hz"]),
                       "current_levels_A": list(ex["levels_A"]),
                       "hold_s": ex["hold_s"],
                       "peak_velocity_m_per_s": rounded(np.max(np.abs(
                           signals["xdot"])))},
        "bw_from_table_3_1": recovery,
        "bw_fitted_to_mbw": closeness,
    }


