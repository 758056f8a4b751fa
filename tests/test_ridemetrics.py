"""The ISO 2631-1 Wk weighting (``mrdamper.blocks.weighting``) against the
standard's table, the ride metrics of samples
(``mrdamper.studies.ridemetrics``)
against closed forms: sines, an AR(1) process, a second-order system; and
the metrics integrated over a run's steps
(``mrdamper.studies.runstatistics``) against closed forms and a dense
reference."""

import functools
import math

import control as ct
import numpy as np
import pytest
from scipy import integrate, signal

from mrdamper.blocks.weighting import wk_weighting
from mrdamper.constants.iso2631 import (WK_TABLE, WK_TABLE_FIRST_BAND,
                                        WK_TABLE_SCALE)
from mrdamper.studies.ridemetrics import (WK_SETTLING_S, ride_metrics, rms,
                                          rms_standard_error, transmissibility,
                                          weighted_rms)
from mrdamper.studies.roads import Road

H = wk_weighting()


def sine_square_integral(A, B, w, phi, t):
    """The integral from 0 to t of (B + A sin(w t + phi))^2, up to a
    constant (also for tests/test_quadrature.py)."""
    return ((B * B + A * A / 2) * t - 2 * A * B * np.cos(w * t + phi) / w
            - A * A * np.sin(2 * (w * t + phi)) / (4 * w))


def magnitude(f):
    return np.abs(H(2j * np.pi * np.asarray(f)))


def last_digit(value):
    """One unit in the last digit ISO 2631-1 Table 3 prints: three
    significant figures (four from 1000 up, e.g. 1039)."""
    return 1.0 if value >= 1000 else 10.0 ** (math.floor(math.log10(value))
                                              - 2)


@pytest.mark.parametrize("f, printed", WK_TABLE,
                         ids=[f"{f:g}Hz" for f, _ in WK_TABLE])
def test_wk_magnitude_is_iso_2631_table_3(f, printed):
    """At the table's nominal frequency, within one unit of the printed
    last digit: the table is the filter rounded to three significant
    figures (half a unit), and the standard computed it from its own
    unrounded parameters (the largest difference, 0.7 units, is at
    16 Hz)."""
    computed = WK_TABLE_SCALE * magnitude(f)
    assert abs(computed - printed) <= last_digit(printed)


def test_the_table_is_at_the_nominal_not_the_exact_frequencies():
    """The same comparison at the exact one-third-octave frequencies
    10^(x/10) Hz fails (0.16 Hz: 1.8 % off): the table is at the nominal
    ones, which is why the test above uses them."""
    exact = 10.0 ** ((np.arange(len(WK_TABLE)) + WK_TABLE_FIRST_BAND) / 10)
    nominal = np.array([f for f, _ in WK_TABLE])
    assert np.allclose(exact, nominal, rtol=0.03)
    misses = [abs(WK_TABLE_SCALE * magnitude(fe) - printed) > last_digit(
        printed) for fe, (_, printed) in zip(exact, WK_TABLE)]
    assert sum(misses) >= 10


def test_wk_filter_signals_and_shape():
    assert H.input_labels == ["a"] and H.output_labels == ["a_wk"]
    assert len(H.poles()) == 8 and np.all(H.poles().real < 0)
    assert H.dcgain() == pytest.approx(0.0, abs=1e-12)
    # the asymptotes: Hs (w5/w6)^2 = 0.50 times Ht, Hh and Hl at 1 here
    assert magnitude(1.0) == pytest.approx(0.482, abs=5e-4)


@pytest.mark.parametrize("f", [0.5, 1.0, 4.0, 8.0, 16.0, 31.5, 63.0])
def test_weighted_rms_of_a_sine_is_amplitude_wk_over_root_two(f):
    """a = A sin(2 pi f t), 2 kHz, the first 5 s discarded (an integer
    number of periods left): a_w = A |Wk(f)| / sqrt 2 times sinc^2(f/fs),
    the gain of forced_response's linear interpolation between samples,
    within 2e-5 (the start-up transient, e^(-1.78 5) of the input, and
    rounding)."""
    fs, amplitude = 2000.0, 1.7
    t = np.arange(0.0, 25.0, 1.0 / fs)
    a = amplitude * np.sin(2 * np.pi * f * t + 0.4)
    expected = amplitude * magnitude(f) / math.sqrt(2) * np.sinc(f / fs) ** 2
    assert weighted_rms(t, a, discard=5.0) == pytest.approx(expected,
                                                            rel=2e-5)
    assert WK_SETTLING_S == pytest.approx(math.log(1000) / (
        2 * math.pi * 0.4 / math.sqrt(2)), rel=1e-6)


