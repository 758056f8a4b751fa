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
