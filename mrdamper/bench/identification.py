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

from mrdamper.constants.choices import MEASURED_COMMAND_HOLD
from mrdamper.constants.records import (FIT_END_S, FIT_RECORD,
                                        HELD_OUT_START_S, SECOND_END_S,
                                        SECOND_RECORD)
from mrdamper.files.measured import read_measured
from mrdamper.studies.identification import Trace, identify
from mrdamper.studies.identification.model import MEASURED_FD_STEP
from mrdamper.studies.identification.trace import MEASURED_SOLVER
from mrdamper.studies.validation import validate

#: The windows a fit is scored on: (label, record, start, end).
WINDOWS = (("held_out", FIT_RECORD, HELD_OUT_START_S, None),
           ("second_record", SECOND_RECORD, None, SECOND_END_S))

#: The target of issue 22 (s), for the printed verdict.
TARGET_S = 120.0


def score(model, params, record, start, end):
    """RMS error (N) and R² of ``model`` with ``params`` run free over
    ``record``'s window [start, end] s (:func:`mrdamper.studies.validation.
    validate`)."""
    found, = validate(model, params, read_measured(record), [(start, end)],
                      backend="compiled")
    return found.score.rms_N, found.score.r2


def identification_case(model="mbw", budget_s=300.0, progress=None):
    """Identify ``model`` on ranran_50 before :data:`FIT_END_S` and score
    it; returns a JSON-able dict."""
    record = read_measured(FIT_RECORD).window(None, FIT_END_S)
    trace = Trace.from_measured(record, MEASURED_COMMAND_HOLD)
    started = time.perf_counter()
    fit = identify(trace, model, budget_s=budget_s, backend="compiled",
                   solver=MEASURED_SOLVER, fd_step=MEASURED_FD_STEP,
                   progress=progress)
    elapsed = time.perf_counter() - started
    result = {"model": model, "samples": fit.samples,
              "elapsed_s": round(elapsed, 1),
              "evaluations": fit.evaluations, "converged": fit.converged,
              "training_rms_N": round(fit.rms_error_N, 2),
              "target_s": TARGET_S}
    for label, name, start, end in WINDOWS:
        rms, r2 = score(model, fit.params, name, start, end)
        result[label] = {"record": name, "window_s": [start, end],
                         "rms_N": round(rms, 2), "r2": round(r2, 4)}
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
    for label, _, _, _ in WINDOWS:
        s = result[label]
        start, end = s["window_s"]
        lines.append(f"  {label}: {s['record']} "
                     f"{'' if start is None else f'{start:g}'}:"
                     f"{'' if end is None else f'{end:g}'} s: RMS "
                     f"{s['rms_N']:.1f} N, R² {s['r2']:.4f}")
    return "\n".join(lines)
