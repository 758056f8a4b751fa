"""The search of an identification: a seeded global stage, then
``scipy.optimize.least_squares``, under a time budget."""

import math
import time
from dataclasses import replace

import numpy as np
from scipy import optimize
from scipy.stats import qmc

from mrdamper.studies.identification.fit import finish
from mrdamper.studies.identification.model import (BOX, FD_STEP, FITTED, MBW_RATIOS,
                                           REVIEWED,
                                           SCHEDULED, Problem, cost,
                                           residual)
from mrdamper.engine.simulation import SimulationError
from mrdamper.studies.sweep import default_workers, sweep
from mrdamper.constants.thesis import TABLE_3_1
from mrdamper.constants.units import UNKNOWN_COMMAND
from mrdamper.constants.zoo import PARAMETERS
from mrdamper.studies.identification.trace import FIT_SOLVER


class _OutOfTime(Exception):
    """The time budget is spent."""



class _Search:
    """Evaluations of one problem under a time budget, keeping the best."""

    def __init__(self, problem, budget_s, progress, workers, executor,
                 started, given=None):
        self.problem, self.budget_s = problem, budget_s
        self.given = budget_s if given is None else given
        self.progress = progress or (lambda line: None)
        self.workers, self.executor = workers, executor
        self.started = started
        self.evaluations = 0
        self.best = (math.inf, None)          # (rms, q)

    def elapsed(self):
        return time.perf_counter() - self.started

    def check(self):
        if self.elapsed() > self.budget_s:
            raise _OutOfTime

    def map(self, function, points, problem=None):
        self.evaluations += len(points)
        problem = problem or self.problem
        return sweep(function, [(problem, tuple(q)) for q in points],
                     executor=self.executor, workers=self.workers)

    def say(self, line):
        self.progress(f"identify {self.problem.model}: {line} "
                      f"[{self.elapsed():.1f} s of the {self.given:g} s "
                      f"budget]")

    def note(self, rms, q):
        if rms < self.best[0]:
            self.best = (rms, np.array(q, dtype=float))

    # -- global stage --------------------------------------------------------
    def global_stage(self, points, share, problem=None):
        """Evaluate ``points`` in batches (two per worker) until done or
        ``share`` of the budget is spent (at least one batch runs); returns
        [(rms, q)] sorted by cost. ``problem`` (default: the search's own)
        is the one the points are costed on: the search's over the first
        :data:`SEED_DURATION_S` of its trace (:meth:`seeding`)."""
        results = []
        batch = max(1, self.workers) * 2
        for start in range(0, len(points), batch):
            if results and self.elapsed() > share * self.budget_s:
                self.say(f"global stage stopped by the budget after "
                         f"{len(results)} of {len(points)} starts")
                break
            chunk = points[start:start + batch]
            for q, (rms, _) in zip(chunk, self.map(cost, chunk, problem)):
                results.append((rms, np.asarray(q)))
                if problem is None:
                    self.note(rms, q)
            best = min(rms for rms, _ in results)
            self.say(f"global stage {len(results)}/{len(points)} starts, "
                     f"best RMS {best:.4g} N"
                     + ("" if problem is None else
                        f" (on the first {problem.trace.duration:.3g} s)"))
        return sorted(results, key=lambda r: r[0])

    def seeding(self):
        """The search's problem over the first :data:`SEED_DURATION_S` of
        its trace."""
        return replace(self.problem,
                       trace=self.problem.trace.head(SEED_DURATION_S))

    # -- local stage ---------------------------------------------------------
    def residual(self, q):
        self.check()
        r = self.map(residual, [q])[0]
        if r is None:
            return np.full(len(self.problem.trace.fitted_F), 1e6)
        self.note(float(np.sqrt(np.mean(r ** 2))), q)
        return r

    def jacobian(self, q, r0=None):
        """Forward differences of the projected residual, in parallel."""
        self.check()
        low, high = self.problem.bounds()
        step = self.problem.fd_step
        steps = np.where(q + step <= high, step, -step)
        points = [q + h * e for h, e in zip(steps, np.eye(len(q)))]
        if r0 is None:
            points.append(q)
        values = self.map(residual, points)
        base = values.pop() if r0 is None else r0
        if base is None or any(v is None for v in values):
            return np.zeros((len(self.problem.trace.fitted_F), len(q)))
        return np.column_stack([(v - base) / h for v, h in zip(values, steps)])

    def local_stage(self, q0, label):
        """``least_squares`` from ``q0``; returns (q, converged)."""
        low, high = self.problem.bounds()
        q0 = np.clip(q0, low, high)
        cache = {}

        def fun(q):
            r = self.residual(q)
            cache["q"], cache["r"] = np.array(q), r
            rms = float(np.sqrt(np.mean(r ** 2)))
            self.say(f"{label}, evaluation {self.evaluations}, RMS "
                     f"{rms:.6g} N")
            return r

        def jac(q):
            r0 = cache["r"] if np.array_equal(cache.get("q"), q) else None
            return self.jacobian(q, r0)

        try:
            result = optimize.least_squares(
                fun, q0, jac=jac, bounds=(low, high), method="trf",
                x_scale=1.0, ftol=1e-6, xtol=1e-5, gtol=1e-8,
                max_nfev=200)
            return result.x, bool(result.status > 0)
        except _OutOfTime:
            self.say(f"{label} stopped by the budget")
            return self.best[1], False


