"""The result of an identification: parameters, confidence, summary."""

import math
from dataclasses import dataclass, field, replace

import numpy as np

from mrdamper.studies.identification.model import (BOX, FITTED, INITIAL,
                                                   INVARIANTS, OFFSETS,
                                                   recorded_diagram, REVIEWED,
                                                   UNDETERMINED_RELATIVE_STD,
                                                   at_current, invariants,
                                                   regressors_at, rescale)
from mrdamper.engine.simulation import DEFAULT_SOLVER, simulate
from mrdamper.studies.sweep import sweep
from mrdamper.constants.zoo import PARAMETERS
from mrdamper.constants.units import UNITS, UNKNOWN_COMMAND, command_units


@dataclass
class Fit:
    """The result of :func:`identify`.

    Attributes
    ----------
    model : str
    params : dict
        Every parameter of the model's Table 3.1 column (and x0), with A
        held at ``scale_A`` (see :attr:`scale`): simulate these directly.
    std : dict
        Standard error of each of :attr:`params` (0 for the held ones;
        inf where the data determine nothing).
    invariants, invariants_std : dict
        The scale-free combinations (:data:`INVARIANTS`) and their
        standard errors; for a trace at one constant current I, also the
        coefficients at I (:func:`at_current`).
    fitted, held : list of str
        Parameters fitted from the data, and held at a value.
    scale : str
        How the scale of z was fixed.
    rms_error_N, rms_force_N : float
        RMS of measured minus fitted force (the fitted parameters run
        again at the project's default solver, as ``validate`` runs their
        file), and of the measured force.
    warnings : list of str
    evaluations : int
        Simulations run.
    elapsed_s : float
    converged : bool
        Whether the local stage met its tolerance within the budget.
    samples : int
    currents_A : tuple
        (lowest, highest) commanded current of the trace: the currents the
        fit covers.
    current_hold : str
        How the current was played back between samples
        (:data:`mrdamper.diagrams.recorded.CURRENT_HOLDS`).
    initial_state, initial_state_std : dict
        The state at the first sample when it was estimated (``u0`` in A,
        ``z0`` at the reported scale, ``z0/z_max``, and for the modified
        model ``y0`` in m) and its standard errors; empty for a fit from
        rest.
    undetermined : list of str
        Fitted parameters the data do not determine (see
        :data:`UNDETERMINED_RELATIVE_STD`).
    command_unit : str
        The command's unit, ``"A"`` or ``"V"`` (:attr:`Trace.command_unit`):
        the unit the slopes are per, written to the parameter file as
        ``"command"``.
    records : list of dict
        Each record fitted (several with :class:`Traces`): its source,
        scored samples and RMS error, the parameters run again on it, and
        that run's force at each of its samples (``force_N``, N; not
        written to the file).
    """
    model: str
    params: dict
    std: dict
    invariants: dict
    invariants_std: dict
    fitted: list
    held: list
    scale: str
    rms_error_N: float
    rms_force_N: float
    warnings: list
    evaluations: int
    elapsed_s: float
    converged: bool
    samples: int = 0
    currents_A: tuple = (0.0, 0.0)
    current_hold: str = "zoh"
    initial_state: dict = field(default_factory=dict)
    initial_state_std: dict = field(default_factory=dict)
    undetermined: list = field(default_factory=list)
    command_unit: str = "A"
    records: list = field(default_factory=list)

    def written(self):
        """The parameters a parameter file gets: every one the fit ran
        with but those held (n unless fitted, and at zero current the
        slopes and eta), which a file read back keeps at the model's
        defaults (:func:`mrdamper.files.paramfiles.read_params`): the
        fitted ones, A (the scale the others are given at) and x0 whether
        or not the data determine the offset it gives (an undetermined one
        is in :attr:`undetermined`), so that the file's model is the fit's
        to the last digit."""
        return {k: float(self.params[k]) for k in FITTED[self.model]
                if k in self.fitted or k == "A"}

    def as_json(self):
        """``{"model": ..., "params": {...}, "fit": {...}}``: the form
        :func:`read_params` reads back (:meth:`written`), with the fit's
        details; ``fit.currents_A`` is what
        :func:`mrdamper.files.paramfiles.warn_outside_fit` compares a run's
        currents with."""
        return {"model": self.model, "command": self.command_unit,
                "params": self.written(),
                "fit": {
                    "currents_A": [float(c) for c in self.currents_A],
                    "current_hold": self.current_hold,
                    "all_params": {k: float(v)
                                   for k, v in self.params.items()},
                    "initial_state": _json_numbers(self.initial_state),
                    "initial_state_std": _json_numbers(
                        self.initial_state_std),
                    "undetermined": list(self.undetermined),
                    "std": _json_numbers(self.std),
                    "invariants": _json_numbers(self.invariants),
                    "invariants_std": _json_numbers(self.invariants_std),
                    "fitted": list(self.fitted), "held": list(self.held),
                    "scale": self.scale,
                    "rms_error_N": self.rms_error_N,
                    "rms_force_N": self.rms_force_N,
                    "samples": self.samples,
                    "records": [{k: v for k, v in r.items()
                                 if k != "force_N"} for r in self.records],
                    "warnings": list(self.warnings),
                    "evaluations": self.evaluations,
                    "elapsed_s": round(self.elapsed_s, 3),
                    "converged": self.converged}}

    def summary(self):
        """Printable lines: parameters with standard errors, invariants,
        the fit's RMS error and the warnings."""
        low, high = self.currents_A
        unit = self.command_unit
        lines = [f"{self.model}: fitted to {self.samples} samples, "
                 f"{self.evaluations} simulations, {self.elapsed_s:.1f} s"
                 f"{'' if self.converged else ' (not converged)'}",
                 "command: unknown and constant (--command unknown): a "
                 "passive damper at it, the slopes held at 0"
                 if unit == UNKNOWN_COMMAND else
                 f"command: {'a driver voltage' if unit == 'V' else 'a current'}"
                 f" ({unit}), {low:g} to {high:g} {unit}, "
                 + {"zoh": "held between samples (zero-order hold)",
                    "linear": "joined linearly between samples",
                    "cubic": "played back by the cubic spline"}[
                        self.current_hold]
                 + " (--current-hold)",
                 f"scale: {self.scale}", "parameters (value ± standard "
                 "error):"]
        for name in FITTED[self.model]:
            value, std = self.params[name], self.std.get(name, 0.0)
            note = "" if name in self.fitted else "  (held)"
            lines.append(f"  {name:8s} = {value:<14.6g} ± {_fmt_std(std):<10s}"
                         f" {command_units(UNITS[name], unit)}{note}")
        if self.invariants:
            lines.append("invariant combinations (what the force "
                         "determines):" if self.model in ("bw", "mbw")
                         else "derived:")
        for name, value in self.invariants.items():
            lines.append(f"  {name:21s} = {value:<14.6g} ± "
                         f"{_fmt_std(self.invariants_std[name]):<10s} "
                         f"{command_units(INVARIANTS.get(name, ''), unit)}"
                         f"{'N' if name.startswith('f0') else ''}"
                         f"{'m' if name.startswith('x0') else ''}")
        if self.initial_state:
            lines.append("initial state at the first sample (estimated):")
            for name, value in self.initial_state.items():
                lines.append(f"  {name:8s} = {value:<14.6g} ± "
                             f"{_fmt_std(self.initial_state_std[name])}")
        lines.append(f"RMS error of the fit: {self.rms_error_N:.4g} N "
                     f"({100 * self.rms_error_N / self.rms_force_N:.3g} % of "
                     f"the force's RMS {self.rms_force_N:.4g} N)")
        if len(self.records) > 1:
            lines += [f"  {r['record']}: {r['rms_error_N']:.4g} N over "
                      f"{r['samples']} samples" for r in self.records]
        lines += [f"warning: {w}" for w in self.warnings] or ["warnings: none"]
        return lines


