"""Sources: blocks whose outputs depend on time and parameters only."""

import bisect

import numpy as np
import control as ct
from scipy.interpolate import CubicSpline

from mrdamper.thesis import EXCITATION


def sine_excitation(params=None, name="excitation"):
    """Displacement excitation x = X sin(omega t) (the Sine Wave of Fig 3.11).

    Signals
    -------
    inputs : none
    outputs : ``x`` (m), ``xdot`` (m/s)
    states : none
    params : ``X`` amplitude (m), ``omega`` angular frequency (rad/s)

    Equations
    ---------
    x = X sin(omega t),  xdot = X omega cos(omega t)

    Simulink's default Sine Wave block (amplitude 1, 1 rad/s) is what the
    thesis used, so the defaults are X = 1 m, omega = 1 rad/s.
    """
    def output(t, state, inputs, p):
        X, w = p["X"], p["omega"]
        return [X * np.sin(w * t), X * w * np.cos(w * t)]

    defaults = dict(EXCITATION)
    defaults.update(params or {})
    return ct.nlsys(None, output, inputs=0, outputs=["x", "xdot"],
                    params=defaults, name=name)


def velocity_reversals(omega, duration):
    """Times in (0, duration) where xdot = X omega cos(omega t) changes sign.

    The hysteresis variable z turns from one flat branch to the other at a
    reversal; a solver must not step across one, so the simulation restarts
    the integration there.

    Parameters
    ----------
    omega : float
        Angular frequency of the excitation (rad/s), > 0.
    duration : float
        End of the simulated interval (s).

    Returns
    -------
    ndarray
        The reversal times pi/2/omega + k pi/omega inside (0, duration).
    """
    if not omega > 0:
        raise ValueError(f"omega must be > 0, got {omega}")
    k = np.arange(0, int(np.ceil(duration * omega / np.pi)) + 1)
    times = (np.pi / 2 + k * np.pi) / omega
    return times[(times > 0) & (times < duration)]


def _square(theta):
    """scipy.signal.square(theta): +1 on [0, pi), -1 on [pi, 2 pi)."""
    return np.where(np.mod(theta, 2 * np.pi) < np.pi, 1.0, -1.0)


def _sawtooth(theta):
    """scipy.signal.sawtooth(theta): rising from -1 to 1 over [0, 2 pi)."""
    return np.mod(theta, 2 * np.pi) / np.pi - 1.0


#: Waveforms of the desired force (Fig 3.20), each a function of the phase
#: angle theta with period 2 pi and values in [-1, 1]. The square and
#: sawtooth are ``scipy.signal.square`` and ``scipy.signal.sawtooth`` in
#: closed form (a test checks them against SciPy): SciPy's array functions
#: cost about 30 microseconds a scalar call, the whole right-hand side's
#: budget.
WAVEFORMS = {"sine": np.sin, "square": _square, "sawtooth": _sawtooth}

#: Phase (rad) that puts each waveform's sign on the sign of the excitation
#: velocity xdot = X omega cos(omega t) when the period is the excitation's:
#: a semi-active damper can only push against the motion. With these phases
#: the sign agrees everywhere: sin(theta + pi/2) = cos(theta); the square
#: wave is +1 on (0, pi); the sawtooth (rising from -1 to 1 over a period)
#: is positive on (pi, 2 pi), so it crosses zero at t = -pi/2 and drops at
#: t = pi/2, exactly at the velocity's reversals.
SIGN_MATCHING_PHASE = {"sine": np.pi / 2, "square": np.pi / 2,
                       "sawtooth": 3 * np.pi / 2}


def desired_force(waveform, params=None, name="desired_force"):
    """Desired (target) force Fc for force tracking, Fig 3.20.

    Signals
    -------
    inputs : none
    outputs : ``Fc`` (N)
    params : ``Fc_amplitude`` (N), ``Fc_period`` (s), ``Fc_phase`` (rad)

    Equation
    --------
    Fc = Fc_amplitude * w(2 pi t / Fc_period + Fc_phase), with w the sine,
    the square wave (``scipy.signal.square``) or the rising sawtooth
    (``scipy.signal.sawtooth``), see :data:`WAVEFORMS`.

    The square and sawtooth waves jump at :func:`desired_force_edges`;
    a simulation restarts its integration there.
    """
    if waveform not in WAVEFORMS:
        raise ValueError(f"waveform must be one of {sorted(WAVEFORMS)}, "
                         f"got {waveform!r}")
    wave = WAVEFORMS[waveform]

    def output(t, state, inputs, p):
        theta = 2 * np.pi * t / p["Fc_period"] + p["Fc_phase"]
        return [p["Fc_amplitude"] * wave(theta)]

    return ct.nlsys(None, output, inputs=0, outputs=["Fc"],
                    params=dict(params or {}), name=name)


def desired_force_edges(waveform, period, phase, duration):
    """Times in (0, duration) where the desired force of Fig 3.20 jumps:
    theta = 2 pi t / period + phase at a multiple of pi (square) or of
    2 pi (sawtooth); none for the sine."""
    step = {"sine": None, "square": np.pi, "sawtooth": 2 * np.pi}[waveform]
    if step is None:
        return np.array([])
    last = 2 * np.pi * duration / period + phase
    k = np.arange(np.floor(phase / step), np.ceil(last / step) + 1)
    times = (k * step - phase) * period / (2 * np.pi)
    return times[(times > 0) & (times < duration)]


