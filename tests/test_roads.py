"""The road inputs (``mrdamper.studies.roads``) and the ISO 8608 numbers
(``mrdamper.constants.iso8608``), against independent computations: quadrature
of
the PSD, Welch spectra of the generated profile, the direct sum of its
harmonics, numerical derivatives, zero crossings."""

import json
import math
import pickle

import numpy as np
import pytest
from scipy import integrate, signal

from mrdamper.blocks import block_of
from mrdamper.constants.errors import InputError
from mrdamper.constants.iso8608 import (CLASSES, GD_N0, N0, N_HIGH, N_LOW,
                                        band_rms, displacement_psd,
                                        road_velocity_psd, temporal_psd)
from mrdamper.studies.roads import Road


# --- ISO 8608 ---------------------------------------------------------------

def test_class_values_are_the_geometric_means_a_factor_four_apart():
    assert CLASSES == tuple("ABCDEFGH")
    for k, c in enumerate(CLASSES):
        assert GD_N0[c] == pytest.approx(16e-6 * 4 ** k, rel=1e-12)
    assert displacement_psd(N0, "C") == pytest.approx(256e-6, rel=1e-12)
    assert displacement_psd(2 * N0, "C") == pytest.approx(64e-6, rel=1e-12)


@pytest.mark.parametrize("road_class", CLASSES)
def test_band_rms_is_the_integral_of_the_psd(road_class):
    variance, _ = integrate.quad(displacement_psd, N_LOW, N_HIGH,
                                 args=(road_class,), limit=200,
                                 epsrel=1e-12, points=[0.1, 1.0])
    assert band_rms(road_class) == pytest.approx(math.sqrt(variance),
                                                 rel=1e-9)


def test_temporal_and_velocity_psd_are_the_spatial_one_at_speed():
    v = 17.0
    variance, _ = integrate.quad(temporal_psd, v * N_LOW, v * N_HIGH,
                                 args=("D", v), limit=200, epsrel=1e-12,
                                 points=[v * 0.1, v * 1.0])
    assert math.sqrt(variance) == pytest.approx(band_rms("D"), rel=1e-9)
    f = np.array([0.3, 2.0, 40.0])
    white = (2 * np.pi * f) ** 2 * temporal_psd(f, "D", v)
    assert np.allclose(white, road_velocity_psd("D", v), rtol=1e-12)
    # class C at 20 m/s: 4 pi^2 256e-6 0.01 20
    assert road_velocity_psd("C", 20.0) == pytest.approx(
        4 * np.pi ** 2 * 256e-6 * 0.01 * 20.0, rel=1e-12)


# --- the random road ----------------------------------------------------------

def spatial_profile(road, dx=0.05):
    """The road's zr over one period of distance, every dx metres."""
    x = np.arange(0.0, road.speed * road.period(), dx)
    return x, road.profile(x / road.speed)[0]


def welch_bands(zr, dx, nperseg=4096, octaves=(0.044, 0.088, 0.177, 0.354,
                                               0.707, 1.414, 2.0)):
    """Welch's PSD of a spatial profile averaged over each band, the class
    PSD's average over the same bins, and the relative standard error of
    the band average: 1 / sqrt(K m / 1.5), K segments, m bins (adjacent
    Hann bins are correlated, hence the 1.5)."""
    n, psd = signal.welch(zr, fs=1.0 / dx, nperseg=nperseg)
    segments = 2 * len(zr) // nperseg - 1
    rows = []
    for low, high in zip(octaves[:-1], octaves[1:]):
        k = (n >= low) & (n < high)
        rows.append((psd[k].mean(), n[k],
                     math.sqrt(1.5 / (segments * k.sum()))))
    return rows


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_road_psd_matches_the_class_within_statistical_error(seed):
    road = Road("random", "C", speed=20.0, seed=seed, duration=100.0)
    x, zr = spatial_profile(road)
    for measured, n, error in welch_bands(zr, 0.05):
        expected = displacement_psd(n, "C").mean()
        assert abs(measured / expected - 1) < 4 * error, (n[0], error)