def _fmt_std(value):
    return "inf" if not math.isfinite(value) else f"{value:.3g}"


def _json_numbers(mapping):
    """JSON has no infinity: undetermined standard errors become null."""
    return {k: (float(v) if math.isfinite(v) else None)
            for k, v in mapping.items()}




def finish(search, problem, q, converged, reasons, scale_A,
           current=None):
    """Linear parameters, confidence and warnings at the optimum."""
    c, residual, phi, offset = problem.project(q)
    search.evaluations += 1
    search.say("confidence: Jacobian at the optimum")
    low, high = problem.bounds()
    step = problem.fd_step
    steps = np.where(q + step <= high, step, -step)
    points = [q + h * e for h, e in zip(steps, np.eye(len(q)))]
    search.evaluations += len(points)
    perturbed = sweep(regressors_at, [(problem, tuple(p)) for p in points],
                      executor=search.executor, workers=search.workers)
    model_force = offset + phi @ c
    jac = [((o + f @ c) - model_force) / h
           for (f, o), h in zip(perturbed, steps)]
    jac = np.column_stack(jac + [phi[:, j] for j in range(len(c))])
    phi_all = np.concatenate([q, c])
    dof = max(len(residual) - len(phi_all), 1)
    sigma2 = float(residual @ residual) / dof
    cov, blind = _pinv_normal(jac)
    cov *= sigma2

    order = list(PARAMETERS[problem.model])
    reviewed = problem.model in REVIEWED

    def reported(vector):
        p = problem.params(vector[:len(q)], vector[len(q):])
        if reviewed:
            p = {**PARAMETERS[problem.model], **p}
        scaled = p if reviewed else rescale(p, scale_A)
        combinations = {} if reviewed else invariants(p)
        if problem.model in OFFSETS:
            name, offset_of = OFFSETS[problem.model]
            combinations[name] = offset_of(p)
        if current and not reviewed:
            combinations.update(at_current(p, problem.model, current))
        state = problem.initial_state(vector[:len(q)])
        initial = {}
        if state is not None and reviewed:
            initial = dict(zip(INITIAL[problem.model], state))
        elif state is not None:
            initial = {"u0": state[0], "z0": state[1] * scale_A / p["A"],
                       "z0/z_max": state[1]}
            if problem.model == "mbw":
                initial["y0"] = state[2]
        return {k: scaled[k] for k in order}, combinations, initial

    params, inv, initial = reported(phi_all)
    names, inv_names, initial_names = list(params), list(inv), list(initial)

    def flat(p, i, s):
        return np.array([p[k] for k in names] + [i[k] for k in inv_names]
                        + [s[k] for k in initial_names])

    values = flat(params, inv, initial)
    transform = np.empty((len(values), len(phi_all)))
    for j in range(len(phi_all)):
        h = 1e-7 * max(abs(phi_all[j]), 1.0)
        shifted = phi_all.copy()
        shifted[j] += h
        transform[:, j] = (flat(*reported(shifted)) - values) / h
    var = np.einsum("ij,jk,ik->i", transform, cov, transform)
    unseen = (np.abs(transform[:, blind]) > 0).any(axis=1)
    std = np.where(unseen, np.inf, np.sqrt(np.maximum(var, 0.0)))
    std_params = dict(zip(names, std[:len(names)]))
    split = len(names) + len(inv_names)
    std_inv = dict(zip(inv_names, std[len(names):split]))
    std_initial = dict(zip(initial_names, std[split:]))

    held = sorted(k for k in problem.fixed if k in FITTED[problem.model])
    fitted = [k for k in FITTED[problem.model] if k not in held and k != "A"]
    for k in held + ["A"]:
        std_params[k] = 0.0
    warnings = list(reasons)
    undetermined = []
    trace = problem.trace
    # a free-signed offset may be 0: judged against the stroke or the force
    scales = {"x0": float(np.ptp(trace.x)),
              "f0": float(np.sqrt(np.mean(trace.fitted_F ** 2)))}
    for name in fitted:
        value, s = params[name], std_params[name]
        scale = max(abs(value), scales.get(name, 0.0))
        if not s <= UNDETERMINED_RELATIVE_STD * scale:
            undetermined.append(name)
            warnings.append(_undetermined(name, value, s))
    warnings += _at_bounds(problem, q, c)
    if not converged:
        warnings.append("the local fit did not converge within the budget; "
                        "the parameters are the best found so far")
    rms, records = _rerun_rms(problem, q, c)
    table_A = PARAMETERS[problem.model].get("A")
    scale = ("none: the model has no hysteretic variable to scale"
             if reviewed else f"A is held at {scale_A:g}"
             + (" (Table 3.1's value)" if scale_A == table_A else "")
             + ": the force is unchanged under z -> s z, alpha -> alpha/s, "
               "A -> A s, beta and gamma -> s^(1-n) times theirs, so only "
               "alpha*z_max, alpha*A, beta/gamma and A^(n-1)*(beta+gamma) "
               "are determined (see invariants)")
    elapsed = search.elapsed()
    search.say(f"done: RMS error {rms:.6g} N, {search.evaluations} "
               f"simulations")
    trace = problem.trace
    return Fit(problem.model, {k: float(v) for k, v in params.items()},
               {k: float(v) for k, v in std_params.items()},
               {k: float(v) for k, v in inv.items()},
               {k: float(v) for k, v in std_inv.items()},
               fitted, held, scale, rms,
               float(np.sqrt(np.mean(trace.fitted_F ** 2))), warnings,
               search.evaluations, elapsed, converged, len(trace.fitted_F),
               trace.currents(), trace.current_hold,
               {k: float(v) for k, v in initial.items()},
               {k: float(v) for k, v in std_initial.items()}, undetermined,
               trace.command_unit, records)