def sobol_points(problem, count, seed):
    """``count`` scrambled Sobol points of the problem's nonlinear box
    (seeded), in the order drawn."""
    low, high = problem.bounds()
    sampler = qmc.Sobol(d=len(low), scramble=True, seed=seed)
    points = qmc.scale(sampler.random(count), low, high)
    # every start has the spring at rest at x = 0 (the local stage moves it)
    points[:, [k for k, name in enumerate(problem.nonlinear)
               if name == "x0"]] = 0.0
    return list(points)


def _held(trace, model, fit_n):
    """Parameters the trace cannot carry, held at a value, and why."""
    table = PARAMETERS[model]
    fixed, reasons = {}, []
    if not fit_n and model not in REVIEWED:
        fixed["n"] = 2.0
    current = trace.constant_current()
    pairs = SCHEDULED[model]
    if current == 0.0:
        for _, slope in pairs:
            fixed[slope] = 0.0
        fixed["eta"] = float(table["eta"])
    if current == 0.0 and trace.command_unit == UNKNOWN_COMMAND:
        reasons.append(
            f"the command is unknown and constant (--command unknown): the "
            f"fit is a passive damper, whose coefficients are the offsets "
            f"({', '.join(a for a, _ in pairs)}); the slopes are held at 0 "
            f"and eta at the default")
    elif current == 0.0:
        reasons.append(
            f"the current is 0 throughout, so the slopes "
            f"{', '.join(b for _, b in pairs)} and the filter rate eta have "
            f"no effect on the force: the slopes are held at 0 and eta at "
            f"{'Table 3.1' if model in TABLE_3_1 else 'the default'}'s "
            f"{table['eta']:g} 1/s")
    elif current is not None:
        reasons.append(
            f"the current is {current:g} A throughout, so the data determine "
            f"the coefficients at {current:g} A ("
            + ", ".join(f"{a} + {b} * {current:g}" for a, b in pairs)
            + ", see the invariants) but barely how each splits into offset "
              "and slope: only the start-up transient of the current filter "
              "separates them")
    return fixed, reasons



#: Seconds of a trace the global stages rank their starts on (and the
#: modified model's Bouc-Wen stage fits): a start's cost on the first 5 s
#: of a measured record ranks it as on the whole (the record is
#: stationary white noise), at a fraction of a run's cost; the local stage
#: then fits the whole trace. On ranran_50's 17.25 s of training this is
#: what keeps the modified model's identification within two minutes
#: (docs/evidence.md).
SEED_DURATION_S = 5.0

#: How :func:`identify` treats the state at the first sample.
INITIAL_STATES = ("auto", "rest", "estimate")

#: Share of the trace's samples, at its start, whose residual tells a
#: trace not from rest (:func:`_not_from_rest`).
HEAD_SHARE = 0.1

#: A fit from rest whose RMS residual over the trace's first
#: :data:`HEAD_SHARE` exceeds this many times that over the rest is refitted
#: with the initial state estimated (``initial_state="auto"``).
HEAD_RATIO = 3.0

#: Share of the budget the from-rest stages may use when the initial state
#: may still have to be estimated (``initial_state="auto"``).
FROM_REST_SHARE = 0.75


