"""Control blocks: the force-tracking controller of Eq 3.1 (Fig 3.21)."""

from blocks import Block, Crossing, leaf


def eq_3_1(desired, actual, gain_b, gain_g, i_min, i_max):
    """Eq 3.1: the commanded current and the force error Fc - G Fd.

    i = clip(B (Fc - G Fd) sign(Fd), Imin, Imax), with sign(0) = 0; Eq 3.1's
    second line prints ``> Imin``, the clipping law needs ``< Imin``, which
    is what is computed here.
    """
    sign = (actual > 0) - (actual < 0)
    command = gain_b * (desired - gain_g * actual) * sign
    return min(max(command, i_min), i_max), desired - gain_g * actual


def switching_surfaces(gain_b, i_min, i_max):
    """Where the current of Eq 3.1 switches, as crossings of the
    controller's signals: ``F`` through 0 (sign(Fd) jumps), and the force
    error Fc - G F through 0 and through +-Imin/B and +-Imax/B (the law
    B (Fc - G F) sign(F) meets a limit: a kink, a near jump for a large B).
    """
    surfaces = [Crossing("F", 0.0), Crossing("force_error", 0.0)]
    if gain_b != 0:
        for limit in sorted({abs(i_min), abs(i_max)} - {0.0}):
            surfaces += [Crossing("force_error", limit / abs(gain_b)),
                         Crossing("force_error", -limit / abs(gain_b))]
    return tuple(surfaces)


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
        (:func:`switching_surfaces`, the block's declared crossings)
    params : ``gain_b`` B (A/N), ``gain_g`` G (-), ``i_min``, ``i_max`` (A)

    Equation
    --------
    i = Imax                   if B (Fc - G Fd) sign(Fd) > Imax
    i = Imin                   if B (Fc - G Fd) sign(Fd) < Imin      (3.1)
    i = B (Fc - G Fd) sign(Fd) otherwise
    """
    block = Block(
        "blocks.control.force_tracking_controller",
        ("i = Imax   if B (Fc - G Fd) sign(Fd) > Imax",
         "i = Imin   if B (Fc - G Fd) sign(Fd) < Imin   (3.1)",
         "i = B (Fc - G Fd) sign(Fd)   otherwise"),
        output=eq_3_1, params=("gain_b", "gain_g", "i_min", "i_max"),
        crossings=lambda p: switching_surfaces(p["gain_b"], p["i_min"],
                                               p["i_max"]))
    return leaf(block, inputs=["Fc", "F"], outputs=["i", "force_error"],
                params=params, name=name)