def test_weighted_rms_from_rest_keeps_the_transient():
    """A bump-like burst from rest: no discard is needed, and the result
    is the filter's response energy, here checked against scipy's lsim of
    the same transfer function."""
    t = np.arange(0.0, 6.0, 1e-3)
    a = np.where((t > 1) & (t < 1.25), np.sin(2 * np.pi * 4 * (t - 1)), 0.0)
    _, y, _ = signal.lsim((H.num[0][0], H.den[0][0]), a, t)
    assert weighted_rms(t, a) == pytest.approx(rms(y), rel=1e-6)


def test_rms_and_its_standard_error_for_an_ar1_process():
    """x_k = phi x_(k-1) + e_k, Gaussian: x^2 has the autocorrelation
    phi^(2k), so var(mean x^2) = 2 s^4 (1 + phi^2) / (1 - phi^2) / N with
    s^2 = 1 / (1 - phi^2); the estimate is within 15 % (its own error,
    sqrt(2 (2 W + 1) / N), is about 5 %)."""
    phi, n = 0.95, 100_000
    e = np.random.default_rng(7).normal(size=n + 2000)
    x = signal.lfilter([1.0], [1.0, -phi], e)[2000:]
    s2 = 1 / (1 - phi ** 2)
    assert rms(x) == pytest.approx(math.sqrt(s2), rel=0.05)
    expected = math.sqrt(2 * s2 ** 2 * (1 + phi ** 2) / (1 - phi ** 2) / n) \
        / (2 * math.sqrt(s2))
    assert rms_standard_error(x, 1e-3) == pytest.approx(expected, rel=0.15)
    # white noise: se(RMS) = s sqrt(2 / N) / 2 for Gaussian samples
    w = np.random.default_rng(8).normal(size=n)
    assert rms_standard_error(w, 1e-3) == pytest.approx(
        math.sqrt(2 / n) / 2, rel=0.15)
    with pytest.raises(ValueError, match="too short"):
        rms_standard_error(signal.lfilter([1.0], [1.0, -0.9995], e[:2000]),
                           1e-3)


W0, ZETA = 2 * np.pi * 1.5, 0.2
BODY = ct.tf([2 * ZETA * W0, W0 ** 2], [1, 2 * ZETA * W0, W0 ** 2])


def test_transmissibility_of_a_known_system_from_a_sweep():
    """The project's sweep road through a body-like second-order system
    (1.5 Hz, damping ratio 0.2), the whole record as one segment: |H1|
    within 1.5 % of |H(j 2 pi f)| from 0.7 to 20 Hz (measured 0.8 %,
    largest near 20 Hz, where the response cut at the end is felt)."""
    road = Road("sweep")
    t = np.arange(0.0, road.duration, 1 / 500.0)
    zr, _ = road.profile(t)
    body = ct.forced_response(BODY, t, zr).outputs
    f, h1 = transmissibility(t, zr, body, band=(0.7, 20.0), segments=1)
    assert f[0] >= 0.7 and f[-1] <= 20.0 and len(f) > 1000
    exact = np.abs(BODY(2j * np.pi * f))
    assert np.max(np.abs(h1 / exact - 1)) < 0.015
    assert exact.max() > 2.5      # the resonance is in the band


def test_transmissibility_of_a_known_system_from_noise():
    """White noise through the same system, Welch with 16 segments (12 s):
    within 5 % at every frequency from 0.3 to 10 Hz and 1 % RMS over them.
    With no measurement noise, the error is leakage: the response to the
    input just before a segment is cut off by its window, a few percent at
    the resonance (measured over five seeds: at most 3.1 %, 0.3 to 0.5 %
    RMS)."""
    t = np.arange(0.0, 200.0, 1 / 500.0)
    u = np.random.default_rng(3).normal(size=t.size)
    body = ct.forced_response(BODY, t, u).outputs
    f, h1 = transmissibility(t, u, body, band=(0.3, 10.0), segments=16)
    error = h1 / np.abs(BODY(2j * np.pi * f)) - 1
    assert np.max(np.abs(error)) < 0.05
    assert np.sqrt(np.mean(error ** 2)) < 0.01


