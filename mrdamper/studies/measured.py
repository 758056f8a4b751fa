"""Against a measured damper, for ``mrdamper reproduce``: every model
fitted to the first 70 % of Dyke's ``ranran_50`` record and scored on
records it never saw (:mod:`mrdamper.constants.records`).

- **Fitted** on ``ranran_50`` before :data:`~mrdamper.constants.records.
  FIT_END_S` (the first 70 %), from its inputs and its force.
- **Scored** free-running from the inputs alone, never reading the force
  it is scored on (:mod:`mrdamper.studies.validation`), on the last 15 %
  of ``ranran_50`` (from :data:`~mrdamper.constants.records.
  HELD_OUT_START_S`; the 15 % between is left to no one, as in the split of
  the LSTM quoted below) and on all of ``ransim_u`` before its saturation
  (:data:`~mrdamper.constants.records.SECOND_END_S`).
- **Anchors** on the same windows: Spencer et al. 1997's published
  parameters for this damper, run by the project
  (:mod:`mrdamper.constants.spencer1997`), and the dual-attention LSTM of
  the repository the records come from, quoted, not retrained
  (:data:`~mrdamper.constants.records.LSTM_ANCHOR`).
"""

import time

from mrdamper.constants import records as catalogue
from mrdamper.constants import spencer1997
from mrdamper.files.measured import read_measured
from mrdamper.studies.validation import validate

#: The three windows every model is scored on: key -> (record, start, end,
#: what it is).
WINDOWS = {
    "training": (catalogue.FIT_RECORD, None, catalogue.FIT_END_S,
                 "ranran_50, first 70 % (fitted on)"),
    "held_out": (catalogue.FIT_RECORD, catalogue.HELD_OUT_START_S, None,
                 "ranran_50, last 15 %"),
    "second": (catalogue.SECOND_RECORD, None, catalogue.SECOND_END_S,
               "ransim_u, before its saturation"),
}


def read_records():
    """The records of :data:`WINDOWS`, read once each: name -> Measured."""
    return {name: read_measured(name) for name in
            dict.fromkeys(w[0] for w in WINDOWS.values())}


def training_record(records):
    """The part of ``ranran_50`` every model is fitted on."""
    name, start, end, _ = WINDOWS["training"]
    return records[name].window(start, end)


def scored(model, params, records, backend=None):
    """The :class:`mrdamper.studies.validation.Validation` of ``model``
    with ``params`` on every window of :data:`WINDOWS`: key -> it."""
    found = {}
    for key, (name, start, end, _) in WINDOWS.items():
        found[key], = validate(model, params, records[name], [(start, end)],
                               backend=backend)
    return found


def row(label, kind, parameters, fit_time_s, validations, note=""):
    """One row of the table: every window's RMS and R²."""
    entry = {"model": label, "kind": kind, "parameters": parameters,
             "fit_time_s": fit_time_s, "note": note}
    for key, v in validations.items():
        entry[key] = {"rms_N": v.score.rms_N, "r2": v.score.r2,
                      "nrmse": v.score.nrmse,
                      "mean_error_N": v.score.mean_error_N,
                      "samples": v.score.samples}
    return entry


def fit_network(records, backend=None, progress=None):
    """The network damper trained on the training window; (Network,
    fit time, iterations)."""
    from mrdamper.studies import networks
    started = time.perf_counter()
    trained, info = networks.train(training_record(records),
                                   backend=backend)
    return trained, time.perf_counter() - started, info


def measured_results(backend=None, stream=None):
    """The section's table and the best models' validations.

    Returns
    -------
    results : dict
        JSON-ready: ``windows``, ``rows`` (anchors first), ``records``
        (source, warnings), ``best`` (the best parametric and
        non-parametric model by held-out RMS).
    overlays : dict
        Label -> the validations of that model, for the figures.
    """
    def say(line):
        if stream is not None:
            print(f"measured damper: {line}", file=stream, flush=True)

    records = read_records()
    rows, overlays = [], {}
    spencer = scored("mbw", dict(spencer1997.MODIFIED_BOUC_WEN), records,
                     backend)
    label = "modified Bouc-Wen, Spencer et al. 1997's published parameters"
    rows.append(row(label, "anchor", len(spencer1997.PRINTED), None,
                    spencer, "published; run by the project"))
    overlays[label] = spencer
    say(f"Spencer et al. 1997: held-out RMS "
        f"{spencer['held_out'].score.rms_N:.1f} N")
    lstm = catalogue.LSTM_ANCHOR
    rows.append({"model": "dual-attention LSTM (quoted)", "kind": "anchor",
                 "parameters": None, "fit_time_s": None,
                 "note": "its PERFORMANCE_COMPARISON.md, not retrained",
                 "held_out": {"rms_N": lstm["rms_N"], "r2": lstm["r2"]}})
    network, seconds, info = fit_network(records, backend)
    label = "neural network (lags of the inputs, two tanh layers)"
    validations = scored("nn", network, records, backend)
    rows.append(row(label, "non-parametric", network.parameter_count,
                    seconds, validations,
                    f"L-BFGS, {info['iterations']} iterations"))
    overlays[label] = validations
    say(f"network: held-out RMS {validations['held_out'].score.rms_N:.1f} N"
        f" after {seconds:.0f} s of training")
    best = {}
    for kind in ("parametric", "non-parametric"):
        fitted = [r for r in rows if r["kind"] == kind]
        if fitted:
            best[kind] = min(fitted, key=lambda r: r["held_out"]["rms_N"])[
                "model"]
    results = {
        "windows": {k: {"record": w[0], "start_s": w[1], "end_s": w[2],
                        "what": w[3]} for k, w in WINDOWS.items()},
        "records": {name: {"source": catalogue.CITATION,
                           "doi": catalogue.DOI,
                           "warnings": list(r.warnings)}
                    for name, r in records.items()},
        "rows": rows, "best": best}
    return results, overlays
