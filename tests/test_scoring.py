"""Tracking scores over whole periods of the desired force, and the budget
of the tuning's local stage."""

import numpy as np
import pytest
from scipy.integrate import trapezoid

from flat_models import flat_tracking
from mrdamper.studies import tracking
from mrdamper.engine.runs import run
from mrdamper.engine.simulation import Scenario
from mrdamper.studies.tracking import (TrackingScore, check_scorable, on_grid,
                               score_run, score_scenario, scoring_run,
                               trace_of, tracking_scenario, tracking_score,
                               tune)
from mrdamper.constants.validation import ParameterError

T = 2 * np.pi
GAINS = {"sine": (0.004, 0.2), "square": (0.003, -0.1),
         "sawtooth": (0.006, 0.5)}


def whole_period_rms(waveform, periods, per_period=6284):
    """RMS error, desired RMS and peaks over t in [T, T + periods T], from a
    plain run of (1 + periods) T on a grid with T on it, by numpy."""
    B, G = GAINS[waveform]
    end = (1 + periods) * T
    count = (1 + periods) * per_period
    plain = Scenario(f"plain/{waveform}", duration=end,
                     samples_per_second=count / end,
                     params=tracking_scenario(waveform, B, G).params,
                     waveform=waveform)
    r = run(plain)
    assert len(r.time) == count + 1
    w = slice(per_period, None)
    t = r.time[w]
    assert t[0] == pytest.approx(T, abs=1e-12)
    assert t[-1] == pytest.approx(end, abs=1e-12)
    Fc, F = r.outputs["Fc"][w], r.outputs["F"][w]
    span = t[-1] - t[0]
    return (np.sqrt(trapezoid((F - Fc) ** 2, t) / span),
            np.sqrt(trapezoid(Fc ** 2, t) / span), Fc.max(), F.max())


@pytest.mark.parametrize("waveform", ["sine", "square", "sawtooth"])
def test_the_default_10_s_run_is_scored_over_the_second_period(waveform):
    """10 s holds 1.59 periods: the score is over [2 pi, 4 pi], from a run
    extended to 4 pi, while the trace stays the requested 10 s at 1 kHz."""
    B, G = GAINS[waveform]
    scenario = tracking_scenario(waveform, B, G)
    trace, score = score_run(scenario)
    assert np.array_equal(trace.time, np.linspace(0, 10, 10001))
    assert (score.window_start_s, score.window_end_s, score.periods) == (
        pytest.approx(T), pytest.approx(2 * T), 1)
    assert score.run_duration_s == pytest.approx(2 * T)
    rms, desired_rms, desired_peak, actual_peak = whole_period_rms(waveform, 1)
    assert score.rms_error_N == pytest.approx(rms, rel=1e-6)
    assert score.relative_rms_error == pytest.approx(rms / desired_rms, rel=1e-6)
    assert score.actual_peak_N == pytest.approx(actual_peak, abs=0.05)
    assert score.desired_peak_N == pytest.approx(desired_peak, abs=0.05)
    # the trace is the plain 10 s run's
    plain = run(scenario)
    assert np.max(np.abs(trace.outputs["F"] - plain.outputs["F"])) < 1e-5
    assert list(trace.output_labels) == list(plain.output_labels)


def test_score_against_the_flat_loop():
    """The sawtooth score from the independent flat loop over the window's
    grid, integrated with the trapezoid rule by scipy."""
    B, G = GAINS["sawtooth"]
    _, score = score_run(tracking_scenario("sawtooth", B, G))
    n = 6284
    t = np.linspace(0, 2 * T, 2 * n + 1)
    Fc, F, i = flat_tracking("sawtooth", B, G, t)
    w = slice(n, None)
    rms = np.sqrt(trapezoid((F[w] - Fc[w]) ** 2, t[w]) / T)
    assert score.rms_error_N == pytest.approx(rms, rel=1e-6)


