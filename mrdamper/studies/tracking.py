"""Force tracking (Section 4.3): scenarios, scores, the appendix trials and
automatic tuning of the gains B and G of Eq 3.1."""

from dataclasses import dataclass, fields as fields_of, replace

import control as ct
import numpy as np
from scipy import optimize
from scipy.stats import qmc

from mrdamper.diagrams.force_tracking import loop_params
from mrdamper.engine.runs import run
from mrdamper.engine.simulation import Scenario, Solver
from mrdamper.studies.sweep import sweep
from mrdamper.studies.tuning import GLOBAL_POINTS, LOCAL_EVALUATIONS
from mrdamper.constants.thesis import (APPENDIX_TRIALS, DURATION_S, EXCITATION,
                                       ONE_NUMBER_FOR_TWO, TRACKING)
from mrdamper.constants.validation import ParameterError, validate_params

#: Bounds of the tuning search: log10 of B (A/N) and G (-). B from 1e-5 A/N
#: (1 A takes 1e5 N of error: off) to 0.1 A/N (5 A for 50 N of error; above
#: it the law chatters between Imin and Imax, costs many solver steps, and
#: gains under 2 N of RMS error, measured); G from -1 to 2 (G = 1 asks for
#: F = Fc in the high-gain limit).
TUNING_BOUNDS = {"log10_gain_b": (-5.0, -1.0), "gain_g": (-1.0, 2.0)}


#: Solver of the tuning runs. With the switching located (see
#: :func:`switching_surfaces`), the RMS error it gives differs from the
#: default solver's (rtol = atol = 1e-10) by under 4e-7 N over 15 runs
#: spread across the tuning range and the three waveforms, at a half to a
#: sixth of the time; the winner is scored again with the default solver.
TUNING_SOLVER = Solver("LSODA", rtol=1e-8, atol=1e-8, max_step=0.01)


def tracking_scenario(waveform, gain_b=None, gain_g=None, model="bw",
                      duration=DURATION_S, name=None, samples_per_second=None,
                      omega=EXCITATION["omega"], excitation=None,
                      damper_params=None, backend=None, **loop):
    """A run of the loop of Fig 3.21 under x = sin(omega t) m, or under
    ``excitation`` (a :class:`mrdamper.files.inputs.Excitation`; ``omega`` then
    sets only the desired force's default period), with the damper's
    parameters overridden by ``damper_params``.

    The desired force and controller parameters are
    :func:`mrdamper.diagrams.force_tracking.loop_params`' (Section 4.3's gains
    for
    the waveform unless given, the excitation's period unless ``period`` is
    given, the sign-matching phase; ``loop`` may give ``amplitude``,
    ``period``, ``i_min`` and ``i_max``). Where the desired force jumps and
    where the current switches, the blocks declare themselves. ``backend``
    is the scenario's (:class:`mrdamper.engine.simulation.Scenario`).

    Raises
    ------
    mrdamper.constants.validation.ParameterError
        For a parameter out of its range (``i_min`` above ``i_max``).
    """
    params = loop_params(waveform, omega, gain_b, gain_g, **loop)
    if excitation is None:
        params["omega"] = omega
    validate_params(params)
    return Scenario(
        name or f"tracking/{waveform}", model=model, duration=duration,
        samples_per_second=samples_per_second,
        params={**(damper_params or {}), **params}, waveform=waveform,
        excitation=excitation, backend=backend)


#: Where each setting of Section 4.3's runs comes from: the thesis
#: (amplitude, gains, current limits) or an assumption the project makes
#: where it gives none (period, phase, stop time).
SETTING_SOURCES = {
    "amplitude_N": "thesis, Section 4.3: 'the peak force for maximum "
                   "current is approximately 950N'",
    "period_s": "assumed: the excitation's, 2 pi / omega = 2 pi s (the "
                "thesis gives none)",
    "phase_rad": "assumed: the phase that keeps the desired force's sign on "
                 "the excitation velocity's (the thesis gives none)",
    "i_min_A": "thesis, Section 4.2: currents from 0 A to 5 A",
    "i_max_A": "thesis, Section 4.2 (and Section 4.3: 'for maximum current "
               "only')",
    "gains": "thesis, Section 4.3",
    "duration_s": "assumed: Simulink's default stop time, 10 s",
}


