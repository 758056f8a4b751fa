"""Sources: blocks whose outputs depend on time and parameters only."""

import numpy as np
import control as ct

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
        return np.array([X * np.sin(w * t), X * w * np.cos(w * t)])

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
    return 1.0 if theta % (2 * np.pi) < np.pi else -1.0


def _sawtooth(theta):
    """scipy.signal.sawtooth(theta): rising from -1 to 1 over [0, 2 pi)."""
    return (theta % (2 * np.pi)) / np.pi - 1.0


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
        return np.array([p["Fc_amplitude"] * float(wave(theta))])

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