def identify(trace, model, fit_n=False, budget_s=300.0, seed=0,
             progress=None, workers=None, executor=None, scale_A=None,
             global_points=None, starts=None, solver=FIT_SOLVER,
             initial_state="auto", backend=None, fd_step=FD_STEP):
    """Fit ``model``'s parameters to ``trace`` from a cold start.

    Parameters
    ----------
    trace : Trace
    model : str
        ``"bw"``, ``"mbw"`` or a model of the Chapter 2 review
        (:data:`mrdamper.studies.identification.model.REVIEWED`).
    fit_n : bool
        Fit the exponent n too (else n = 2).
    budget_s : float
        Wall-clock budget (s). The global stage stops at 40 % of it (for
        the modified model: the Bouc-Wen stage at 60 %, the seeds around it
        at 70 %), the local stage when it is spent; the final confidence
        step (one Jacobian) always runs.
    seed : int
        Seed of the global stage's Sobol sample.
    progress : callable, optional
        Called with one line of text per step.
    workers, executor
        Where the parallel evaluations run (:func:`mrdamper.studies.sweep.sweep`).
    scale_A : float, optional
        The value A is held at in :attr:`Fit.params`; defaults to Table
        3.1's A of the model.
    global_points : int, optional
        Points of the global stage (default 32 for the Bouc-Wen model, 64
        with n; 16 seeds for the modified model's second stage).
    starts : int, optional
        Local fits from the best distinct points of the global stage
        (default 2 for the Bouc-Wen model, 1 for the modified model, whose
        local fit costs ten times more).
    solver : mrdamper.engine.simulation.Solver
    initial_state : str
        ``"rest"``: every run starts at rest (all states 0) at the first
        sample. ``"estimate"``: the state at the first sample (u, z and the
        modified model's y) is fitted too, as extra searched unknowns, in a
        local stage after the fit from rest. ``"auto"`` (the default): from
        rest, then, if the residual over the first :data:`HEAD_SHARE` of
        the trace exceeds :data:`HEAD_RATIO` times that over the rest (a
        trace cut from a running test), estimated; a warning says so when
        that changes the fit.
    backend : str, optional
        The backend of every run (:class:`mrdamper.engine.simulation.Scenario`).
    fd_step : float
        The finite-difference step of the Jacobian (:data:`FD_STEP`; on a
        measured record run with looser tolerances,
        :data:`MEASURED_FD_STEP`).

    Returns
    -------
    Fit
    """
    if model not in FITTED:
        raise ValueError(f"model must be one of {sorted(FITTED)}, got "
                         f"{model!r}")
    if initial_state not in INITIAL_STATES:
        raise ValueError(f"initial_state must be one of {INITIAL_STATES}, "
                         f"got {initial_state!r}")
    if len(trace.parts()) > 1:
        # several records: each runs from rest, as its test did
        if initial_state == "estimate":
            raise ValueError("initial_state='estimate' fits one trace's "
                             "state at its first sample; several records "
                             "each run from rest")
        initial_state = "rest"
    workers = workers or default_workers()
    fixed, reasons = _held(trace, model, fit_n)
    problem = Problem(model, trace, fit_n, fixed, solver, backend=backend,
                      fd_step=fd_step or FD_STEP)
    compiled_s = _compile(problem)
    started = time.perf_counter()
    share = FROM_REST_SHARE if initial_state == "auto" else 1.0
    search = _Search(problem, share * budget_s, progress, workers, executor,
                     started, budget_s)
    if compiled_s is not None:
        search.say(f"the diagrams compiled in {compiled_s:.1f} s, before "
                   f"the budget's clock started")
    search.say(f"{len(trace.fitted_F)} samples over {trace.duration:g} s, "
               f"{len(problem.nonlinear)} searched and "
               f"{len(problem.linear)} linear parameters")
    if not problem.nonlinear:
        # a force linear in every parameter left (a force map's at a zero
        # command, where eta and the slopes are held): one least-squares
        # solve is the fit
        search.note(cost((problem, ()))[0], ())
        search.evaluations += 1
        ranked = []
    elif model == "bw":
        count = global_points or (64 if fit_n else 32)
        ranked = search.global_stage(sobol_points(problem, count, seed), 0.4,
                                     search.seeding())
    elif model in REVIEWED:
        # few searched parameters (eta and at most two more): 8, 16, 32
        count = global_points or 2 ** (2 + len(problem.nonlinear))
        ranked = search.global_stage(sobol_points(problem, count, seed), 0.4,
                                     search.seeding())
    else:
        ranked = _modified_seeds(search, problem, fit_n, seed, global_points)
    converged = False
    starts = starts or (2 if model == "bw" else 1)
    for k, (_, q0) in enumerate(_distinct(ranked, problem, starts)):
        if search.elapsed() > search.budget_s:
            break
        _, ok = search.local_stage(q0, f"local fit {k + 1}")
        converged = converged or ok
    best_q = search.best[1]
    if best_q is None:
        raise SimulationError(f"identify {model}: no simulation of the trace "
                              f"succeeded")
    search.budget_s = budget_s
    if initial_state != "rest":
        head = None if initial_state == "estimate" else _not_from_rest(
            problem, best_q)
        search.evaluations += initial_state == "auto"
        if initial_state == "estimate" or head is not None:
            problem, best_q, converged, note = _estimate_initial(
                search, problem, best_q, converged, head,
                initial_state == "auto")
            reasons = reasons + ([note] if note else [])
    return finish(search, problem, best_q, converged, reasons,
                   scale_A if scale_A is not None
                   else PARAMETERS[model].get("A"),
                   trace.constant_current())