def tracking_settings():
    """The settings Section 4.3's runs use (:data:`mrdamper.studies.
    scenarios.TRACKING_RUNS`, built by :func:`tracking_scenario` from
    :func:`mrdamper.diagrams.force_tracking.loop_params`), one row per
    waveform: the
    desired force's amplitude (N), period (s) and phase (rad, and in units
    of pi), Eq 3.1's limits (A) and gains, the stop time (s), and
    ``one_number_for_two``: the thesis prints one number for both the
    desired and the actual peak
    (:data:`mrdamper.constants.thesis.ONE_NUMBER_FOR_TWO`). Where each
    comes from: :data:`SETTING_SOURCES`."""
    rows = []
    for waveform, thesis in TRACKING.items():
        scenario = tracking_scenario(waveform)
        p = scenario.params
        rows.append({
            "waveform": waveform, "figure": thesis["figure"],
            "amplitude_N": p["Fc_amplitude"], "period_s": p["Fc_period"],
            "phase_rad": p["Fc_phase"], "phase_over_pi": p["Fc_phase"] / np.pi,
            "i_min_A": p["i_min"], "i_max_A": p["i_max"],
            "gain_b": p["gain_b"], "gain_g": p["gain_g"],
            "duration_s": scenario.duration,
            "one_number_for_two": waveform in ONE_NUMBER_FOR_TWO})
    return rows


#: Fewest samples per period of the desired force on the score's grid.
MIN_SAMPLES_PER_PERIOD = 200

#: Most samples the score's window may hold when the run is extended for
#: it (a period so long that scoring two of them is out of proportion).
MAX_EXTENDED_SAMPLES = 10_000_000


@dataclass(frozen=True)
class ScoreWindow:
    """The whole periods a tracking run is scored over: t in [start_s,
    end_s] = [T, T + k T], T the desired force's period, k = ``periods``
    (>= 1), on a uniform grid of ``samples_per_period`` samples per period
    with both ends on it."""
    start_s: float
    end_s: float
    periods: int
    samples_per_period: int

    def times(self):
        """The window's uniform grid, both ends included exactly."""
        return np.linspace(self.start_s, self.end_s,
                           self.periods * self.samples_per_period + 1)


def check_scorable(scenario):
    """Raise :class:`mrdamper.constants.validation.ParameterError` for a
    tracking
    scenario whose score cannot be computed: a duration or a desired-force
    period that is not a finite number > 0, or a period so long that the
    run extended to two of them would hold more than
    :data:`MAX_EXTENDED_SAMPLES` samples. A duration shorter than two
    periods is scorable: the run is extended for the score
    (:func:`score_window`)."""
    period = scenario.params.get("Fc_period")
    if period is None or not np.isfinite(period) or not period > 0:
        raise ParameterError("Fc_period", period, "a finite number > 0")
    duration = scenario.duration
    if not np.isfinite(duration) or not duration > 0:
        raise ParameterError("duration", duration, "a finite number > 0")
    if duration < 2 * period and (2 * period * scenario.samples_per_second
                                  > MAX_EXTENDED_SAMPLES):
        raise ParameterError(
            "Fc_period", period, f"<= {MAX_EXTENDED_SAMPLES / 2 / scenario.samples_per_second:g} s: "
            f"the score runs two periods, {MAX_EXTENDED_SAMPLES:g} samples "
            f"at most")


def score_window(scenario):
    """The window of the score of ``scenario``: the k >= 1 whole periods
    after the first that fit in ``scenario.duration``, or the second period
    alone where the duration holds none (the run is then extended to 2 T
    for the score). The grid has as many samples per period as the
    scenario's output rate gives (rounded up), at least
    :data:`MIN_SAMPLES_PER_PERIOD`."""
    check_scorable(scenario)
    period = float(scenario.params["Fc_period"])
    whole = int(np.floor(scenario.duration / period + 1e-9))
    periods = max(whole - 1, 1)
    per_period = max(int(np.ceil(period * scenario.samples_per_second - 1e-9)),
                     MIN_SAMPLES_PER_PERIOD)
    return ScoreWindow(period, period * (periods + 1), periods, per_period)