def sampled_signals(times, values, names, cubic=(), name="recording"):
    """Recorded signals played back between their samples (Simulink's From
    Workspace block): what drives a damper diagram with a measured x(t),
    xdot(t) and i(t) instead of the Sine Wave.

    Signals
    -------
    inputs : none
    outputs : one per entry of ``names`` (e.g. ``i``, ``x``, ``xdot``)
    states : none
    params : none (the samples are data, held by the block)

    Equation
    --------
    Linear interpolation, s(t) = s_k + (t - t_k) (s_(k+1) - s_k) /
    (t_(k+1) - t_k) on [t_k, t_(k+1)], for the signals not in ``cubic``;
    the not-a-knot cubic spline through the samples
    (``scipy.interpolate.CubicSpline``) for those in ``cubic``. Every
    output is held at its first sample before the first time and at its
    last after the last.

    A linear interpolant has a kink at every sample, and an adaptive
    solver then takes about one step per sample; the spline is twice
    continuously differentiable, so the smooth motion signals are given
    as ``cubic`` (measured: a 10 s trace at 1 kHz runs twice as fast and
    six times more accurately at rtol 1e-7). A stepped signal (a commanded
    current switched between levels) stays linear, so it does not ring;
    :func:`sampled_steps` gives the kinks of its jumps and
    :func:`sampled_reversals` the velocity's sign changes, where a solver
    should restart.

    Parameters
    ----------
    times : array_like, shape (N,)
        Strictly increasing sample times (s), N >= 4.
    values : array_like, shape (len(names), N)
        One row of samples per output.
    names : list of str
        The output signal names.
    cubic : collection of str
        The names interpolated by the cubic spline.
    name : str
        The block's name.
    """
    times = np.array(times, dtype=float)
    values = np.array(values, dtype=float).reshape(len(names), -1)
    if times.ndim != 1 or len(times) < 4 or values.shape[1] != len(times):
        raise ValueError("sampled_signals needs N >= 4 times and one row of N "
                         "samples per name")
    if not np.all(np.diff(times) > 0):
        raise ValueError("sampled_signals needs strictly increasing times")
    smooth = [k for k, n in enumerate(names) if n in cubic]
    linear = [k for k, n in enumerate(names) if n not in cubic]
    spline = CubicSpline(times, values[smooth].T) if smooth else None
    # Every signal as a cubic on each interval k, in powers of t - t_k
    # (c3, c2, c1, c0): the spline's coefficients, or (0, 0, slope, value).
    cubics = np.zeros((len(times) - 1, 4, len(names)))
    if smooth:
        cubics[:, :, smooth] = np.moveaxis(spline.c, 1, 0)
    cubics[:, 2, linear] = (np.diff(values[linear], axis=1)
                            / np.diff(times)).T
    cubics[:, 3, linear] = values[linear, :-1].T
    grid = times.tolist()
    first, end, last = grid[0], grid[-1], len(grid) - 2

    def output(t, state, inputs, p):
        if isinstance(t, np.ndarray) and t.ndim:     # many times at once
            held = np.clip(t, first, end)
            out = np.empty((len(names), len(t)))
            if smooth:
                out[smooth] = spline(held).T
            for k in linear:
                out[k] = np.interp(held, times, values[k])
            return out
        held = min(max(t, first), end)
        k = min(bisect.bisect_right(grid, held) - 1, last)
        dt = held - grid[k]
        return np.dot((dt * dt * dt, dt * dt, dt, 1.0), cubics[k])

    return ct.nlsys(None, output, inputs=0, outputs=list(names), name=name)


def sampled_reversals(times, velocity, cubic=False):
    """Times where the interpolated ``velocity`` changes sign.

    Parameters
    ----------
    times, velocity : array_like, shape (N,)
        Samples, as given to :func:`sampled_signals`.
    cubic : bool
        Whether the velocity is played back by the cubic spline (else
        linearly).

    Returns
    -------
    ndarray
        Sorted; for the linear interpolant, the zero in each sample
        interval whose ends have opposite signs (a sample exactly at zero
        between samples of opposite signs counts once); for the spline,
        its real roots inside the samples' span.
    """
    times = np.asarray(times, dtype=float)
    v = np.asarray(velocity, dtype=float)
    if cubic:
        roots = CubicSpline(times, v).roots(extrapolate=False)
        roots = roots[np.isfinite(roots)]
        return np.unique(roots[(roots > times[0]) & (roots < times[-1])])
    sign = np.sign(v)
    nonzero = np.flatnonzero(sign != 0)
    if len(nonzero) < 2:
        return np.array([])
    a, b = nonzero[:-1], nonzero[1:]
    change = sign[a] != sign[b]
    a, b = a[change], b[change]
    return times[a] + (times[b] - times[a]) * v[a] / (v[a] - v[b])


def sampled_steps(times, values, fraction=0.01):
    """Sample times at either end of a jump of a stepped signal.

    A recorded piecewise-constant signal (a commanded current switched
    between levels) becomes, interpolated, a ramp over one sample interval
    at each switch; its two kinks are where a solver should restart. An
    interval counts as a jump when the signal changes across it by more
    than ``fraction`` of the signal's whole range, so a smoothly varying
    signal has none.

    Returns
    -------
    ndarray
        Sorted distinct sample times.
    """
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float)
    spread = float(np.ptp(values)) if len(values) else 0.0
    if spread == 0.0:
        return np.array([])
    jumps = np.flatnonzero(np.abs(np.diff(values)) > fraction * spread)
    return np.unique(np.concatenate([times[jumps], times[jumps + 1]]))