def _rerun_rms(problem, q, c):
    """The RMS error of the fitted parameters run again through the
    damper's diagram at the project's default solver (LSODA, or the
    compiled backend's RK45, at rtol = atol = 1e-10), its force taken from
    the run's own outputs: what ``validate`` gives their file on the same
    trace. The fit's residual, from the fitting solver's looser tolerances
    and the force evaluated as regressors, differs from it by up to 7e-6 of
    itself (measured on the models' round-trip test at 5 A).

    Returns
    -------
    rms : float
        Over every scored sample of every record.
    records : list of dict
        Per record (one for a single trace): its source, scored samples,
        RMS error and the run's force at every sample (``force_N``).
    """
    params = problem.params(q, c)
    if problem.model in REVIEWED:
        params = {**PARAMETERS[problem.model], **params}
    errors, records = [], []
    for trace in problem.trace.parts():
        scenario = replace(trace.scenario(DEFAULT_SOLVER), params=params,
                           backend=problem.backend)
        response = simulate(recorded_diagram(problem.model, trace),
                            scenario, initial_state=problem.initial_state(q))
        force = np.asarray(response.outputs["F"], dtype=float)
        error = trace.fitted_F - force[trace.scored()]
        errors.append(error)
        records.append({"record": trace.source, "samples": len(error),
                        "rms_error_N": float(np.sqrt(np.mean(error ** 2))),
                        "force_N": force})
    every = np.concatenate(errors)
    return float(np.sqrt(np.mean(every ** 2))), records