@pytest.mark.parametrize("index, road_class", list(enumerate(CLASSES)))
def test_each_class_gd_n0_is_recovered(index, road_class):
    """Gd(n0) estimated from the profile's Welch PSD, S(n) (n / n0)^2
    averaged over 0.044 to 2 cycles/m, within 4 standard errors of the
    class's geometric mean, and inside the class's limits."""
    road = Road("random", road_class, speed=15.0, seed=10 + index,
                duration=120.0)
    _, zr = spatial_profile(road)
    n, psd = signal.welch(zr, fs=20.0, nperseg=4096)
    k = (n >= 0.044) & (n <= 2.0)
    estimate = np.mean(psd[k] * (n[k] / N0) ** 2)
    error = math.sqrt(1.5 / ((2 * len(zr) // 4096 - 1) * k.sum()))
    assert abs(estimate / GD_N0[road_class] - 1) < 4 * error
    assert 0.5 < estimate / GD_N0[road_class] < 2.0
    assert GD_N0[road_class] == road.describe()["gd_n0_m3"]


@pytest.mark.parametrize("road_class, speed, duration",
                         [("A", 10.0, 60.0), ("C", 20.0, 100.0),
                          ("H", 5.0, 30.0)])
def test_random_road_rms_is_the_band_rms(road_class, speed, duration):
    """The harmonics are orthogonal over one period, which is the run: the
    sampled RMS is the band's (the geometric-mean class value: a code using
    the upper limit would be sqrt 2 = 41 % too high)."""
    road = Road("random", road_class, speed=speed, duration=duration)
    t = np.linspace(0.0, duration, 200_001)[:-1]
    zr, _ = road.profile(t)
    assert road.period() == duration
    assert np.sqrt(np.mean(zr ** 2)) == pytest.approx(band_rms(road_class),
                                                      rel=1e-4)
    assert road.describe()["rms_m"] == pytest.approx(band_rms(road_class))


def test_random_road_plays_the_sum_of_its_harmonics():
    """The playback spline against the harmonic sum evaluated directly:
    zr within 1e-6 and zr_dot within 1e-4 of their RMS."""
    road = Road("random", "C", speed=20.0, seed=4, duration=30.0)
    n, amplitude, phase = road.components()
    assert n[0] <= N_LOW + 0.5 / (road.speed * road.period())
    assert n[-1] >= N_HIGH - 0.5 / (road.speed * road.period())
    assert np.max(np.diff(n)) <= 1.0 / (road.speed * road.duration) * 1.0001
    t = np.random.default_rng(0).uniform(0.0, 30.0, 400)
    theta = 2 * np.pi * np.outer(t, n * road.speed) + phase
    zr = np.cos(theta) @ amplitude
    zr_dot = -np.sin(theta) @ (amplitude * 2 * np.pi * n * road.speed)
    played, played_dot = road.profile(t)
    scale = np.sqrt(np.sum(amplitude ** 2) / 2)
    scale_dot = np.sqrt(np.sum((amplitude * 2 * np.pi * n * road.speed) ** 2)
                        / 2)
    assert np.max(np.abs(played - zr)) < 1e-6 * scale
    assert np.max(np.abs(played_dot - zr_dot)) < 1e-4 * scale_dot


def test_random_road_zr_dot_is_the_derivative_of_zr_as_played():
    """zr_dot against the central difference of the played zr: the spline's
    derivative, not the harmonic sum's (which differs by up to 1e-4)."""
    road = Road("random", "B", speed=25.0, seed=2, duration=10.0)
    t = np.sort(np.random.default_rng(1).uniform(0.1, 9.9, 300))
    h = 1e-6
    ahead, _ = road.profile(t + h)
    behind, _ = road.profile(t - h)
    _, zr_dot = road.profile(t)
    numerical = (ahead - behind) / (2 * h)
    scale = np.sqrt(np.mean(zr_dot ** 2))
    assert np.max(np.abs(numerical - zr_dot)) < 1e-5 * scale


def test_the_source_block_plays_the_profile():
    road = Road("random", "D", speed=12.0, seed=3, duration=20.0)
    system = road.source()
    assert system.output_labels == ["zr", "zr_dot"]
    assert system.name == "road"
    t = np.random.default_rng(2).uniform(0.0, 20.0, 50)
    one = np.array([system.output(tk, [], []) for tk in t]).T
    assert np.allclose(one, np.array(road.profile(t)), rtol=0, atol=1e-15)
    assert road.fastest_hz() == pytest.approx(N_HIGH * 12.0, rel=1e-3)


def test_same_seed_same_road_other_seed_another():
    a = Road("random", "C", seed=5, duration=20.0)
    b = Road("random", "C", seed=5, duration=20.0)
    c = Road("random", "C", seed=6, duration=20.0)
    t = np.linspace(0.0, 20.0, 20001)
    za, zb, zc = (r.profile(t)[0] for r in (a, b, c))
    assert a == b and np.array_equal(za, zb)
    assert np.array_equal(Road("random", "C", seed=5, duration=20.0)
                          .source().block.constants[0].c,
                          a.source().block.constants[0].c)
    # independent phases: correlation near 0 (its scatter is about
    # 1 / sqrt(number of dominant harmonics))
    assert abs(np.corrcoef(za, zc)[0, 1]) < 0.5
    assert np.max(np.abs(za - zc)) > band_rms("C")


def test_road_is_data_that_pickles():
    road = Road("random", "E", speed=8.0, seed=9, duration=15.0)
    copy = pickle.loads(pickle.dumps(road))
    assert copy == road
    t = np.linspace(0, 15, 101)
    assert np.array_equal(copy.profile(t)[0], road.profile(t)[0])
    assert len(pickle.dumps(road)) < 1000


# --- the bump -------------------------------------------------------------------

def test_bump_shape_peak_and_extent():
    road = Road("bump", speed=10.0, height=0.08, length=4.0, start=6.0,
                duration=3.0)
    begin, end = 0.6, 1.0
    t = np.linspace(0.0, 3.0, 30001)
    zr, zr_dot = road.profile(t)
    assert np.all(zr[t <= begin] == 0) and np.all(zr[t >= end] == 0)
    assert np.all(zr[(t > begin) & (t < end)] > 0)
    assert zr.max() == pytest.approx(0.08, rel=1e-9)
    assert t[np.argmax(zr)] == pytest.approx(0.8, abs=1e-4)
    inside = (t > begin) & (t < end)
    # symmetric about the crest
    assert np.allclose(road.profile(0.8 - (t[inside] - 0.8))[0], zr[inside],
                       atol=1e-15)
    # the haversine, point by point
    s = (10.0 * t[inside] - 6.0) / 4.0
    assert np.allclose(zr[inside], 0.04 * (1 - np.cos(2 * np.pi * s)),
                       rtol=0, atol=1e-15)
    block = block_of(road.source())
    events = block.time_events(road.source().params, road.duration)
    assert np.allclose(events, [begin, end])
    assert road.fastest_hz() == pytest.approx(2.5)
    assert road.describe()["time_events_s"] == pytest.approx([begin, end])


@pytest.mark.parametrize("road", [
    Road("bump"), Road("bump", speed=3.0, start=0.0, duration=4.0),
    Road("sweep"), Road("sweep", amplitude=0.01, f_start=1.0, f_stop=5.0,
                        duration=8.0)], ids=lambda r: r.label())
def test_zr_dot_is_the_derivative_of_zr(road):
    t = np.linspace(0.0, road.duration, 400_001)
    zr, zr_dot = road.profile(t)
    numerical = np.gradient(zr, t)
    scale = np.max(np.abs(zr_dot))
    assert np.max(np.abs(numerical[1:-1] - zr_dot[1:-1])) < 2e-4 * scale
    assert road.source().output_labels == ["zr", "zr_dot"]


# --- the sweep ------------------------------------------------------------------

def test_sweep_instantaneous_frequency_is_logarithmic():
    """The frequency from the spacing of successive upward zero crossings
    (interpolated linearly) against f_start (f_stop / f_start)^(t / T)."""
    road = Road("sweep", amplitude=0.005, f_start=0.5, f_stop=25.0,
                duration=60.0)
    t = np.linspace(0.0, 60.0, 1_200_001)
    zr, _ = road.profile(t)
    up = np.flatnonzero((zr[:-1] < 0) & (zr[1:] >= 0))
    crossings = t[up] - zr[up] * (t[up + 1] - t[up]) / (zr[up + 1] - zr[up])
    middle = 0.5 * (crossings[1:] + crossings[:-1])
    measured = 1.0 / np.diff(crossings)
    expected = 0.5 * 50.0 ** (middle / 60.0)
    assert np.max(np.abs(measured / expected - 1)) < 1e-3
    assert middle[0] < 3.0 and middle[-1] > 59.9 and measured[-1] > 24.9
    assert np.max(np.abs(zr)) == pytest.approx(0.005, rel=1e-6)
    assert road.fastest_hz() == 25.0


def test_defaults_are_documented_project_choices():
    assert Road().describe()["class"] == "C"
    bump = Road("bump")
    assert (bump.height, bump.length, bump.start, bump.speed) == (
        0.05, 5.0, 10.0, 20.0)
    sweep = Road("sweep")
    assert (sweep.amplitude, sweep.f_start, sweep.f_stop) == (0.005, 0.5,
                                                              25.0)
    for road in (Road(duration=5.0), bump, sweep):
        described = road.describe()
        assert json.loads(json.dumps(described)) == described
        assert described["kind"] == road.kind


# --- bad input ------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, words", [
    ({"road_class": "I"}, ["road class", "A, B, C"]),
    ({"road_class": "c"}, ["road class"]),
    ({"kind": "pothole"}, ["road kind", "random, bump, sweep"]),
    ({"speed": 0.0}, ["--speed", "positive"]),
    ({"speed": -3.0}, ["--speed", "positive"]),
    ({"duration": 0.0}, ["--duration", "positive"]),
    ({"duration": float("nan")}, ["--duration", "positive"]),
    ({"seed": -1}, ["--seed", ">= 0"]),
    ({"seed": 1.5}, ["--seed", "integer"]),
    ({"n_low": 3.0}, ["n_low < n_high"]),
    ({"duration": 1e5}, ["--duration", "playback samples"]),
    ({"kind": "bump", "height": 0.0}, ["height", "positive"]),
    ({"kind": "bump", "length": -1.0}, ["length", "positive"]),
    ({"kind": "bump", "start": -1.0}, ["start", ">= 0"]),
    ({"kind": "bump", "speed": 0.0}, ["--speed", "positive"]),
    ({"kind": "bump", "duration": 0.5}, ["--duration", "bump ends"]),
    ({"kind": "sweep", "amplitude": 0.0}, ["amplitude", "positive"]),
    ({"kind": "sweep", "f_start": 0.0}, ["f_start", "positive"]),
    ({"kind": "sweep", "f_stop": 0.5}, ["f_start < f_stop"]),
    ({"kind": "sweep", "f_stop": 0.2}, ["f_start < f_stop"]),
])
def test_bad_input_is_an_input_error_naming_the_parameter(kwargs, words):
    with pytest.raises(InputError) as raised:
        Road(**kwargs)
    for word in words:
        assert word in str(raised.value)


def test_iso8608_functions_reject_an_unknown_class():
    with pytest.raises(InputError, match="road class"):
        displacement_psd(0.1, "Z")
    with pytest.raises(InputError, match="n_low < n_high"):
        band_rms("C", 1.0, 0.5)
