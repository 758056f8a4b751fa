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
from dataclasses import dataclass
from typing import Mapping

from mrdamper.models import registry
from mrdamper.constants import records as catalogue
from mrdamper.constants import spencer1997
from mrdamper.files.measured import read_measured
from mrdamper.files.paramfiles import NETWORK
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


def scored(model, params, records, backend=None, windows=tuple(WINDOWS)):
    """The :class:`mrdamper.studies.validation.Validation` of ``model``
    with ``params`` on each of ``windows`` (keys of :data:`WINDOWS`, all
    by default): key -> it."""
    found = {}
    for key in windows:
        name, start, end, _ = WINDOWS[key]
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


#: Where the thesis's two models' fits come among the others'
#: (:attr:`mrdamper.models.description.DamperModel.fit_rank`).
THESIS_FIT_RANKS = {"mbw": 3, "bw": 4}

#: Every model of the section, the longest fits first (measured on the
#: 2-core machine: docs/measured-damper.md): the thesis's two, every model
#: described beside them (:mod:`mrdamper.models`) and the network.
MODELS = tuple(key for _, key in sorted(
    [(rank, key) for key, rank in THESIS_FIT_RANKS.items()]
    + [(model.fit_rank, key) for key, model in registry().items()])) + (
    NETWORK,)

#: The non-parametric models among :data:`MODELS`: the network.
NON_PARAMETRIC = (NETWORK,)

#: The wall-clock cap of each identification (s): far above what a fit
#: takes, so that its stages end by their own counts and two runs give
#: the same parameters; only a much slower machine reaches it (and then
#: the fit says it stopped on its budget).
IDENTIFY_BUDGET_S = 1800.0

#: Local fits of each model from the best distinct starts of its global
#: stage, where the section runs fewer than :func:`mrdamper.studies.
#: identification.identify`'s default (2 for the Bouc-Wen model, 1 for the
#: others). The Bouc-Wen model's second start (the next distinct point of
#: its global stage, RMS 248.6 N on the training window against the
#: first's 237.0 N) converged to the first's minimum, RMS 148.674 N, to
#: the last printed digit, in 60 more simulations of the whole window (a
#: third of the model's fit): the first start wins, see docs/evidence.md,
#: "The measured damper's fits".
STARTS = {"bw": 1}


def identified(model, record, budget_s=IDENTIFY_BUDGET_S, backend=None,
               workers=None, progress=None, starts=None):
    """The :class:`mrdamper.studies.identification.Fit` of a parametric
    ``model`` to a measured ``record`` (or window of one), as ``identify
    --csv RECORD`` makes it: the command played back by the spline, the
    measured record's solver and finite-difference step (``starts``: local
    fits from the global stage's best points, None: ``identify``'s
    default)."""
    from mrdamper.constants.choices import MEASURED_COMMAND_HOLD
    from mrdamper.studies.identification import Trace, identify
    from mrdamper.studies.identification.model import MEASURED_FD_STEP
    from mrdamper.studies.identification.trace import MEASURED_SOLVER
    return identify(Trace.from_measured(record, MEASURED_COMMAND_HOLD),
                    model, budget_s=budget_s, backend=backend,
                    solver=MEASURED_SOLVER, fd_step=MEASURED_FD_STEP,
                    workers=workers, progress=progress, starts=starts)


def fitted(model, records, backend=None):
    """``model`` fitted on the training window: (parameters or network,
    parameter count, fit time s, a note)."""
    training = training_record(records)
    started = time.perf_counter()
    if model in NON_PARAMETRIC:
        from mrdamper.studies import networks
        network, info = networks.train(training, backend=backend)
        return (network, network.parameter_count,
                time.perf_counter() - started,
                f"L-BFGS, {info['iterations']} iterations")
    fit = identified(model, training, backend=backend, workers=1,
                     starts=STARTS.get(model))
    note = "converged" if fit.converged else "stopped on its budget"
    if fit.undetermined:
        note += f"; not determined by the data: {', '.join(fit.undetermined)}"
    return fit.params, len(fit.fitted), time.perf_counter() - started, note


def model_row(model, backend=None):
    """Fit ``model`` and score it on every window: (row, validations, the
    fitted parameters or network). A module-level function, so that a
    process pool runs one model each."""
    from mrdamper.constants.zoo import DESCRIPTIONS
    records = read_records()
    params, count, seconds, note = fitted(model, records, backend)
    validations = scored(model, params, records, backend)
    label = DESCRIPTIONS.get(model, "neural network (lags of the inputs, "
                                    "two tanh layers)")
    kind = "non-parametric" if model in NON_PARAMETRIC else "parametric"
    return row(f"{model}: {label}", kind, count, seconds, validations,
               note), validations, params


