"""The road under the quarter car's tyre, as data a ride carries: an ISO
8608 random profile, a single haversine bump, or a sine sweep of the road
displacement (for transmissibility). :meth:`Road.source` turns it into the
source block of ``zr`` (m) and ``zr_dot`` (m/s) that drives the diagram;
being data (plain numbers), a :class:`Road` travels to worker processes and
rebuilds its profile there.

The random road
---------------
Harmonic superposition (Cebon and Newland's method, the usual way of making
an ISO 8608 profile): at constant speed v, over a period T_p,

    zr(t) = sum_k A_k cos(2 pi n_k v t + phi_k),   n_k = k dn = k / (v T_p),

with A_k = sqrt(2 P_k), P_k the integral of the class's Gd(n) over the
k-th bin [n_k - dn/2, n_k + dn/2] clipped to the band [n_low, n_high]
(:data:`mrdamper.constants.iso8608.N_LOW`,
:data:`~mrdamper.constants.iso8608.N_HIGH`), and
phases phi_k uniform on [0, 2 pi) from ``numpy.random.default_rng(seed)``.
So the variance, sum_k A_k^2 / 2, is exactly
:func:`mrdamper.constants.iso8608.band_rms` squared, and the profile has period
T_p = max(duration, 1 / (n_low v)) >= duration: it does not repeat within
the run (dn <= 1 / (v duration)), and when T_p is the duration the
components are orthogonal over the run, whose mean square is then the
band's exactly, whatever the seed. The amplitudes are deterministic and
only the phases random (no Rayleigh amplitudes): the sample statistics of
a road, and of a linear vehicle's response to it, scatter less from seed
to seed than those of a Gaussian process would.

Playback: the sum is evaluated once on a uniform grid of
:data:`SAMPLES_PER_PERIOD` samples per period of the fastest harmonic (an
inverse real FFT, as the frequencies are multiples of 1 / T_p) and played
back by the periodic quintic spline through the grid
(:func:`mrdamper.blocks.roads.periodic_signal`); ``zr_dot`` is that spline's
own
derivative, so that the work the road does is exactly the integral of the
tyre force times the zr_dot it plays. Measured on this machine (class C,
20 m/s, 100 s: 5639 harmonics, a grid of 115 200 samples):

- per call, the direct sum of sines (numpy) 325 to 375 us, 33 s over the
  1e5 right-hand-side calls of a run; the spline 1.4 us (2.5 us through
  the system's ``outfcn``), built in 0.19 s;
- the spline differs from the sum by 2e-9 of the road's RMS in zr and 6e-7
  of zr_dot's RMS in zr_dot (``tests/test_roads.py`` checks 1e-6 and 1e-4);
- smoothness: a linear quarter car (300/60 kg, 16/190 kN/m, 1000 N s/m)
  on 10 s of this road in SciPy's LSODA at rtol = atol = 1e-10 takes
  34 400 right-hand-side calls with the direct sum, 40 800 with the
  quintic spline and 207 000 with a cubic one (whose third derivative
  jumps at every sample: LSODA drops its order there); RK45 takes 67 000
  with any of the three. Hence the quintic (C4) spline.
"""

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import fft

from mrdamper.blocks.roads import (PeriodicQuintic, haversine, haversine_bump,
                                   log_chirp, periodic_quintic_many,
                                   periodic_signal, sine_sweep)
from mrdamper.constants.errors import InputError
from mrdamper.constants.iso8608 import (CLASSES, GD_N0, N0, N_HIGH, N_LOW,
                                        WAVINESS, band_rms)
from mrdamper.constants.vehicle import (BUMP_HEIGHT_M, BUMP_LENGTH_M,
                                        BUMP_START_M, DURATIONS_S,
                                        SPEED_M_PER_S, SWEEP_AMPLITUDE_M,
                                        SWEEP_F_START_HZ, SWEEP_F_STOP_HZ)

#: The kinds of road.
KINDS = ("random", "bump", "sweep")

