"""Sources: blocks whose outputs depend on time and parameters only.

Each source declares its discontinuities (see :mod:`mrdamper.blocks`): the
times
its outputs jump or kink (``time_events``), and, where it knows them, the
times an output crosses a level (``crossing_times``), so that a block
downstream that kinks there (the hysteresis at a velocity reversal) has its
restarts computed in advance instead of located.
"""

import bisect
import hashlib

import numpy as np
from scipy.interpolate import CubicSpline, PPoly

from mrdamper.blocks import Block, leaf
from mrdamper.constants.thesis import EXCITATION


def sine_wave(t, X, omega):
    """x = X sin(omega t) and its derivative xdot."""
    return X * np.sin(omega * t), X * omega * np.cos(omega * t)


def _reversals_of(velocity):
    """``crossing_times`` of an excitation whose ``velocity`` output
    changes sign at :func:`velocity_reversals` and nowhere else."""
    def crossing_times(signal, level, params, duration):
        if signal == velocity and level == 0.0:
            return velocity_reversals(params["omega"], duration)
        return None
    return crossing_times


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
    thesis used, so the defaults are X = 1 m, omega = 1 rad/s. The velocity
    changes sign at :func:`velocity_reversals`.
    """
    block = Block("mrdamper.blocks.sources.sine_excitation",
                  ("x = X sin(omega t)", "xdot = X omega cos(omega t)"),
                  output=sine_wave, params=("X", "omega"), time=True,
                  vectorized=True, crossing_times=_reversals_of("xdot"))
    return leaf(block, inputs=[], outputs=["x", "xdot"],
                params={**EXCITATION, **(params or {})}, name=name)


def triangle_wave(t, X, omega):
    """A triangle wave of peak X and period 2 pi / omega, in phase with
    X sin(omega t), and its derivative (+-2 X omega / pi)."""
    theta = omega * t
    return (X * (2 / np.pi) * np.arcsin(np.sin(theta)),
            X * omega * (2 / np.pi) * np.sign(np.cos(theta)))


def triangle_excitation(params=None, name="excitation"):
    """Displacement excitation as a triangle wave (constant-speed strokes).

    Signals
    -------
    outputs : ``x`` (m), ``xdot`` (m/s)
    params : ``X`` peak (m), ``omega`` (rad/s): the period is 2 pi / omega

    Equations
    ---------
    x = X (2/pi) arcsin(sin(omega t)),  xdot = X omega (2/pi) sign(cos(omega t))

    The velocity jumps between +-2 X omega / pi at the turning points,
    :func:`velocity_reversals`, which are its time events and its
    crossings of zero.
    """
    block = Block("mrdamper.blocks.sources.triangle_excitation",
                  ("x = X (2/pi) arcsin(sin(omega t))",
                   "xdot = X omega (2/pi) sign(cos(omega t))"),
                  output=triangle_wave, params=("X", "omega"), time=True,
                  vectorized=True, crossing_times=_reversals_of("xdot"),
                  time_events=lambda p, duration: velocity_reversals(
                      p["omega"], duration))
    return leaf(block, inputs=[], outputs=["x", "xdot"],
                params={**EXCITATION, **(params or {})}, name=name)


def sine_sum(t, amplitudes, omegas, phases):
    """x = sum_k X_k sin(omega_k t + phi_k) and its derivative, at one
    time."""
    theta = omegas * t + phases
    return (np.sum(amplitudes * np.sin(theta)),
            np.sum(amplitudes * omegas * np.cos(theta)))


def sine_sum_many(t, amplitudes, omegas, phases):
    """:func:`sine_sum` at many times (the same arithmetic)."""
    theta = np.multiply.outer(t, omegas) + phases
    return (np.sum(amplitudes * np.sin(theta), axis=-1),
            np.sum(amplitudes * omegas * np.cos(theta), axis=-1))


def sum_of_sines_excitation(amplitudes, omegas, phases=None,
                            name="excitation"):
    """Displacement excitation as a sum of sines.

    Signals
    -------
    outputs : ``x`` (m), ``xdot`` (m/s)
    params : none (the components are the block's data)

    Equations
    ---------
    x = sum_k X_k sin(omega_k t + phi_k),
    xdot = sum_k X_k omega_k cos(omega_k t + phi_k)

    The velocity's sign changes are not known in advance: a block that
    kinks there has them located during the integration.
    """
    amplitudes = np.asarray(amplitudes, dtype=float).reshape(-1)
    omegas = np.asarray(omegas, dtype=float).reshape(-1)
    phases = (np.zeros_like(omegas) if phases is None
              else np.asarray(phases, dtype=float).reshape(-1))
    if not len(amplitudes) == len(omegas) == len(phases) >= 1:
        raise ValueError("sum_of_sines_excitation needs as many amplitudes, "
                         "angular frequencies and phases, at least one")
    block = Block("mrdamper.blocks.sources.sum_of_sines_excitation",
                  ("x = sum_k X_k sin(omega_k t + phi_k)",
                   "xdot = sum_k X_k omega_k cos(omega_k t + phi_k)"),
                  output=sine_sum, array_output=sine_sum_many,
                  constants=(amplitudes, omegas, phases), time=True,
                  vectorized=True)
    return leaf(block, inputs=[], outputs=["x", "xdot"], name=name)


def held_value(t, starts, values):
    """The value of a piecewise-constant signal at ``t``: ``values[k]``
    from ``starts[k]`` on (the first value before ``starts[0]``)."""
    return values[max(bisect.bisect_right(starts, t) - 1, 0)]


def held_values(t, starts, values):
    """:func:`held_value` at many times."""
    k = np.searchsorted(starts, t, side="right") - 1
    return np.asarray(values)[np.maximum(k, 0)]


def steps(starts, values, signal="i", name="steps"):
    """A piecewise-constant signal (a current switched between levels,
    Simulink's Repeating Sequence Stair or a From Workspace without
    interpolation).

    Signals
    -------
    outputs : ``signal`` (e.g. ``i``, A)
    params : none (the steps are the block's data)

    Equation
    --------
    signal(t) = values[k] for starts[k] <= t < starts[k + 1]

    Its time events are the starts where the value changes.
    """
    starts = [float(s) for s in starts]
    values = [float(v) for v in values]
    if len(starts) != len(values) or not starts or any(
            b <= a for a, b in zip(starts, starts[1:])):
        raise ValueError("steps needs as many values as strictly increasing "
                         "start times, at least one")
    changes = np.array([s for s, a, b in zip(starts[1:], values, values[1:])
                        if a != b])

    def time_events(params, duration):
        return changes[(changes > 0) & (changes < duration)]

    block = Block("mrdamper.blocks.sources.steps",
                  (f"{signal}(t) = values[k] for starts[k] <= t < "
                   f"starts[k + 1]",),
                  output=held_value, array_output=held_values,
                  constants=(starts, values), time=True,
                  vectorized=True, time_events=time_events)
    return leaf(block, inputs=[], outputs=[signal], name=name)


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


def force_phase(t, Fc_period, Fc_phase):
    """theta = 2 pi t / Fc_period + Fc_phase, the desired force's phase."""
    return 2 * np.pi * t / Fc_period + Fc_phase


def desired_sine(t, Fc_amplitude, Fc_period, Fc_phase):
    """Fc = Fc_amplitude sin(theta), Fig 3.20."""
    return Fc_amplitude * np.sin(force_phase(t, Fc_period, Fc_phase))


def desired_square(t, Fc_amplitude, Fc_period, Fc_phase):
    """Fc = Fc_amplitude square(theta), Fig 3.20."""
    return Fc_amplitude * _square(force_phase(t, Fc_period, Fc_phase))


def desired_sawtooth(t, Fc_amplitude, Fc_period, Fc_phase):
    """Fc = Fc_amplitude sawtooth(theta), Fig 3.20."""
    return Fc_amplitude * _sawtooth(force_phase(t, Fc_period, Fc_phase))


#: The desired force's kernel per waveform (of :data:`WAVEFORMS`): one
#: kernel each rather than the waveform passed as data, so that a
#: compiled backend sees a plain function call.
DESIRED_FORCES = {"sine": desired_sine, "square": desired_square,
                  "sawtooth": desired_sawtooth}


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

    The square and sawtooth waves jump at :func:`desired_force_edges`,
    the block's time events.
    """
    if waveform not in WAVEFORMS:
        raise ValueError(f"waveform must be one of {sorted(WAVEFORMS)}, "
                         f"got {waveform!r}")
    block = Block(
        "mrdamper.blocks.sources.desired_force",
        (f"Fc = Fc_amplitude {waveform}(2 pi t / Fc_period + Fc_phase)",),
        output=DESIRED_FORCES[waveform],
        params=("Fc_amplitude", "Fc_period", "Fc_phase"),
        time=True, vectorized=True,
        time_events=lambda p, duration: desired_force_edges(
            waveform, p["Fc_period"], p["Fc_phase"], duration))
    return leaf(block, inputs=[], outputs=["Fc"], params=params, name=name)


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


class Samples:
    """Recorded samples prepared for playback: every signal as a cubic on
    each sample interval k, in powers of t - t_k (``cubics``, shape
    (N, 4, signals); row N - 1 holds every signal at its last sample), and,
    for many times at once, the spline and the samples themselves."""

    def __init__(self, times, values, names, cubic, held=()):
        self.times, self.values, self.names = times, values, list(names)
        self.smooth = [k for k, n in enumerate(names) if n in cubic]
        self.held = [k for k, n in enumerate(names)
                     if n in held and n not in cubic]
        self.linear = [k for k, n in enumerate(names)
                       if n not in cubic and n not in held]
        self.spline = (CubicSpline(times, values[self.smooth].T)
                       if self.smooth else None)
        # (c3, c2, c1, c0): the spline's coefficients, (0, 0, slope, value)
        # or (0, 0, 0, value)
        self.cubics = np.zeros((len(times), 4, len(names)))
        if self.smooth:
            self.cubics[:-1, :, self.smooth] = np.moveaxis(self.spline.c, 1,
                                                           0)
        self.cubics[:-1, 2, self.linear] = (np.diff(values[self.linear],
                                                    axis=1)
                                            / np.diff(times)).T
        self.cubics[:, 3, :] = values.T
        self.grid = times.tolist()
        self.first, self.end = self.grid[0], self.grid[-1]
        self.last = len(self.grid) - 1


def playback(t, samples):
    """Every recorded signal at one time ``t``: the interval's cubic,
    each signal held at its first and last sample outside the record."""
    held = min(max(t, samples.first), samples.end)
    k = min(bisect.bisect_right(samples.grid, held) - 1, samples.last)
    dt = held - samples.grid[k]
    c3, c2, c1, c0 = samples.cubics[k]
    return ((c3 * dt + c2) * dt + c1) * dt + c0


def playback_one(t, samples):
    """:func:`playback` of a recording of one signal, as a number."""
    return playback(t, samples)[0]


def playback_many(t, samples):
    """:func:`playback` at many times: ``scipy``'s spline for the smooth
    signals, ``numpy.interp`` for the linear ones, the sample at or before
    each time for the held ones (the same polynomials)."""
    held = np.clip(t, samples.first, samples.end)
    out = np.empty((len(samples.names), len(t)))
    if samples.smooth:
        out[samples.smooth] = samples.spline(held).T
    for k in samples.linear:
        out[k] = np.interp(held, samples.times, samples.values[k])
    if samples.held:
        at = np.searchsorted(samples.times, held, side="right") - 1
        out[samples.held] = samples.values[samples.held][:, at]
    return out


def sampled_signals(times, values, names, cubic=(), held=(),
                    name="recording"):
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
    Zero-order hold, s(t) = s_k on [t_k, t_(k+1)), for the signals in
    ``held`` (From Workspace without interpolation, or a DAC: a commanded
    current); the not-a-knot cubic spline through the samples
    (``scipy.interpolate.CubicSpline``) for those in ``cubic``; linear
    interpolation, s(t) = s_k + (t - t_k) (s_(k+1) - s_k) /
    (t_(k+1) - t_k) on [t_k, t_(k+1)], for the others. Every output is
    held at its first sample before the first time and at its last from
    the last on.

    A linear interpolant has a kink at every sample, and an adaptive
    solver then takes about one step per sample; the spline is twice
    continuously differentiable, so the smooth motion signals are given
    as ``cubic`` (measured: a 10 s trace at 1 kHz runs twice as fast and
    six times more accurately at rtol 1e-7). A stepped signal (a commanded
    current switched between levels) is held or linear, so it does not
    ring. Discontinuities: the block's time events are each jump of a held
    signal (the sample time where it changes by more than 1 % of its
    range, :func:`sampled_steps`) and the two kinks of each jump of a
    linear one; the zeros of a signal (:func:`sampled_reversals`, a
    velocity's reversals) are its crossing times.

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
    held : collection of str
        The names held from each sample to the next (zero-order hold).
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
    samples = Samples(times, values, names, cubic, held)

    def time_events(params, duration):
        found = ([sampled_steps(times, values[k]) for k in samples.linear]
                 + [sampled_steps(times, values[k], held=True)
                    for k in samples.held])
        return np.unique(np.concatenate(found)) if found else np.array([])

    def crossing_times(signal, level, params, duration):
        if signal not in samples.names:
            return None
        k = samples.names.index(signal)
        row = values[k] if level == 0.0 else values[k] - level
        if k in samples.held:
            side = np.sign(row)
            return times[1:][side[1:] != side[:-1]]
        return sampled_reversals(times, row, cubic=k in samples.smooth)

    equation = []
    if samples.linear:
        equation.append("s(t) = s_k + (t - t_k) (s_(k+1) - s_k) / "
                        "(t_(k+1) - t_k) (" + ", ".join(
                            names[k] for k in samples.linear) + ")")
    if samples.smooth:
        equation.append("s(t) = the not-a-knot cubic spline through the "
                        "samples (" + ", ".join(
                            names[k] for k in samples.smooth) + ")")
    if samples.held:
        equation.append("s(t) = s_k for t_k <= t < t_(k+1) (" + ", ".join(
            names[k] for k in samples.held) + ")")
    block = Block("mrdamper.blocks.sources.sampled_signals", tuple(equation),
                  output=playback if len(names) > 1 else playback_one,
                  array_output=playback_many,
                  constants=(samples,), time=True, vectorized=True,
                  time_events=time_events, crossing_times=crossing_times)
    return leaf(block, inputs=[], outputs=list(names), name=name)


#: The spline roots :func:`sampled_reversals` found, by the digests of
#: its samples: an identification runs the same recorded trace hundreds
#: of times, and the roots of a 50,000-sample spline take 0.2 s. The
#: oldest of :data:`_SPLINE_ROOTS_KEPT` go first.
_SPLINE_ROOTS = {}
_SPLINE_ROOTS_KEPT = 16


def _digest(values):
    """A digest of an array's bytes (and shape), the key of a cache."""
    values = np.ascontiguousarray(values)
    return hashlib.blake2b(values.tobytes() + str(values.shape).encode(),
                           digest_size=16).digest()


def spline_roots(spline):
    """The finite real roots of a cubic ``spline`` (a ``PPoly``) inside
    its span: those of SciPy's ``spline.roots(extrapolate=False)``, bit
    for bit, found ten times faster on a 52,000-sample record (15 ms
    against 144 ms) by solving only where a root can be.

    An interval whose cubic c3 s^3 + c2 s^2 + c1 s + c0 cannot come back
    to 0 over its length h (|c0| above twice (|c3| h^2 + |c2| h + |c1|)
    h) holds none, and keeps the sign of c0. The others, in runs of
    neighbours, go to SciPy as one piecewise polynomial with the same
    coefficients, each gap between runs a constant of the sign the
    spline keeps across it, so that SciPy finds the same roots in each
    interval and no sign change at a joint that the spline lacks."""
    c, x = spline.c, spline.x
    h = np.diff(x)
    reach = ((np.abs(c[0]) * h + np.abs(c[1])) * h + np.abs(c[2])) * h
    kept = np.flatnonzero(np.abs(c[3]) <= 2.0 * reach
                          + 4.0 * np.finfo(float).eps * np.abs(c[3]))
    if kept.size == 0:
        return np.array([])
    last = np.flatnonzero(np.diff(kept) > 1)          # a run ends there
    run = np.concatenate([[0], np.cumsum(np.diff(kept) > 1)])
    at = np.arange(kept.size) + run                   # a gap before each run
    coefficients = np.zeros((c.shape[0], kept.size + last.size))
    breaks = np.empty(kept.size + last.size + 1)
    coefficients[:, at] = c[:, kept]
    breaks[at] = x[kept]
    gaps = at[last] + 1
    sign = np.sign(c[-1, kept[last + 1]])
    coefficients[-1, gaps] = np.where(sign == 0.0, 1.0, sign)
    breaks[gaps] = x[kept[last] + 1]
    breaks[-1] = x[kept[-1] + 1]
    roots = PPoly(coefficients, breaks).roots(extrapolate=False)
    return roots[np.isfinite(roots)]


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
        key = (_digest(times), _digest(v))
        if key not in _SPLINE_ROOTS:
            roots = spline_roots(CubicSpline(times, v))
            if len(_SPLINE_ROOTS) >= _SPLINE_ROOTS_KEPT:
                _SPLINE_ROOTS.pop(next(iter(_SPLINE_ROOTS)))
            _SPLINE_ROOTS[key] = np.unique(
                roots[(roots > times[0]) & (roots < times[-1])])
        return _SPLINE_ROOTS[key].copy()
    sign = np.sign(v)
    nonzero = np.flatnonzero(sign != 0)
    if len(nonzero) < 2:
        return np.array([])
    a, b = nonzero[:-1], nonzero[1:]
    change = sign[a] != sign[b]
    a, b = a[change], b[change]
    return times[a] + (times[b] - times[a]) * v[a] / (v[a] - v[b])


def sampled_steps(times, values, fraction=0.01, held=False):
    """Sample times at a jump of a stepped signal.

    A recorded piecewise-constant signal (a commanded current switched
    between levels) becomes, interpolated linearly, a ramp over one sample
    interval at each switch; its two kinks are where a solver should
    restart. Held (zero-order hold), it jumps at the sample where the new
    value starts. An interval counts as a jump when the signal changes
    across it by more than ``fraction`` of the signal's whole range, so a
    smoothly varying signal has none.

    Returns
    -------
    ndarray
        Sorted distinct sample times: both ends of each jump's interval,
        or, ``held``, its end only.
    """
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float)
    spread = float(np.ptp(values)) if len(values) else 0.0
    if spread == 0.0:
        return np.array([])
    jumps = np.flatnonzero(np.abs(np.diff(values)) > fraction * spread)
    if held:
        return times[jumps + 1]
    return np.unique(np.concatenate([times[jumps], times[jumps + 1]]))