def anchor_row(backend=None):
    """Spencer et al. 1997's published set on every window: (row,
    validations)."""
    records = read_records()
    validations = scored("mbw", dict(spencer1997.MODIFIED_BOUC_WEN), records,
                         backend)
    return row("mbw: Spencer et al. 1997's published parameters", "anchor",
               len(spencer1997.PRINTED), None, validations,
               "published; run by the project"), validations


def lstm_row():
    """The dual-attention LSTM, quoted (held-out window only)."""
    lstm = catalogue.LSTM_ANCHOR
    return {"model": "dual-attention LSTM (quoted)", "kind": "anchor",
            "parameters": None, "fit_time_s": None,
            "note": "its PERFORMANCE_COMPARISON.md, not retrained",
            "held_out": {"rms_N": lstm["rms_N"], "r2": lstm["r2"]}}


#: The model of the measured damper the report puts in the quarter car
#: (:func:`car_damper`).
CAR_MODEL = "mbw"


@dataclass(frozen=True)
class CarDamper:
    """The measured damper as the quarter-car study runs it: ``model``
    with ``params`` (overrides of its defaults), commanded in
    ``command_unit``, and what the parameters are (``source``)."""
    model: str
    params: Mapping[str, float]
    command_unit: str
    source: str


def car_damper(fitted=None):
    """The measured damper for the car: the :data:`CAR_MODEL` parameters
    ``fitted`` by this section to ``ranran_50``'s training window, or,
    when the section did not fit that model, Spencer et al. 1997's
    published set for the same damper."""
    if fitted is not None:
        return CarDamper(CAR_MODEL, dict(fitted), catalogue.COMMAND_UNIT,
                         f"{CAR_MODEL} fitted by this run to "
                         f"{catalogue.FIT_RECORD} before "
                         f"{catalogue.FIT_END_S:g} s")
    return CarDamper("mbw", dict(spencer1997.MODIFIED_BOUC_WEN),
                     spencer1997.COMMAND_UNIT, spencer1997.SOURCE)


#: The models whose fits go to the pool first, when asked for: the car's
#: (the quarter car's measured rides wait for it) and the network (about a
#: minute of L-BFGS, as long as the longest parametric fits:
#: docs/evidence.md, "The measured damper's fits"), so that neither is left
#: to run alone at the end of the section.
FIRST = (CAR_MODEL, NETWORK)


def submission_order(models):
    """``models`` in the order their fits are submitted: those of
    :data:`FIRST` first, then the others as given."""
    return ([m for m in FIRST if m in models]
            + [m for m in models if m not in FIRST])


class Submitted:
    """The section's tasks on a process pool (:func:`submit`)."""

    def __init__(self, executor, models, backend):
        futures = {m: executor.submit(model_row, m, backend)
                   for m in submission_order(models)}
        self.anchor = executor.submit(anchor_row, backend)
        # the table's rows in the order asked for
        self.tasks = {m: futures[m] for m in models}

    def car_damper(self):
        """:func:`car_damper` of this section's fit of
        :data:`CAR_MODEL` (waiting for it), or of the published set."""
        task = self.tasks.get(CAR_MODEL)
        return car_damper(None if task is None else task.result()[2])

    def __call__(self):
        """Wait for every task: :func:`assemble`'s result."""
        return assemble(self.anchor.result(),
                        [task.result()[:2] for task in self.tasks.values()])


def submit(executor, models=MODELS, backend=None):
    """Submit the section's tasks to ``executor`` (a process pool): a
    :class:`Submitted`, called to wait for them and give
    :func:`assemble`'s result."""
    return Submitted(executor, models, backend)


def measured_results(models=MODELS, backend=None):
    """The section in this process (see :func:`assemble`)."""
    return assemble(anchor_row(backend),
                    [model_row(m, backend)[:2] for m in models])


def assemble(anchor, fits):
    """The section's table and the validations to draw.

    Returns
    -------
    results : dict
        JSON-ready: ``windows``, ``rows`` (anchors first), ``records``
        (source, warnings), ``best`` (the best parametric and
        non-parametric model by held-out RMS).
    overlays : dict
        Model label -> its validations by window, for the figures.
    """
    rows = [anchor[0], lstm_row()] + [r for r, _ in fits]
    overlays = {anchor[0]["model"]: anchor[1]}
    overlays.update({r["model"]: v for r, v in fits})
    best = {}
    for kind in ("parametric", "non-parametric"):
        candidates = [r for r in rows if r["kind"] == kind]
        if candidates:
            best[kind] = min(candidates,
                             key=lambda r: r["held_out"]["rms_N"])["model"]
    records = read_records()
    results = {
        "windows": {k: {"record": w[0], "start_s": w[1], "end_s": w[2],
                        "what": w[3]} for k, w in WINDOWS.items()},
        "records": {name: {"source": catalogue.CITATION,
                           "doi": catalogue.DOI,
                           "warnings": list(r.warnings)}
                    for name, r in records.items()},
        "rows": rows, "best": best}
    return results, overlays