@dataclass(frozen=True)
class ScoringRun(Scenario):
    """``requested`` run for its score: to the end of its
    :class:`ScoreWindow` (``window``) when that lies past the requested
    duration, with output on the requested output times (unless not
    ``with_trace``) and on the window's grid."""
    requested: Scenario | None = None
    window: ScoreWindow | None = None
    with_trace: bool = True

    def times(self):
        window = self.window.times()
        if not self.with_trace:
            return window
        return np.union1d(self.requested.times(), window)


def scoring_run(scenario, with_trace=True):
    """The :class:`ScoringRun` of ``scenario``: its simulation gives the
    score's window and, ``with_trace``, the requested trace."""
    window = score_window(scenario)
    duration = (max(scenario.duration, window.end_s) if with_trace
                else window.end_s)
    fields = {f.name: getattr(scenario, f.name) for f in fields_of(Scenario)}
    return ScoringRun(**{**fields, "duration": duration},
                      requested=scenario, window=window,
                      with_trace=with_trace)


@dataclass(frozen=True)
class TrackingScore:
    """How well the damper force F followed the desired force Fc over whole
    periods of the desired force, t in [``window_start_s``,
    ``window_end_s``] (``periods`` of them; the first period is skipped),
    from a run of ``run_duration_s`` (longer than the requested run where
    that holds no whole period after the first).

    Means over the window are trapezoid-rule integrals over its uniform
    grid, divided by the window's length: the RMS error is
    sqrt(int (F - Fc)^2 dt / (end - start)), ``relative_rms_error`` that
    over the desired force's RMS, ``time_at_imax`` the fraction of the
    window where i >= Imax. The peaks are the largest samples of the
    window's grid."""
    window_start_s: float
    window_end_s: float
    periods: int
    run_duration_s: float
    desired_peak_N: float
    actual_peak_N: float
    rms_error_N: float
    relative_rms_error: float
    time_at_imax: float

    def as_dict(self):
        return {k: (v if isinstance(v, int) else float(round(v, 6)))
                for k, v in self.__dict__.items()}


def _window_mean(values):
    """The trapezoid-rule mean of ``values`` sampled on a uniform grid
    (both ends weighted 1/2)."""
    values = np.asarray(values, dtype=float)
    return float((np.sum(values) - 0.5 * (values[0] + values[-1]))
                 / (len(values) - 1))


def tracking_score(response, scenario):
    """Score a tracking run over the whole periods of :func:`score_window`.

    ``response`` is the simulation of ``scoring_run(scenario)`` (or of a
    :class:`ScoringRun` given as ``scenario``), whose output times hold the
    window's grid. A response without them (a plain run of ``scenario``)
    is not scored from: the scoring run is simulated instead, which costs
    one more run (:func:`score_run` gives the trace and the score from
    one)."""
    if not isinstance(scenario, ScoringRun):
        scenario = scoring_run(scenario)
    window = scenario.window
    grid = window.times()
    at = np.flatnonzero(on_grid(response.time, grid))
    if len(at) != len(grid):
        response = run(scoring_run(scenario.requested, with_trace=False))
        at = np.flatnonzero(on_grid(response.time, grid))
    desired = response.outputs["Fc"][at]
    actual = response.outputs["F"][at]
    current = response.outputs["i"][at]
    rms_error = np.sqrt(_window_mean((actual - desired) ** 2))
    desired_rms = np.sqrt(_window_mean(desired ** 2))
    at_imax = current >= scenario.params["i_max"] - 1e-9
    return TrackingScore(
        window_start_s=float(window.start_s),
        window_end_s=float(window.end_s),
        periods=int(window.periods),
        run_duration_s=float(response.time[-1]),
        desired_peak_N=float(np.max(desired)),
        actual_peak_N=float(np.max(actual)),
        rms_error_N=float(rms_error),
        relative_rms_error=float(rms_error / desired_rms),
        time_at_imax=_window_mean(at_imax))


def on_grid(times, grid):
    """Which of ``times`` are points of ``grid``, a uniform grid
    (``numpy.linspace``): a mask, ``numpy.isin(times, grid)``, found by
    comparing each time with the grid's points nearest it (its index
    computed, not searched for)."""
    times = np.asarray(times, dtype=float)
    if len(grid) < 2:
        return np.isin(times, grid)
    step = (grid[-1] - grid[0]) / (len(grid) - 1)
    nearest = np.rint((times - grid[0]) / step)
    np.clip(nearest, 0, len(grid) - 1, out=nearest)
    nearest = nearest.astype(np.int64)
    found = grid[nearest] == times
    for neighbour in (nearest - 1, nearest + 1):
        np.clip(neighbour, 0, len(grid) - 1, out=neighbour)
        found |= grid[neighbour] == times
    return found


