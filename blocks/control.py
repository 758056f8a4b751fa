"""Control blocks: the force-tracking controller of Eq 3.1 (Fig 3.21)."""

import numpy as np
import control as ct


def linear_command(desired, actual, gain_b, gain_g):
    """Eq 3.1's law before its limits: B (Fc - G Fd) sign(Fd), sign(0) = 0."""
    # numpy's sign for arrays; for one Python float, comparisons (faster)
    sign = (np.sign(actual) if isinstance(actual, (np.ndarray, np.generic))
            else (actual > 0) - (actual < 0))
    return gain_b * (desired - gain_g * actual) * sign


def tracking_current(desired, actual, gain_b, gain_g, i_min, i_max):
    """The command current of Eq 3.1 (elementwise for arrays).

    i = clip(B (Fc - G Fd) sign(Fd), Imin, Imax), with sign(0) = 0.

    Eq 3.1's second line prints ``> Imin``; the clipping law needs
    ``< Imin``, which is what is computed here.
    """
    return np.clip(linear_command(desired, actual, gain_b, gain_g),
                   i_min, i_max)


def force_tracking_controller(params=None, name="controller"):
    """Saturating force-tracking controller, Eq 3.1 (Fig 3.21).

    The damper's force Fd is fed back with gain G and compared with the
    desired force Fc; the error is scaled by the proportional gain B, kept
    only while it points the way the force does, and clipped to the
    allowed currents.

    Signals
    -------
    inputs : ``Fc`` desired force (N), ``F`` actual damper force Fd (N)
    outputs : ``i`` commanded current (A); ``force_error`` Fc - G Fd (N),
        continuous in time: the current jumps where F crosses zero and
        kinks where B * force_error crosses +-Imin or +-Imax
    params : ``gain_b`` B (A/N), ``gain_g`` G (-), ``i_min``, ``i_max`` (A)

    Equation
    --------
    i = Imax                   if B (Fc - G Fd) sign(Fd) > Imax
    i = Imin                   if B (Fc - G Fd) sign(Fd) < Imin      (3.1)
    i = B (Fc - G Fd) sign(Fd) otherwise
    """
    def output(t, state, w, p):
        desired, actual = w.tolist()   # Python floats: faster than numpy's
        command = linear_command(desired, actual, p["gain_b"], p["gain_g"])
        return [min(max(command, p["i_min"]), p["i_max"]),
                desired - p["gain_g"] * actual]

    return ct.nlsys(None, output, inputs=["Fc", "F"],
                    outputs=["i", "force_error"],
                    params=dict(params or {}), name=name)