def test_the_score_does_not_depend_on_the_duration():
    """Every duration from 0.5 s to 6 pi - 0 gives the window [2 pi, 4 pi];
    6 pi and more, two periods and more."""
    B, G = GAINS["sawtooth"]
    scores = {d: score_run(tracking_scenario("sawtooth", B, G, duration=d))[1]
              for d in (0.5, 10.0, 12.0, 13.0, 3 * T, 20.0)}
    rms, *_ = whole_period_rms("sawtooth", 1)
    for d in (0.5, 10.0, 12.0, 13.0):
        assert scores[d].window_end_s == pytest.approx(2 * T)
        assert scores[d].rms_error_N == pytest.approx(rms, rel=1e-6)
    assert scores[13.0].run_duration_s == 13.0   # no extension needed
    rms2, *_ = whole_period_rms("sawtooth", 2)
    for d in (3 * T, 20.0):
        assert scores[d].periods == 2
        assert scores[d].window_end_s == pytest.approx(3 * T)
        assert scores[d].rms_error_N == pytest.approx(rms2, rel=1e-6)


def test_a_short_run_keeps_its_trace():
    scenario = tracking_scenario("sine", *GAINS["sine"], duration=3.0)
    check_scorable(scenario)   # once refused: 3 s < one period
    trace, score = score_run(scenario)
    assert trace.time[-1] == 3.0 and len(trace.time) == 3001
    assert score.run_duration_s == pytest.approx(2 * T)
    assert score_scenario(scenario).rms_error_N == pytest.approx(
        score.rms_error_N, rel=1e-6)


def test_window_ends_are_output_samples():
    """The scoring run's output times hold both window ends exactly, on a
    uniform grid at least as dense as the requested rate."""
    scored = scoring_run(tracking_scenario("sine", samples_per_second=1000))
    t = scored.times()
    window = scored.window.times()
    assert T in t and 2 * T in t
    assert np.all(np.isin(window, t))
    assert window[0] == T and window[-1] == 2 * T
    assert np.ptp(np.diff(window)) < 1e-12
    assert np.diff(window)[0] <= 1e-3
    assert np.all(np.isin(np.linspace(0, 10, 10001), t))


def test_a_plain_run_is_not_scored_from_samples_off_the_window():
    """Given a plain 10 s run (no sample at 2 pi, none past 10 s), the score
    still covers [2 pi, 4 pi]."""
    B, G = GAINS["square"]
    scenario = tracking_scenario("square", B, G)
    score = tracking_score(run(scenario), scenario)
    rms, *_ = whole_period_rms("square", 1)
    assert score.window_end_s == pytest.approx(2 * T)
    assert score.rms_error_N == pytest.approx(rms, rel=1e-6)


def test_time_at_imax_is_a_fraction_of_the_window():
    """With Imax = 1 A the current sits at Imax part of the time: the
    fraction of the window, against the flat loop's current on the window's
    grid."""
    scenario = tracking_scenario("square", 0.003, -0.1, i_max=1.0)
    _, score = score_run(scenario)
    n = 6284
    t = np.linspace(0, 2 * T, 2 * n + 1)
    _, _, i = flat_tracking("square", 0.003, -0.1, t, i_max=1.0)
    at = (i[n:] >= 1.0 - 1e-9).astype(float)
    assert 0 < score.time_at_imax < 1
    assert score.time_at_imax == pytest.approx(
        trapezoid(at, t[n:]) / T, abs=2e-4)


@pytest.mark.parametrize("change, name", [
    ({"Fc_period": 0.0}, "Fc_period"), ({"Fc_period": np.nan}, "Fc_period"),
    ({"Fc_period": 1e5}, "Fc_period")])
def test_unscorable_scenarios(change, name):
    base = tracking_scenario("sine")
    from dataclasses import replace
    scenario = replace(base, params={**base.params, **change})
    with pytest.raises(ParameterError) as err:
        check_scorable(scenario)
    assert err.value.name == name
    with pytest.raises(ParameterError):
        score_scenario(scenario)


def test_score_dict_names_its_window():
    _, score = score_run(tracking_scenario("sine", *GAINS["sine"]))
    d = score.as_dict()
    assert d["periods"] == 1 and isinstance(d["periods"], int)
    assert d["window_end_s"] == pytest.approx(2 * T, abs=1e-6)


def fake_score(calls):
    """A score_scenario that counts its calls and scores a smooth bowl in
    (log10 B, G) without simulating."""
    def score(scenario):
        calls.append(scenario)
        b, g = np.log10(scenario.params["gain_b"]), scenario.params["gain_g"]
        rms = 100 * (b + 2.3) ** 2 + 50 * (g - 0.9) ** 2 + 10
        return TrackingScore(T, 2 * T, 1, 2 * T, 950.0, 900.0, rms,
                             rms / 670.0, 0.0)
    return score


