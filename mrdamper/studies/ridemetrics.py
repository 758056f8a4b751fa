"""Ride metrics of a quarter-car run: RMS body acceleration, its ISO 2631-1
Wk-weighted RMS, RMS and largest suspension travel, RMS dynamic tyre load,
the statistical error of a sample RMS, and the transmissibility from the
road to the body.

Two ways in:

- :class:`mrdamper.studies.runstatistics.RunStatistics`, what a run's
  metrics are: an observer of the integration
  (:func:`mrdamper.engine.simulation.chunks`' ``observer``) that integrates
  each signal's square over every step the solver took, on the step's
  dense output (Gauss-Legendre, :mod:`mrdamper.engine.steps`), runs the Wk
  filter exactly over the same dense output, and locates each maximum
  inside its step. So the metrics are integrals over the run, to the
  solver's accuracy, and do not depend on the output rate.
- The functions of uniformly sampled traces (SI units): :func:`rms` (the
  mean of the samples' squares), :func:`weighted_rms`, :func:`ride_metrics`,
  for a record given as samples (a measurement, a file), and the
  statistical error and transmissibility, which are about samples anyway.
"""

import math

import numpy as np
import control as ct
from scipy import signal

from mrdamper.blocks.weighting import wk_weighting

#: The Wk filter's slowest decay rate (1/s): its slowest poles, the high
#: pass at f1 = 0.4 Hz, Q1 = 1/sqrt(2), decay as e^(-2 pi f1 t / (2 Q1)).
WK_SLOWEST_DECAY = float(min(-p.real for p in wk_weighting().poles()))

#: Time (s) for the Wk filter's start-up transient to fall to 1e-3 of its
#: initial size, ln(1000) / :data:`WK_SLOWEST_DECAY` (3.9 s): what to
#: ``discard`` from a stationary record (a random road) before its
#: weighted RMS.
WK_SETTLING_S = math.log(1000.0) / WK_SLOWEST_DECAY


def rms(x):
    """Root mean square of the samples ``x``: sqrt(mean(x^2))."""
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x)))