#: Playback grid of the random road: samples per period of its fastest
#: harmonic (the quintic spline's error is then below 1e-6 of the RMS).
SAMPLES_PER_PERIOD = 20

#: The largest playback grid (samples) a random road may have: 2e6 samples
#: hold 190 MB of spline coefficients; at 20 m/s that is about 1700 s.
MAX_SAMPLES = 2_000_000


def _positive(value, what, unit):
    """``value`` as a float if finite and > 0, else :class:`InputError`."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not (math.isfinite(number) and number > 0):
        raise InputError(f"{what} must be a positive number of {unit}, got "
                         f"{value!r}")
    return number


@dataclass(frozen=True)
class Road:
    """A road input.

    Parameters
    ----------
    kind : str
        ``"random"`` (ISO 8608), ``"bump"`` (one haversine) or ``"sweep"``
        (a logarithmic sine sweep of zr); see :data:`KINDS`.
    road_class : str
        ``"random"``: the ISO 8608 class, ``"A"`` to ``"H"``.
    speed : float
        ``"random"``, ``"bump"``: the vehicle's speed (m/s, > 0).
    seed : int
        ``"random"``: the phases' seed (>= 0).
    duration : float, optional
        The run's length (s, > 0); by default :data:`DURATIONS_S` of the
        kind.
    height, length, start : float
        ``"bump"``: its height (m, > 0), length (m, > 0) and distance from
        the start (m, >= 0); :data:`BUMP_HEIGHT_M` and the others.
    amplitude, f_start, f_stop : float
        ``"sweep"``: zr's amplitude (m, > 0) and the frequencies (Hz,
        0 < f_start < f_stop) it sweeps between in ``duration``.
    n_low, n_high : float
        ``"random"``: the spatial-frequency band (cycles/m), ISO 8608's
        :data:`~mrdamper.constants.iso8608.N_LOW` to
        :data:`~mrdamper.constants.iso8608.N_HIGH`.
    """
    kind: str = "random"
    road_class: str = "C"
    speed: float = SPEED_M_PER_S
    seed: int = 0
    duration: float = None
    height: float = BUMP_HEIGHT_M
    length: float = BUMP_LENGTH_M
    start: float = BUMP_START_M
    amplitude: float = SWEEP_AMPLITUDE_M
    f_start: float = SWEEP_F_START_HZ
    f_stop: float = SWEEP_F_STOP_HZ
    n_low: float = N_LOW
    n_high: float = N_HIGH

    def __post_init__(self):
        def put(name, value):
            object.__setattr__(self, name, value)
        if self.kind not in KINDS:
            raise InputError(f"--road: unknown road kind {self.kind!r}; "
                             f"allowed: {', '.join(KINDS)}")
        put("duration", _positive(
            DURATIONS_S[self.kind] if self.duration is None
            else self.duration, "--duration: the road's duration", "s"))
        if self.kind == "random":
            if self.road_class not in CLASSES:
                raise InputError(f"--road: unknown ISO 8608 road class "
                                 f"{self.road_class!r}; allowed: "
                                 f"{', '.join(CLASSES)}")
            if (isinstance(self.seed, bool) or not isinstance(
                    self.seed, (int, np.integer)) or self.seed < 0):
                raise InputError(f"--seed: the road's seed must be an "
                                 f"integer >= 0, got {self.seed!r}")
            put("n_low", _positive(self.n_low, "the road's n_low",
                                   "cycles/m"))
            put("n_high", _positive(self.n_high, "the road's n_high",
                                    "cycles/m"))
            if self.n_high <= self.n_low:
                raise InputError(f"the road's band needs n_low < n_high "
                                 f"(cycles/m), got {self.n_low} and "
                                 f"{self.n_high}")
        if self.kind in ("random", "bump"):
            put("speed", _positive(self.speed, "--speed: the road's speed",
                                   "m/s"))
        if self.kind == "random":
            samples = _grid_size(_highest(self))
            if samples > MAX_SAMPLES:
                raise InputError(
                    f"--duration: a random road of {self.duration:g} s at "
                    f"{self.speed:g} m/s needs {samples} playback samples, "
                    f"more than {MAX_SAMPLES}; shorten --duration or lower "
                    f"--speed")
        if self.kind == "bump":
            put("height", _positive(self.height, "the bump's height", "m"))
            put("length", _positive(self.length, "the bump's length", "m"))
            start = float(self.start)
            if not (math.isfinite(start) and start >= 0):
                raise InputError(f"the bump's start must be a distance >= 0 "
                                 f"m, got {self.start!r}")
            put("start", start)
            end = (self.start + self.length) / self.speed
            if end > self.duration:
                raise InputError(
                    f"--duration: the bump ends at {end:g} s "
                    f"({self.start + self.length:g} m at {self.speed:g} "
                    f"m/s), after the run's {self.duration:g} s")
        if self.kind == "sweep":
            put("amplitude", _positive(self.amplitude,
                                       "the sweep's amplitude", "m"))
            put("f_start", _positive(self.f_start, "the sweep's f_start",
                                     "Hz"))
            put("f_stop", _positive(self.f_stop, "the sweep's f_stop", "Hz"))
            if self.f_stop <= self.f_start:
                raise InputError(f"the sweep needs f_start < f_stop (Hz), "
                                 f"got {self.f_start:g} and {self.f_stop:g}")

    def period(self):
        """``"random"``: the profile's period T_p (s), max(duration,
        1 / (n_low speed))."""
        return max(self.duration, 1.0 / (self.n_low * self.speed))

    def components(self):
        """``"random"``: the harmonics, (n_k (cycles/m), A_k (m), phi_k
        (rad)) arrays, zr = sum_k A_k cos(2 pi n_k v t + phi_k)."""
        k, amplitude, phase = _harmonics(self)
        return k / (self.speed * self.period()), amplitude, phase

    def params(self):
        """The source block's parameters (bump, sweep)."""
        if self.kind == "bump":
            return {"height": self.height, "length": self.length,
                    "start": self.start, "speed": self.speed}
        if self.kind == "sweep":
            return {"amplitude": self.amplitude, "f_start": self.f_start,
                    "f_stop": self.f_stop, "duration": self.duration}
        return {}

    def source(self, name="road"):
        """The source block: outputs ``zr`` (m) and ``zr_dot`` (m/s).

        ``"random"``: :func:`mrdamper.blocks.roads.periodic_signal`, the
        periodic
        quintic spline through the harmonic sum and its own derivative (no
        time events); ``"bump"``: :func:`mrdamper.blocks.roads.haversine_bump`,
        zr = height/2 (1 - cos(2 pi (speed t - start) / length)) on the
        bump, whose two ends are its time events; ``"sweep"``:
        :func:`mrdamper.blocks.roads.sine_sweep`, zr = amplitude sin(phi(t))
        with
        phi' = 2 pi f_start (f_stop / f_start)^(t / duration).
        """
        if self.kind == "bump":
            return haversine_bump(self.params(), name=name)
        if self.kind == "sweep":
            return sine_sweep(self.params(), name=name)
        return periodic_signal(self.period(), _grid(self), "zr", name=name)

    def profile(self, t):
        """(zr, zr_dot) at the times ``t`` (s, an array): the values the
        source block plays, computed for all times at once."""
        t = np.asarray(t, dtype=float)
        if self.kind == "bump":
            zr, zr_dot = haversine(t, **self.params())
        elif self.kind == "sweep":
            zr, zr_dot = log_chirp(t, **self.params())
        else:
            zr, zr_dot = periodic_quintic_many(t.ravel(),
                                             _spline(self)).reshape(2, -1)
            zr, zr_dot = zr.reshape(t.shape), zr_dot.reshape(t.shape)
        return np.asarray(zr, dtype=float), np.asarray(zr_dot, dtype=float)

    def fastest_hz(self):
        """The highest temporal frequency in zr (Hz): the random road's
        fastest harmonic (about n_high speed), the bump's speed / length,
        the sweep's f_stop."""
        if self.kind == "bump":
            return self.speed / self.length
        if self.kind == "sweep":
            return self.f_stop
        return _highest(self) / self.period()

    def label(self):
        """A short name: "C at 20 m/s", "bump 50 mm at 20 m/s",
        "sweep 0.5-25 Hz"."""
        if self.kind == "bump":
            return f"bump {self.height * 1e3:g} mm at {self.speed:g} m/s"
        if self.kind == "sweep":
            return f"sweep {self.f_start:g}-{self.f_stop:g} Hz"
        return f"{self.road_class} at {self.speed:g} m/s"

    def describe(self):
        """What the road is, as a JSON-able dict (SI units)."""
        common = {"kind": self.kind, "duration_s": self.duration}
        if self.kind == "bump":
            return {**common, "shape": "haversine",
                    "height_m": self.height, "length_m": self.length,
                    "start_m": self.start, "speed_m_per_s": self.speed,
                    "time_events_s": [self.start / self.speed,
                                      (self.start + self.length)
                                      / self.speed]}
        if self.kind == "sweep":
            return {**common, "shape": "logarithmic sine sweep of zr",
                    "amplitude_m": self.amplitude,
                    "f_start_Hz": self.f_start, "f_stop_Hz": self.f_stop}
        k = _harmonics(self)[0]
        return {**common, "standard": "ISO 8608",
                "class": self.road_class,
                "gd_n0_m3": GD_N0[self.road_class],
                "n0_cycles_per_m": N0, "waviness": WAVINESS,
                "band_cycles_per_m": [self.n_low, self.n_high],
                "speed_m_per_s": self.speed, "seed": int(self.seed),
                "rms_m": band_rms(self.road_class, self.n_low, self.n_high),
                "method": "harmonic superposition, random phases",
                "harmonics": int(len(k)),
                "spacing_cycles_per_m": 1.0 / (self.speed * self.period()),
                "period_s": self.period(),
                "playback": f"periodic quintic spline, {len(_grid(self))} "
                            f"samples"}