def _compile(problem):
    """Compile the diagrams the fit runs (over the whole trace and over
    the head its global stage ranks starts on, and the modified model's
    Bouc-Wen stage's; :meth:`Problem.prepare`, no run), in this process,
    before the budget's clock starts: from a cold cache that
    takes tens of seconds, which would otherwise be spent of the budget
    (the worker processes, forked from this one, find the compiled code).
    The seconds it took, or None on the Python backend, which compiles
    nothing."""
    from mrdamper.engine.backends import chosen
    if chosen(problem.backend) != "compiled":
        return None
    begun = time.perf_counter()
    head = problem.trace.head(SEED_DURATION_S)
    runs = [problem, replace(problem, trace=head)]
    if problem.model == "mbw":
        runs.append(_bouc_wen_stage(problem))
    for each in runs:
        # a diagram is compiled for the record it plays back
        low, high = each.bounds()
        each.prepare((low + high) / 2)
    return time.perf_counter() - begun


def _head(residual):
    """RMS of ``residual`` over the first :data:`HEAD_SHARE` of the samples
    and over the rest."""
    count = max(int(HEAD_SHARE * len(residual)), 1)
    rms = lambda r: float(np.sqrt(np.mean(r ** 2)))
    return rms(residual[:count]), rms(residual[count:])


def _not_from_rest(problem, q):
    """(head, tail) RMS residuals of the fit from rest at ``q`` if they say
    the trace does not start from rest (:data:`HEAD_RATIO`), else None."""
    r = residual((problem, tuple(q)))
    if r is None:
        return None
    head, tail = _head(r)
    floor = 1e-9 * float(np.sqrt(np.mean(problem.trace.fitted_F ** 2)))
    return (head, tail) if head > HEAD_RATIO * tail + floor else None


def _estimate_initial(search, problem, q, converged, head, auto):
    """A local fit with the initial state searched too, from the fit from
    rest at ``q`` (the state at rest); returns (problem, q, converged,
    warning or None). With ``auto`` the estimate is kept only where it
    lowers the RMS error by a third or more."""
    estimated = replace(problem, initial=True)
    if not estimated.initial_names:
        # no state the force depends on (the command filter's at a zero
        # command): nothing to estimate
        return problem, q, converged, None
    start = np.concatenate([q, estimated.at_rest()])
    before = search.best[0]
    stage = _Search(estimated, search.budget_s, search.progress,
                    search.workers, search.executor, search.started,
                    search.given)
    if stage.elapsed() > stage.budget_s:
        if not auto:
            return problem, q, converged, (
                "no budget was left to estimate the initial state: the fit "
                "is from rest")
        return problem, q, converged, (
            f"the trace may not start from rest (the fit from rest has an "
            f"RMS error of {head[0]:.4g} N over its first "
            f"{100 * HEAD_SHARE:g} % against {head[1]:.4g} N after), but no "
            f"budget was left to estimate its initial state")
    stage.say("local fit with the initial state estimated"
              + (f" (RMS error from rest {head[0]:.4g} N over the first "
                 f"{100 * HEAD_SHARE:g} % of the trace, {head[1]:.4g} N "
                 f"after)" if head else ""))
    stage.note(*cost((estimated, tuple(start))))
    q_new, ok = stage.local_stage(start, "local fit with the initial state")
    search.evaluations += stage.evaluations + 1
    rms_new, q_new = stage.best
    if q_new is None or (auto and not rms_new < before / 1.5):
        return problem, q, converged, None
    state = estimated.initial_state(q_new)
    described = (f"u0 = {state[0]:.4g} A, z0 = {state[1]:.4g} z_max"
                 + (f", y0 - x = {state[2] - problem.trace.x[0]:.4g} m"
                    if len(state) > 2 else ""))
    if auto:
        note = (f"the trace does not start from rest (the fit from rest has "
                f"an RMS error of {head[0]:.4g} N over its first "
                f"{100 * HEAD_SHARE:g} % against {head[1]:.4g} N after, "
                f"{before:.4g} N in all): its state at the first sample was "
                f"estimated ({described}), RMS error {rms_new:.4g} N")
    else:
        note = None
    return estimated, q_new, ok, note


