"""Force tracking (Section 4.3): scenarios, scores, the appendix trials and
automatic tuning of the gains B and G of Eq 3.1."""

from dataclasses import dataclass, replace

import numpy as np
from scipy import optimize
from scipy.stats import qmc

from diagrams.force_tracking import loop_params
from mrdamper.runs import run
from mrdamper.simulation import Scenario, Solver
from mrdamper.sweep import sweep
from mrdamper.thesis import APPENDIX_TRIALS, DURATION_S, EXCITATION
from mrdamper.validation import ParameterError, validate_params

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
                      duration=DURATION_S, name=None, samples_per_second=1000,
                      omega=EXCITATION["omega"], **loop):
    """A run of the loop of Fig 3.21 under x = sin(omega t) m.

    The desired force and controller parameters are
    :func:`diagrams.force_tracking.loop_params`' (Section 4.3's gains for
    the waveform unless given, the excitation's period unless ``period`` is
    given, the sign-matching phase; ``loop`` may give ``amplitude``,
    ``period``, ``i_min`` and ``i_max``). Where the desired force jumps and
    where the current switches, the blocks declare themselves.

    Raises
    ------
    mrdamper.validation.ParameterError
        For a parameter out of its range (``i_min`` above ``i_max``).
    """
    params = {**loop_params(waveform, omega, gain_b, gain_g, **loop),
              "omega": omega}
    validate_params(params)
    return Scenario(
        name or f"tracking/{waveform}", model=model, duration=duration,
        samples_per_second=samples_per_second, params=params,
        waveform=waveform)


@dataclass(frozen=True)
class TrackingScore:
    """How well the damper force F followed the desired force Fc over the
    window t >= ``window_start_s`` (the first period is skipped)."""
    window_start_s: float
    desired_peak_N: float
    actual_peak_N: float
    rms_error_N: float
    relative_rms_error: float
    time_at_imax: float

    def as_dict(self):
        return {k: float(round(v, 6)) for k, v in self.__dict__.items()}


def check_scorable(scenario):
    """Raise :class:`mrdamper.validation.ParameterError` for ``duration``
    unless the run is longer than the desired force's period, which the
    score skips."""
    period = scenario.params["Fc_period"]
    if not scenario.duration > period:
        raise ParameterError(
            "duration", scenario.duration, f"> the desired force's period "
            f"({period:g} s), which the score skips")


def tracking_score(response, scenario):
    """Score a tracking run: peaks, RMS error (N) and RMS error relative to
    the desired force's RMS, over the window that skips the first period;
    also the fraction of the window spent at Imax."""
    check_scorable(scenario)
    start = scenario.params["Fc_period"]
    window = response.time >= start
    desired = response.outputs["Fc"][window]
    actual = response.outputs["F"][window]
    current = response.outputs["i"][window]
    error = actual - desired
    rms_error = float(np.sqrt(np.mean(error ** 2)))
    return TrackingScore(
        window_start_s=float(start),
        desired_peak_N=float(np.max(desired)),
        actual_peak_N=float(np.max(actual)),
        rms_error_N=rms_error,
        relative_rms_error=rms_error / float(np.sqrt(np.mean(desired ** 2))),
        time_at_imax=float(np.mean(current >= scenario.params["i_max"]
                                   - 1e-9)))


def score_scenario(scenario):
    """Simulate and score (a module-level function, so sweeps can pickle it)."""
    return tracking_score(run(scenario), scenario)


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


def _with_gains(base, gains):
    gain_b, gain_g = float(gains[0]), float(gains[1])
    return replace(base, params={**base.params, "gain_b": gain_b,
                                 "gain_g": gain_g},
                   name=f"{base.name}/B={gain_b:.6g},G={gain_g:.6g}")


def tune(waveform, seed=0, global_points=16, local_evaluations=24,
         executor=None, workers=None, progress=None, **options):
    """Gains B, G that minimise the RMS tracking error for ``waveform``.

    The search runs over (log10 B, G) inside :data:`TUNING_BOUNDS`: a seeded
    Latin-hypercube global stage (evaluated in parallel through
    :func:`mrdamper.sweep.sweep`), then a bounded Nelder-Mead refinement from
    the best point. ``options`` go to :func:`tracking_scenario`.

    Returns
    -------
    dict
        ``gain_b``, ``gain_g``, the winning :class:`TrackingScore` as
        ``score``, ``evaluations`` and whether Nelder-Mead ``converged``.
    """
    final = tracking_scenario(waveform, name=f"tuning/{waveform}", **options)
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

    def objective(point):
        key = tuple(np.clip(point, bounds[:, 0], bounds[:, 1]))
        if key not in cache:
            cache[key] = score_scenario(_with_gains(base, gains(key)))
        return cache[key].rms_error_N

    start = points[int(np.argmin([s.rms_error_N for s in scores]))]
    step = 0.05 * (bounds[:, 1] - bounds[:, 0])
    simplex = np.clip([start, start + [step[0], 0], start + [0, step[1]]],
                      bounds[:, 0], bounds[:, 1])
    result = optimize.minimize(
        objective, start, method="Nelder-Mead", bounds=bounds,
        options={"maxfev": local_evaluations, "initial_simplex": simplex,
                 "xatol": 1e-4, "fatol": 0.05})
    best = min(cache, key=lambda k: cache[k].rms_error_N)
    if progress:
        progress(f"tune {waveform}: local stage, {len(cache)} runs in all, "
                 f"RMS error {cache[best].rms_error_N:.1f} N")
    gain_b, gain_g = gains(best)
    return {"gain_b": float(gain_b), "gain_g": float(gain_g),
            "score": score_scenario(_with_gains(final, (gain_b, gain_g))),
            "evaluations": len(cache), "converged": bool(result.success)}


def tune_quietly(waveform):
    """:func:`tune` with its defaults in one process (for a sweep over
    waveforms)."""
    return tune(waveform, workers=1)
