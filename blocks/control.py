"""Control blocks: the force-tracking controller of Eq 3.1 (Fig 3.21)."""

import numpy as np
import control as ct


def tracking_current(desired, actual, gain_b, gain_g, i_min, i_max):
    """The command current of Eq 3.1 (elementwise for arrays).

    i = clip(B (Fc - G Fd) sign(Fd), Imin, Imax), with sign(0) = 0.

    Eq 3.1's second line prints ``> Imin``; the clipping law needs
    ``< Imin``, which is what is computed here.
    """
    command = gain_b * (desired - gain_g * actual) * np.sign(actual)
    return np.clip(command, i_min, i_max)


def force_tracking_controller(params=None, name="controller"):
    """Saturating force-tracking controller, Eq 3.1 (Fig 3.21).

    The damper's force Fd is fed back with gain G and compared with the
    desired force Fc; the error is scaled by the proportional gain B, kept
    only while it points the way the force does, and clipped to the
    allowed currents.

    Signals
    -------
    inputs : ``Fc`` desired force (N), ``F`` actual damper force Fd (N)
    outputs : ``i`` commanded current (A)
    params : ``gain_b`` B (A/N), ``gain_g`` G (-), ``i_min``, ``i_max`` (A)

    Equation
    --------
    i = Imax                   if B (Fc - G Fd) sign(Fd) > Imax
    i = Imin                   if B (Fc - G Fd) sign(Fd) < Imin      (3.1)
    i = B (Fc - G Fd) sign(Fd) otherwise
    """
    def output(t, state, w, p):
        return np.array([tracking_current(w[0], w[1], p["gain_b"],
                                          p["gain_g"], p["i_min"],
                                          p["i_max"])])

    return ct.nlsys(None, output, inputs=["Fc", "F"], outputs=["i"],
                    params=dict(params or {}), name=name)
