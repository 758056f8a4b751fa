"""``mrdamper bench --identification``: a model identified from the
training part of a measured record, timed, and scored on the held-out
windows (issue 22's speed target: the modified model on the 52,000
training samples of ranran_50 within 120 s on a 2-core machine, compiled
backend).

The fit is ``mrdamper identify --model MODEL --csv ranran_50 --window
:17.25`` as the command line makes it (the measured record's solver and
finite-difference step, the command played back by the cubic spline);
the scores run the fitted model free over each window from its run-in
(:meth:`mrdamper.files.measured.Measured.window`), on the valid samples
only.
"""

import time

from mrdamper.constants.records import FIT_END_S, FIT_RECORD
from mrdamper.studies.measured import (WINDOWS, identified, read_records,
                                       scored, training_record)

#: The windows a fit is scored on (:data:`mrdamper.studies.measured.
#: WINDOWS`), as printed.
SCORED = ("held_out", "second")

#: The target of issue 22 (s), for the printed verdict.
TARGET_S = 120.0


def identification_case(model="mbw", budget_s=300.0, progress=None):
    """Identify ``model`` on ranran_50 before :data:`FIT_END_S` and score
    it as the report's section does (:mod:`mrdamper.studies.measured`);
    returns a JSON-able dict."""
    records = read_records()
    started = time.perf_counter()
    fit = identified(model, training_record(records), budget_s=budget_s,
                     backend="compiled", progress=progress)
    elapsed = time.perf_counter() - started
    result = {"model": model, "samples": fit.samples,
              "elapsed_s": round(elapsed, 1),
              "evaluations": fit.evaluations, "converged": fit.converged,
              "training_rms_N": round(fit.rms_error_N, 2),
              "target_s": TARGET_S}
    validations = scored(model, fit.params, records, "compiled", SCORED)
    for label in SCORED:
        name, start, end, _ = WINDOWS[label]
        score = validations[label].score
        result[label] = {"record": name, "window_s": [start, end],
                         "rms_N": round(score.rms_N, 2),
                         "r2": round(score.r2, 4)}
    return result


def format_identification(result):
    """The printed lines of :func:`identification_case`."""
    verdict = ("within" if result["elapsed_s"] <= result["target_s"]
               else "over")
    lines = [f"identification: {result['model']} on {result['samples']} "
             f"training samples of {FIT_RECORD} (t < {FIT_END_S:g} s), "
             f"compiled backend: {result['elapsed_s']:.1f} s "
             f"({verdict} the {result['target_s']:g} s target), "
             f"{result['evaluations']} simulations"
             f"{'' if result['converged'] else ', not converged'}; "
             f"training RMS {result['training_rms_N']:.1f} N"]
    for label in SCORED:
        s = result[label]
        start, end = s["window_s"]
        lines.append(f"  {label}: {s['record']} "
                     f"{'' if start is None else f'{start:g}'}:"
                     f"{'' if end is None else f'{end:g}'} s: RMS "
                     f"{s['rms_N']:.1f} N, R² {s['r2']:.4f}")
    return "\n".join(lines)