def trace_of(response, scenario):
    """The part of a :class:`ScoringRun`'s ``response`` at the requested
    scenario's output times (t from 0 to its duration, at its rate)."""
    keep = on_grid(response.time, scenario.requested.times())
    requested = scenario.requested

    def kept(values):
        return np.compress(keep, values, axis=-1)
    return ct.TimeResponseData(
        kept(response.time), kept(response.y), kept(response.x),
        kept(response.u), output_labels=response.output_labels,
        state_labels=response.state_labels,
        input_labels=response.input_labels, sysname=response.sysname,
        params=response.params, issiso=False,
        title=f"{requested.name}: {response.sysname}")


def score_run(scenario, on_chunk=None):
    """Simulate ``scenario`` once for its trace and its score; with
    ``on_chunk``, in chunks (:func:`mrdamper.engine.simulation.chunks`, the
    same result), each chunk's part of the trace given to ``on_chunk`` as
    the run proceeds.

    Returns
    -------
    response : control.TimeResponseData
        The run at ``scenario.times()`` (to ``scenario.duration``), as
        :func:`mrdamper.engine.runs.run` gives it.
    score : TrackingScore
        Over whole periods (:func:`score_window`); where the requested
        duration holds none after the first, the run was extended for the
        score to ``score.run_duration_s``.

    Raises
    ------
    mrdamper.constants.validation.ParameterError
        For a parameter out of its range, or a scenario
        :func:`check_scorable` refuses.
    """
    scored = scoring_run(scenario)
    if on_chunk is None:
        response = run(scored)
    else:
        response = _run_in_chunks(scored, on_chunk)
    return trace_of(response, scored), tracking_score(response, scored)


def _run_in_chunks(scored, on_chunk):
    """:func:`run` of the :class:`ScoringRun` ``scored``, chunk by chunk,
    each chunk's trace (:func:`trace_of`) given to ``on_chunk``."""
    from mrdamper.engine.runs import scenario_diagram
    from mrdamper.engine.simulation import chunks
    parts = []
    for chunk in chunks(scenario_diagram(scored), scored):
        parts.append(chunk)
        trace = trace_of(chunk, scored)
        if len(trace.time):
            on_chunk(trace)
    first = parts[0]
    joined = [np.concatenate([getattr(p, k) for p in parts], axis=-1)
              for k in ("time", "y", "x", "u")]
    return ct.TimeResponseData(
        *joined, output_labels=first.output_labels,
        state_labels=first.state_labels, input_labels=first.input_labels,
        sysname=first.sysname, params=first.params, issiso=False,
        title=first.title)


def score_scenario(scenario):
    """The whole-period score of ``scenario``, from a run that gives the
    window only (a module-level function, so sweeps can pickle it)."""
    scored = scoring_run(scenario, with_trace=False)
    return tracking_score(run(scored), scored)


def best_trial(waveform, **options):
    """The appendix row with the lowest RMS error, and every row's score."""
    scenarios = trial_scenarios(waveform, **options)
    scores = sweep(score_scenario, scenarios)
    rows = [(no, b, g, score) for (no, b, g), score
            in zip(APPENDIX_TRIALS[waveform], scores)]
    return min(rows, key=lambda row: row[3].rms_error_N), rows


def trial_scenarios(waveform, **options):
    """One scenario per numbered (B, G) row of the appendix's table."""
    return [tracking_scenario(waveform, b, g,
                              name=f"trials/{waveform}/no_{no}", **options)
            for no, b, g in APPENDIX_TRIALS[waveform]]


class _BudgetSpent(Exception):
    """The local stage of :func:`tune` has run all its evaluations."""


def _with_gains(base, gains):
    gain_b, gain_g = float(gains[0]), float(gains[1])
    return replace(base, params={**base.params, "gain_b": gain_b,
                                 "gain_g": gain_g},
                   name=f"{base.name}/B={gain_b:.6g},G={gain_g:.6g}")