def test_ride_metrics_of_known_signals():
    t = np.arange(0.0, 10.0, 1e-3)
    acceleration = 2.0 * np.sin(2 * np.pi * 5 * t)
    travel = 0.01 * np.cos(2 * np.pi * 1.2 * t) - 0.002
    tyre = 300.0 * np.sin(2 * np.pi * 10 * t)
    metrics = ride_metrics(t, acceleration, travel, tyre, discard=5.0)
    assert set(metrics) == {"body_acceleration_rms",
                            "body_acceleration_wk_rms",
                            "suspension_travel_rms", "suspension_travel_max",
                            "tyre_load_rms"}
    assert metrics["body_acceleration_rms"] == pytest.approx(
        2 / math.sqrt(2), rel=1e-9)
    assert metrics["body_acceleration_wk_rms"] == pytest.approx(
        weighted_rms(t, acceleration, 5.0), rel=1e-12)
    assert metrics["body_acceleration_wk_rms"] == pytest.approx(
        2 * magnitude(5.0) / math.sqrt(2), rel=1e-3)
    assert metrics["suspension_travel_rms"] == pytest.approx(
        math.sqrt(0.01 ** 2 / 2 + 0.002 ** 2), rel=1e-9)
    assert metrics["suspension_travel_max"] == pytest.approx(0.012, rel=1e-5)
    assert metrics["tyre_load_rms"] == pytest.approx(300 / math.sqrt(2),
                                                     rel=1e-9)
    assert all(isinstance(v, float) for v in metrics.values())


def test_uneven_samples_are_refused():
    t = np.array([0.0, 0.1, 0.3, 0.4])
    with pytest.raises(ValueError, match="uniformly"):
        weighted_rms(t, np.zeros(4))
    with pytest.raises(ValueError, match="uniformly"):
        transmissibility(t, np.zeros(4), np.zeros(4))


# -- integrated over a run's steps (mrdamper.studies.runstatistics) ---------

def _steps(duration, seed, shortest=1e-4, longest=5e-4):
    """Steps of random lengths tiling [0, duration], as a solver's."""
    h = np.random.default_rng(seed).uniform(shortest, longest,
                                            int(2 * duration / shortest))
    edges = np.concatenate([[0.0], np.cumsum(h)])
    edges = np.append(edges[edges < duration], duration)
    return edges[:-1], edges[1:]


def _observe(statistics, start, stop, signals, seed):
    """Show ``statistics`` the steps in batches of random sizes, each
    signal (a function of time) sampled at the steps' fractions."""
    from mrdamper.engine.steps import node_times
    names = list(signals)
    statistics.begin(backend="test", solver={}, labels=names)
    sizes = np.random.default_rng(seed).integers(1, 5000, len(start))
    cuts = np.concatenate([[0], np.cumsum(sizes)])
    cuts = cuts[cuts < len(start)].tolist() + [len(start)]
    for a, b in zip(cuts[:-1], cuts[1:]):
        t = node_times(start[a:b], stop[a:b])
        statistics.steps(start[a:b], stop[a:b],
                         np.stack([signals[name](t) for name in names],
                                  axis=2))