def _distinct(ranked, problem, count):
    """The best ``count`` finite points of ``ranked``, at least 5 % of the
    box apart from each other."""
    low, high = problem.bounds()
    chosen = []
    for rms, q in ranked:
        if not math.isfinite(rms):
            continue
        if all(np.max(np.abs(q - p) / (high - low)) > 0.05 for _, p in chosen):
            chosen.append((rms, q))
        if len(chosen) == count:
            break
    return chosen


def _bouc_wen_stage(problem):
    """The Bouc-Wen problem the modified model's seeds come from
    (:func:`_modified_seeds`): the first :data:`SEED_DURATION_S` of the
    trace, n, eta and x0 held as the modified model holds them (and the
    slopes at a zero current)."""
    held = {k: v for k, v in problem.fixed.items() if k in ("x0", "n", "eta")}
    if problem.fixed.get("alpha_b") == 0.0:          # zero current
        held.update({b: 0.0 for _, b in SCHEDULED["bw"]})
    return Problem("bw", problem.trace.head(SEED_DURATION_S), problem.fit_n,
                   held, problem.solver, backend=problem.backend,
                   fd_step=problem.fd_step)


def _modified_seeds(search, problem, fit_n, seed, count):
    """Global stage of the modified model: fit the Bouc-Wen model to the
    trace's first :data:`SEED_DURATION_S` (its own global and local
    stages), then seed the modified model
    around it (c1 from 2 to 1000 times c0, c1b/c1a and k0/c1a over their
    boxes, Sobol), returning the seeds ranked by their cost."""
    bw = _bouc_wen_stage(problem)
    stage = _Search(bw, 0.6 * search.budget_s, search.progress,
                    search.workers, search.executor, search.started,
                    search.given)
    stage.say("Bouc-Wen stage: seeds for the modified model")
    ranked = stage.global_stage(sobol_points(bw, 64 if fit_n else 32, seed),
                                0.25)
    _, start = ranked[0]
    q_bw, _ = stage.local_stage(start, "Bouc-Wen stage local fit")
    search.evaluations += stage.evaluations
    _, c_bw = cost((bw, tuple(q_bw)))
    search.evaluations += 1
    p_bw = bw.params(q_bw, c_bw)

    count = count or 16
    sampler = qmc.Sobol(d=3, scramble=True, seed=seed + 1)
    unit = sampler.random(count)
    seeds = []
    for u1, u2, u3 in unit:
        c0a = max(p_bw["c0a"], 1e-3)
        c1a = c0a * 10.0 ** (math.log10(2.0) + u1 * (3.0 - math.log10(2.0)))
        factor = (c1a + c0a * c1a / (c1a - c0a)) / c1a
        p = {"alpha_a": p_bw["alpha_a"] * factor,
             "alpha_b": p_bw["alpha_b"] * factor,
             "c0a": p_bw["c0a"] * factor, "c0b": p_bw["c0b"] * factor,
             "c1a": c1a, "c1b": c1a * 10.0 ** (-3.0 + 3.5 * u2),
             "k0": c1a * 10.0 ** (-6.0 + 7.0 * u3), "k1": p_bw["k0a"],
             "A": p_bw["A"], "beta": p_bw["beta"], "gamma": p_bw["gamma"],
             "n": p_bw["n"], "eta": p_bw.get("eta", problem.fixed.get("eta"))}
        for name, value in problem.fixed.items():
            p[name] = value
        floor = {r: 10.0 ** BOX[f"log10_{r}/c1a"][0] * c1a
                 for r in MBW_RATIOS}
        p = {k: (max(v, floor[k]) if k in floor and k not in problem.fixed
                 else v) for k, v in p.items()}
        q, _ = problem.vector(p)
        low, high = problem.bounds()
        seeds.append(np.clip(q, low, high))
    search.say(f"modified model: {len(seeds)} seeds around the Bouc-Wen fit")
    return search.global_stage(seeds, 0.7, search.seeding())