def tune(waveform, seed=0, global_points=GLOBAL_POINTS,
         local_evaluations=LOCAL_EVALUATIONS,
         executor=None, workers=None, progress=None, **options):
    """Gains B, G that minimise the RMS tracking error for ``waveform``.

    The search runs over (log10 B, G) inside :data:`TUNING_BOUNDS`: a seeded
    Latin-hypercube global stage of ``global_points`` runs (evaluated in
    parallel through :func:`mrdamper.studies.sweep.sweep`), then a bounded
    Nelder-Mead refinement from the best point that runs exactly
    ``local_evaluations`` new simulations (points met before are not run
    again and not counted; where Nelder-Mead meets its tolerances with runs
    left, it starts again from the best point with a simplex half the
    size, until the runs are spent or no new point is met). Each run is scored over
    whole periods (:func:`score_scenario`). ``options`` go to
    :func:`tracking_scenario`.

    Returns
    -------
    dict
        ``gain_b``, ``gain_g``, the winning :class:`TrackingScore` as
        ``score`` (run again with the default solver), ``evaluations`` (all
        runs of the search), ``global_evaluations``, ``local_evaluations``
        and whether Nelder-Mead ``converged`` (met its tolerances).

    Raises
    ------
    mrdamper.constants.validation.ParameterError
        For a parameter out of its range, before anything runs.
    """
    final = tracking_scenario(waveform, name=f"tuning/{waveform}", **options)
    check_scorable(final)
    base = replace(final, solver=TUNING_SOLVER)
    bounds = np.array([TUNING_BOUNDS["log10_gain_b"], TUNING_BOUNDS["gain_g"]])

    def gains(point):
        return (10.0 ** point[0], point[1])

    sampler = qmc.LatinHypercube(d=2, seed=seed)
    points = qmc.scale(sampler.random(global_points), bounds[:, 0], bounds[:, 1])
    scores = sweep(score_scenario, [_with_gains(base, gains(p)) for p in points],
                   executor=executor, workers=workers)
    cache = {tuple(p): s for p, s in zip(map(tuple, points), scores)}
    if progress:
        progress(f"tune {waveform}: global stage, {len(points)} runs, best "
                 f"RMS error {min(s.rms_error_N for s in scores):.1f} N")

    local_runs = 0

    def objective(point):
        nonlocal local_runs
        key = tuple(np.clip(point, bounds[:, 0], bounds[:, 1]))
        if key not in cache:
            if local_runs == local_evaluations:
                raise _BudgetSpent
            local_runs += 1
            cache[key] = score_scenario(_with_gains(base, gains(key)))
        return cache[key].rms_error_N

    start = points[int(np.argmin([s.rms_error_N for s in scores]))]
    step = 0.05 * (bounds[:, 1] - bounds[:, 0])
    converged = False
    while local_runs < local_evaluations:
        before = local_runs
        simplex = np.clip([start, start + [step[0], 0], start + [0, step[1]]],
                          bounds[:, 0], bounds[:, 1])
        try:
            result = optimize.minimize(
                objective, start, method="Nelder-Mead", bounds=bounds,
                options={"initial_simplex": simplex, "xatol": 1e-4,
                         "fatol": 0.05, "maxfev": 1_000_000,
                         "maxiter": 1_000_000})
        except _BudgetSpent:
            break
        # met its tolerances with runs left: start again from the best,
        # with a simplex half the size (the same one would retrace its path)
        converged = converged or bool(result.success)
        if local_runs == before:
            break
        start = np.array(min(cache, key=lambda k: cache[k].rms_error_N))
        step = step / 2
    best = min(cache, key=lambda k: cache[k].rms_error_N)
    if progress:
        progress(f"tune {waveform}: local stage, {local_runs} runs, "
                 f"{len(cache)} in all, RMS error "
                 f"{cache[best].rms_error_N:.1f} N")
    gain_b, gain_g = gains(best)
    return {"gain_b": float(gain_b), "gain_g": float(gain_g),
            "score": score_scenario(_with_gains(final, (gain_b, gain_g))),
            "evaluations": len(cache), "global_evaluations": len(points),
            "local_evaluations": local_runs, "converged": converged}


def tune_quietly(waveform, backend=None):
    """:func:`tune` with its defaults in one process, on ``backend`` (for a
    sweep over waveforms)."""
    return tune(waveform, workers=1, backend=backend)