def _uniform_step(t):
    """The sample interval of uniformly sampled times ``t``."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) < 2:
        raise ValueError("need at least two sample times")
    steps = np.diff(t)
    dt = (t[-1] - t[0]) / (len(t) - 1)
    if not (dt > 0 and np.all(np.abs(steps - dt) <= 1e-6 * dt)):
        raise ValueError("the samples must be uniformly spaced in time")
    return dt


def weighted_rms(t, acceleration, discard=0.0):
    """The ISO 2631-1 Wk-weighted RMS of an acceleration (m/s^2).

    The acceleration is filtered by
    :func:`mrdamper.blocks.weighting.wk_weighting`
    with ``control.forced_response``, from a filter at rest at ``t[0]``,
    and the RMS taken over ``t >= t[0] + discard``.

    Transients. Starting at rest is exact for a record that starts from
    rest, the acceleration zero before ``t[0]`` (a car at rest, or coasting
    on a smooth road, before a bump): keep ``discard = 0``. A stationary
    record (a random road) did not start at rest: the filter's start-up
    transient then decays as e^(-1.78 t) (the 0.4 Hz high pass), and
    ``discard = WK_SETTLING_S`` (3.9 s) leaves it below 1e-3 of its size.

    Sampling. ``forced_response`` takes the input as linear between
    samples, which passes a component at f with the gain
    sinc^2(f / fs) (fs = 1 / dt): at fs = 1 kHz, -0.3 % at 30 Hz and -3 % at
    100 Hz, where Wk is already below 0.09; sample at 1 kHz or more.

    Parameters
    ----------
    t : array_like, shape (N,)
        Uniformly spaced times (s).
    acceleration : array_like, shape (N,)
        The body's vertical acceleration (m/s^2).
    discard : float
        The length (s) at the start left out of the RMS.

    Returns
    -------
    float
        The weighted RMS a_w (m/s^2).
    """
    t = np.asarray(t, dtype=float)
    _uniform_step(t)
    a = np.asarray(acceleration, dtype=float)
    if a.shape != t.shape:
        raise ValueError("need one acceleration sample per time")
    keep = t >= t[0] + discard
    if not np.any(keep):
        raise ValueError(f"discard = {discard} s leaves no samples")
    weighted = ct.forced_response(wk_weighting(), t, a).outputs
    return rms(np.asarray(weighted)[keep])


def rms_standard_error(x, dt):
    """The statistical (standard) error of the sample RMS of a stationary,
    correlated signal ``x`` sampled every ``dt`` s.

    The mean square m = mean(y), y = x^2, of N correlated samples has the
    variance var(y) 2 tau / N, with tau = 1/2 + sum_k rho_y(k) the
    integrated autocorrelation time of y in samples (rho_y its
    autocorrelation, from the FFT). The sum is cut at the first lag W with
    W >= 5 tau(W) (Sokal's automatic window: past it, the sample
    autocorrelation is mostly noise). Then se(RMS) = se(m) / (2 RMS). No
    Gaussian assumption is made; the estimate itself is uncertain by about
    sqrt(2 (2 W + 1) / N) relative.

    Parameters
    ----------
    x : array_like, shape (N,)
        The samples.
    dt : float
        The sample interval (s), for the correlation time in the error
        raised when the record is too short.

    Returns
    -------
    float
        The standard error of ``rms(x)``, in the units of x.

    Raises
    ------
    ValueError
        When the window is not found within N / 10 lags: the record is
        shorter than about 50 correlation times, too short to estimate its
        own error.
    """
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n < 100:
        raise ValueError("need at least 100 samples")
    y = x * x
    y = y - y.mean()
    variance = float(np.mean(y * y))
    root = rms(x)
    if variance == 0.0 or root == 0.0:
        return 0.0
    size = 1 << (2 * n - 1).bit_length()
    spectrum = np.fft.rfft(y, size)
    rho = np.fft.irfft(spectrum * np.conj(spectrum), size)[:n] / (n * variance)
    tau = 0.5 + np.cumsum(rho[1:])
    lags = np.arange(1, n)
    window = np.flatnonzero(lags >= 5 * tau)
    if len(window) == 0 or window[0] > n // 10:
        raise ValueError(
            f"the record ({n * dt:g} s) is too short for its own statistical "
            f"error: x^2's correlation time exceeds {n // 50 * dt:g} s")
    tau_int = max(float(tau[window[0]]), 0.5)
    return math.sqrt(variance * 2 * tau_int / n) / (2 * root)


def transmissibility(t, road, body, band=None, segments=8):
    """The transmissibility |H1(f)| from ``road`` to ``body``, the H1
    estimate |S_rb(f) / S_rr(f)| of the cross and auto spectral densities.

    - ``segments > 1`` (a random road, a stationary input): Welch's method
      (``scipy.signal.csd`` and ``welch``), that many Hann-windowed
      segments of half overlap, each segment's mean removed; the
      resolution is about (segments + 1) / (2 duration) Hz, and a
      resonance narrower than a few resolutions is flattened.
    - ``segments == 1`` (a sweep, a transient input from rest): the whole
      record, rectangular window, nothing removed: H1 is then the ratio
      of the record's Fourier transforms Y(f) / X(f), exact for a linear
      system at rest at ``t[0]`` except for the part of its response cut
      off at the end (felt near the sweep's last frequencies).

    Parameters
    ----------
    t : array_like, shape (N,)
        Uniformly spaced times (s).
    road, body : array_like, shape (N,)
        The input (e.g. zr, m) and the output (e.g. the body's
        displacement, m, or its acceleration, m/s^2: then H1 is in 1/s^2).
    band : (float, float), optional
        The frequencies (Hz) to keep, ends included; by default all above 0.
    segments : int
        See above.

    Returns
    -------
    f, magnitude : ndarray
        Frequencies (Hz) and |H1| there.
    """
    dt = _uniform_step(t)
    road = np.asarray(road, dtype=float)
    body = np.asarray(body, dtype=float)
    if road.shape != body.shape or len(road) != len(t):
        raise ValueError("need one road and one body sample per time")
    if segments == 1:
        options = {"nperseg": len(road), "window": "boxcar",
                   "detrend": False}
    elif segments > 1:
        options = {"nperseg": 2 * len(road) // (segments + 1)}
    else:
        raise ValueError(f"segments must be >= 1, got {segments}")
    f, s_rb = signal.csd(road, body, fs=1.0 / dt, **options)
    _, s_rr = signal.welch(road, fs=1.0 / dt, **options)
    low, high = band if band is not None else (0.0, np.inf)
    keep = (f > 0) & (f >= low) & (f <= high) & (s_rr > 0)
    return f[keep], np.abs(s_rb[keep] / s_rr[keep])


def ride_metrics(t, body_acceleration, suspension_travel, tyre_load,
                 discard=0.0):
    """The ride metrics of sampled traces (SI units): each RMS the mean of
    the samples' squares, the largest travel the largest sample (a run's
    own are
    :class:`mrdamper.studies.runstatistics.RunStatistics`').

    Parameters
    ----------
    t : array_like, shape (N,)
        Uniformly spaced times (s).
    body_acceleration : array_like
        The sprung mass's acceleration (m/s^2).
    suspension_travel : array_like
        The suspension's deflection from static equilibrium, zs - zu (m).
    tyre_load : array_like
        The dynamic tyre load, the tyre force less its static part (N).
    discard : float
        The length (s) at the start left out of every metric (see
        :func:`weighted_rms`: :data:`WK_SETTLING_S` for a random road).

    Returns
    -------
    dict
        ``body_acceleration_rms`` (m/s^2), ``body_acceleration_wk_rms``
        (m/s^2, ISO 2631-1 Wk), ``suspension_travel_rms`` (m),
        ``suspension_travel_max`` (m, the largest absolute value),
        ``tyre_load_rms`` (N); the signals are taken as given (no mean
        removed).
    """
    t = np.asarray(t, dtype=float)
    keep = t >= t[0] + discard
    travel = np.asarray(suspension_travel, dtype=float)[keep]
    return {
        "body_acceleration_rms": rms(np.asarray(body_acceleration)[keep]),
        "body_acceleration_wk_rms": weighted_rms(t, body_acceleration,
                                                 discard),
        "suspension_travel_rms": rms(travel),
        "suspension_travel_max": float(np.max(np.abs(travel))),
        "tyre_load_rms": rms(np.asarray(tyre_load)[keep]),
    }