def _at_bounds(problem, q, c):
    """A warning for each parameter the fit left at a bound: a searched one
    at an end of its box (:data:`BOX`: the best fit may lie beyond it), a
    linear one at 0, the lower end of its allowed range
    (:data:`mrdamper.constants.validation.RANGES`; not the free-signed
    offsets, for which 0 is no bound)."""
    lines = []
    low, high = problem.bounds()
    for name, value, a, b in zip(problem.nonlinear, q, low, high):
        edge = 1e-9 * (b - a)
        if value <= a + edge or value >= b - edge:
            what = BOX.get(name, (None, None, name))[2]
            lines.append(f"{name} = {value:.6g} is at an end of its search "
                         f"box ({what}): the best fit may lie beyond it")
    free = (REVIEWED[problem.model].free if problem.model in REVIEWED
            else ("f0",))
    for name, value in zip(problem.linear, c):
        if value == 0.0 and name not in free:
            lines.append(f"{name} = 0 is at its bound: the fit keeps it >= "
                         f"0, its allowed range")
    return lines


def _undetermined(name, value, std):
    """The warning about a parameter the data do not determine."""
    unit = UNITS[name]
    if not math.isfinite(std):
        why = "the force does not depend on it"
    elif value == 0.0:
        why = (f"standard error {_fmt_std(std)} {unit} about a value at its "
               f"bound 0")
    else:
        why = (f"standard error {_fmt_std(std)} {unit}, more than "
               f"{100 * UNDETERMINED_RELATIVE_STD:g} % of the value")
    return (f"{name} = {value:.4g} {unit} is not determined by the data "
            f"({why})")


def _pinv_normal(jac):
    """(J^T J)^+ with the columns scaled to unit norm, and the parameters
    the data do not see: those with a component along a direction whose
    relative singular value is below 1e-10 (or a zero column). Their rows
    and columns of the returned matrix are 0.

    Returns
    -------
    cov : ndarray
    blind : ndarray of bool
    """
    norms = np.linalg.norm(jac, axis=0)
    safe = np.where(norms == 0, 1.0, norms)
    _, s, vt = np.linalg.svd(jac / safe, full_matrices=False)
    keep = s > 1e-10 * s[0]
    cov = (vt[keep].T / s[keep] ** 2) @ vt[keep] / np.outer(safe, safe)
    blind = (norms == 0) | (np.abs(vt[~keep]) > 1e-6).any(axis=0)
    cov[blind, :] = 0.0
    cov[:, blind] = 0.0
    return cov, blind