@pytest.mark.parametrize("local", [1, 2, 3, 7, 24, 120])
def test_tune_runs_exactly_the_local_evaluations_asked(monkeypatch, local):
    calls = []
    monkeypatch.setattr(tracking, "score_scenario", fake_score(calls))
    result = tune("sine", global_points=5, local_evaluations=local, workers=1)
    # 5 global runs, the local runs, and the winner scored once more
    assert len(calls) == 5 + local + 1
    keys = {(c.params["gain_b"], c.params["gain_g"]) for c in calls[:-1]}
    assert len(keys) == 5 + local          # each run at a new point
    assert result["local_evaluations"] == local
    assert result["evaluations"] == 5 + local
    assert calls[-1].solver == tracking_scenario("sine").solver


def test_tune_with_real_runs_counts_them(monkeypatch):
    calls = []

    def counted(scenario):
        calls.append(scenario.name)
        return score_scenario(scenario)

    monkeypatch.setattr(tracking, "score_scenario", counted)
    result = tune("sawtooth", global_points=3, local_evaluations=4, workers=1)
    assert len(calls) == 3 + 4 + 1
    assert result["local_evaluations"] == 4
    assert result["score"].window_end_s == pytest.approx(2 * T)


@pytest.mark.parametrize("duration, rate", [(10.0, 1000), (200.0, 1000),
                                            (3.0, 777), (1e-3, 1000)])
def test_on_grid_is_membership_of_the_grid(duration, rate):
    """:func:`on_grid` against Python's set membership, one time at a
    time: a scoring run's times (the grid and a window's grid merged), a
    chunk of them, times next to the grid's (one ulp off) and beyond its
    ends."""
    requested = Scenario("s", duration=duration,
                         samples_per_second=rate).times()
    window = np.linspace(T / 3, 2 * T, 999)
    times = np.union1d(requested, window)
    off = np.nextafter(requested[::7], np.inf)
    beyond = np.array([-1.0, -1e-300, duration + 1e-3, 1e9])
    points = set(requested.tolist())
    for t in (times, times[len(times) // 3:len(times) // 2],
              np.sort(np.concatenate([requested, off, beyond]))):
        assert np.array_equal(on_grid(t, requested),
                              [v in points for v in t.tolist()])
    assert not on_grid(off, requested).any()
    assert on_grid(requested, requested).all()


def test_the_trace_is_the_scoring_run_at_the_requested_times():
    """:func:`trace_of` keeps the columns of the scoring run whose times
    are requested, picked here one by one."""
    scenario = tracking_scenario("square", *GAINS["square"], duration=13.0)
    scored = scoring_run(scenario)
    response = run(scored)
    trace = trace_of(response, scored)
    points = set(scenario.times().tolist())
    keep = [k for k, t in enumerate(response.time.tolist()) if t in points]
    assert len(keep) == len(scenario.times()) < len(response.time)
    assert np.array_equal(trace.time, response.time[keep])
    for name in ("y", "x", "u"):
        assert np.array_equal(getattr(trace, name),
                              getattr(response, name)[:, keep])


def test_the_score_is_read_at_the_window_grid_of_the_run():
    """The score from the run's samples at the window's grid, found here by
    looking each grid time up, and integrated with scipy's trapezoid
    rule."""
    scenario = tracking_scenario("sine", *GAINS["sine"], duration=20.0)
    scored = scoring_run(scenario)
    response = run(scored)
    score = tracking_score(response, scored)
    grid = scored.window.times()
    index = {t: k for k, t in enumerate(response.time.tolist())}
    at = [index[t] for t in grid.tolist()]
    Fc, F, i = (response.outputs[s][at] for s in ("Fc", "F", "i"))
    span = grid[-1] - grid[0]
    rms = np.sqrt(trapezoid((F - Fc) ** 2, grid) / span)
    assert score.rms_error_N == pytest.approx(rms, rel=1e-9)
    assert score.relative_rms_error == pytest.approx(
        rms / np.sqrt(trapezoid(Fc ** 2, grid) / span), rel=1e-9)
    assert (score.desired_peak_N, score.actual_peak_N) == (Fc.max(), F.max())
    imax = scenario.params["i_max"]
    assert score.time_at_imax == pytest.approx(
        trapezoid(i >= imax - 1e-9, grid) / span, rel=1e-9, abs=1e-12)
