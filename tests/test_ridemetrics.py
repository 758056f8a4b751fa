"""The ISO 2631-1 Wk weighting (``blocks.weighting``) against the
standard's table, and the ride metrics (``mrdamper.studies.ridemetrics``) against
closed forms: sines, an AR(1) process, a second-order system."""

import math

import control as ct
import numpy as np
import pytest
from scipy import signal

from blocks.weighting import wk_weighting
from mrdamper.constants.iso2631 import WK_TABLE, WK_TABLE_FIRST_BAND, WK_TABLE_SCALE
from mrdamper.studies.ridemetrics import (WK_SETTLING_S, ride_metrics, rms,
                                  rms_standard_error, transmissibility,
                                  weighted_rms)
from mrdamper.studies.roads import Road

H = wk_weighting()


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