def _highest(road):
    """The random road's highest harmonic number k (n_k = k dn)."""
    dn = 1.0 / (road.speed * road.period())
    return int(math.floor(road.n_high / dn + 0.5))


def _grid_size(highest):
    """Playback samples: :data:`SAMPLES_PER_PERIOD` per period of harmonic
    ``highest``, a size the FFT is fast for."""
    return fft.next_fast_len(max(SAMPLES_PER_PERIOD * highest, 64),
                             real=True)


@lru_cache(maxsize=8)
def _harmonics(road):
    """Harmonic numbers k, amplitudes A_k and phases phi_k (see the
    module docstring)."""
    dn = 1.0 / (road.speed * road.period())
    k = np.arange(max(int(math.floor(road.n_low / dn + 0.5)), 1),
                  _highest(road) + 1)
    low = np.clip((k - 0.5) * dn, road.n_low, road.n_high)
    high = np.clip((k + 0.5) * dn, road.n_low, road.n_high)
    power = GD_N0[road.road_class] * N0 ** 2 * (1.0 / low - 1.0 / high)
    keep = power > 0
    k, power = k[keep], power[keep]
    phase = np.random.default_rng(road.seed).uniform(0.0, 2 * np.pi, len(k))
    return k, np.sqrt(2 * power), phase


@lru_cache(maxsize=4)
def _grid(road):
    """zr at the playback grid's M times j T_p / M: the inverse real FFT of
    (M / 2) A_k e^(i phi_k) at bins k."""
    k, amplitude, phase = _harmonics(road)
    size = _grid_size(_highest(road))
    spectrum = np.zeros(size // 2 + 1, dtype=complex)
    spectrum[k] = 0.5 * size * amplitude * np.exp(1j * phase)
    values = fft.irfft(spectrum, n=size)
    values.flags.writeable = False
    return values


@lru_cache(maxsize=2)
def _spline(road):
    """The playback spline of :func:`_grid` (many-times form)."""
    return PeriodicQuintic(road.period(), _grid(road))