def test_run_statistics_of_known_signals():
    """y = B + A sin(w t + phi) on 12 s of uneven steps, shown in uneven
    batches, the window from 5.0 s (inside a step): the window's RMS and
    mean and the run's within 1e-12 of the closed forms, the largest and
    smallest values (located inside their steps) within 1e-12 of B +- A
    and their times within 1e-6 s, the time below a level within 1e-9 of
    the closed form (1/2 + arcsin((L - B) / A) / pi of whole periods)."""
    from mrdamper.studies.runstatistics import RunStatistics
    A, B, f, phi, level = 0.7, 0.2, 1.25, 0.4, 0.5
    w = 2 * np.pi * f

    def y(t):
        return B + A * np.sin(w * t + phi)

    integral_of_square = functools.partial(sine_square_integral, A, B, w,
                                           phi)
    start, stop = _steps(12.0, 1)
    statistics = RunStatistics(["y"], window_start=5.0, below=("y", level))
    _observe(statistics, start, stop, {"y": y}, 2)
    window = (integral_of_square(12.0) - integral_of_square(5.0)) / 7.0
    assert statistics.rms("y") == pytest.approx(math.sqrt(window), rel=1e-12)
    run = (integral_of_square(12.0) - integral_of_square(0.0)) / 12.0
    assert statistics.rms("y", "run") == pytest.approx(math.sqrt(run),
                                                       rel=1e-12)
    mean = B + A * (np.cos(w * 5 + phi) - np.cos(w * 12 + phi)) / (w * 7)
    assert statistics.mean("y") == pytest.approx(mean, rel=1e-12)
    highest, when = statistics.maximum("y")
    assert highest == pytest.approx(B + A, rel=1e-12)
    assert abs(np.sin(w * when + phi) - 1) < 1e-11
    lowest, when = statistics.minimum("y", "run")
    assert lowest == pytest.approx(B - A, rel=1e-12)
    assert abs(np.sin(w * when + phi) + 1) < 1e-11
    assert statistics.peak("y") == pytest.approx(B + A, rel=1e-12)
    # 15 whole periods in the run
    expected = 0.5 + math.asin((level - B) / A) / math.pi
    assert statistics.fraction_below() == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("f", [0.5, 4.0, 16.0, 63.0])
def test_run_statistics_weight_by_wk_exactly(f):
    """a = sin(2 pi f t) from rest on 8 s of uneven steps, the window from
    4 s: the Wk-weighted RMS (the filter's modes run over the
    steps) against forced_response of the same filter over the sine
    sampled at 50 kHz, its linear interpolation's gain sinc^2(f / fs)
    taken out, within 1e-10 (measured 5e-12 and less; the sample-based
    weighted_rms of the sine at 1000 samples per second is low by 9e-7 at
    0.5 Hz to 1.3e-2 at 63 Hz); and the same result whatever the
    batches."""
    from mrdamper.studies.runstatistics import RunStatistics
    start, stop = _steps(8.0, 3)

    def a(t):
        return np.sin(2 * np.pi * f * t)
    found = []
    for seed in (4, 5):
        statistics = RunStatistics([], window_start=4.0, weighted="a")
        _observe(statistics, start, stop, {"a": a}, seed)
        found.append(statistics.weighted_rms())
    assert found[0] == pytest.approx(found[1], rel=1e-12)
    fs = 50_000.0
    t = np.linspace(0.0, 8.0, int(8 * fs) + 1)
    weighted = ct.forced_response(H, t, a(t)).outputs / np.sinc(f / fs) ** 2
    half = len(t) // 2                       # t = 4 s
    reference = math.sqrt(integrate.simpson(weighted[half:] ** 2,
                                            x=t[half:]) / 4.0)
    assert found[0] == pytest.approx(reference, rel=1e-10)


def test_run_statistics_weight_by_wk_over_long_steps():
    """As above at 0.5 Hz on steps of 5 to 20 ms, where the filter's
    fastest mode (|p| = 628 /s) is advanced in pieces (|p h| up to 12.6,
    beyond the series' 4 a piece): within 1e-10 of the same reference
    (measured 5e-12)."""
    from mrdamper.studies.runstatistics import RunStatistics
    from mrdamper.studies.stepkernel import _PIECE_Z
    start, stop = _steps(8.0, 6, shortest=5e-3, longest=2e-2)
    assert 628.0 * np.max(stop - start) > 2 * _PIECE_Z
    f = 0.5

    def a(t):
        return np.sin(2 * np.pi * f * t)
    statistics = RunStatistics([], window_start=4.0, weighted="a")
    _observe(statistics, start, stop, {"a": a}, 7)
    fs = 50_000.0
    t = np.linspace(0.0, 8.0, int(8 * fs) + 1)
    weighted = ct.forced_response(H, t, a(t)).outputs / np.sinc(f / fs) ** 2
    half = len(t) // 2
    reference = math.sqrt(integrate.simpson(weighted[half:] ** 2,
                                            x=t[half:]) / 4.0)
    assert statistics.weighted_rms() == pytest.approx(reference, rel=1e-10)
