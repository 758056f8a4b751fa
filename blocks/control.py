"""Control blocks: the force-tracking controller of Eq 3.1 (Fig 3.21)."""

from mrdamper.blocks import Block, Crossing, leaf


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
        "mrdamper.blocks.control.force_tracking_controller",
        ("i = Imax   if B (Fc - G Fd) sign(Fd) > Imax",
         "i = Imin   if B (Fc - G Fd) sign(Fd) < Imin   (3.1)",
         "i = B (Fc - G Fd) sign(Fd)   otherwise"),
        output=eq_3_1, params=("gain_b", "gain_g", "i_min", "i_max"),
        crossings=lambda p: switching_surfaces(p["gain_b"], p["i_min"],
                                               p["i_max"]))
    return leaf(block, inputs=["Fc", "F"], outputs=["i", "force_error"],
                params=params, name=name)


# Semi-active suspension laws (the outer loop of a car's damper). A
# damper only dissipates: its force has the sign of its stroke rate
# xdot = zs_dot - zu_dot. Each law asks for a force only where the damper
# can give it, and declares where that changes (its signals through 0).

def skyhook_force(zs_dot, xdot, c_sky):
    """Skyhook (Karnopp, Crosby and Harwood 1974): the force of a damper
    c_sky from the body to a fixed sky, F = c_sky zs_dot, where the damper
    can give it (zs_dot xdot > 0), else 0."""
    return c_sky * zs_dot if zs_dot * xdot > 0 else 0.0


def groundhook_force(zu_dot, xdot, c_ground):
    """Groundhook (Valasek et al. 1997): a damper c_ground from the wheel
    to the ground, wheel force -c_ground zu_dot, i.e. damper force
    F = -c_ground zu_dot, where the damper can give it (zu_dot xdot < 0),
    else 0."""
    return -c_ground * zu_dot if zu_dot * xdot < 0 else 0.0


def hybrid_force(zs_dot, zu_dot, xdot, c_sky, c_ground, hybrid_weight):
    """Hybrid (Ahmadian): the weighted mix w skyhook + (1 - w) groundhook."""
    return (hybrid_weight * skyhook_force(zs_dot, xdot, c_sky)
            + (1.0 - hybrid_weight) * groundhook_force(zu_dot, xdot,
                                                       c_ground))


def on_off_current(zs_dot, xdot, i_min, i_max):
    """On-off skyhook: Imax where skyhook asks for a force, else Imin."""
    return i_max if zs_dot * xdot > 0 else i_min


def clipped_current(Fc, F, i_min, i_max, force_band):
    """Clipped-optimal (Dyke, Spencer, Sain and Carlson 1996): Imax where
    (Fc - F) F > 0 (the force must grow in magnitude towards Fc), else
    Imin, the step smoothed over a band of force error ``force_band``;
    and the force error Fc - F."""
    sign = (F > 0) - (F < 0)
    share = min(max((Fc - F) * sign / force_band, 0.0), 1.0)
    return i_min + (i_max - i_min) * share, Fc - F


def _zero_crossings(*signals):
    return lambda p: tuple(Crossing(s, 0.0) for s in signals)


def skyhook(params=None, name="skyhook"):
    """Continuous skyhook: the desired force of the Eq 3.1 inner loop.

    Signals
    -------
    inputs : ``zs_dot`` body velocity, ``xdot`` stroke rate (m/s)
    outputs : ``Fc`` desired damper force (N)
    params : ``c_sky`` (N s/m)

    Equation
    --------
    Fc = c_sky zs_dot   if zs_dot xdot > 0
    Fc = 0              otherwise
    """
    block = Block("mrdamper.blocks.control.skyhook",
                  ("Fc = c_sky zs_dot   if zs_dot xdot > 0",
                   "Fc = 0   otherwise"),
                  output=skyhook_force, params=("c_sky",),
                  crossings=_zero_crossings("zs_dot", "xdot"))
    return leaf(block, inputs=["zs_dot", "xdot"], outputs=["Fc"],
                params=params, name=name)


def groundhook(params=None, name="groundhook"):
    """Groundhook: the desired force of the Eq 3.1 inner loop.

    Signals
    -------
    inputs : ``zu_dot`` wheel velocity, ``xdot`` stroke rate (m/s)
    outputs : ``Fc`` desired damper force (N)
    params : ``c_ground`` (N s/m)

    Equation
    --------
    Fc = -c_ground zu_dot   if zu_dot xdot < 0
    Fc = 0                  otherwise
    """
    block = Block("mrdamper.blocks.control.groundhook",
                  ("Fc = -c_ground zu_dot   if zu_dot xdot < 0",
                   "Fc = 0   otherwise"),
                  output=groundhook_force, params=("c_ground",),
                  crossings=_zero_crossings("zu_dot", "xdot"))
    return leaf(block, inputs=["zu_dot", "xdot"], outputs=["Fc"],
                params=params, name=name)


def hybrid(params=None, name="hybrid"):
    """Hybrid skyhook-groundhook: the desired force of the Eq 3.1 inner
    loop.

    Signals
    -------
    inputs : ``zs_dot``, ``zu_dot``, ``xdot`` (m/s)
    outputs : ``Fc`` desired damper force (N)
    params : ``c_sky``, ``c_ground`` (N s/m), ``hybrid_weight`` w (-)

    Equation
    --------
    Fc = w Fc_skyhook + (1 - w) Fc_groundhook
    """
    block = Block("mrdamper.blocks.control.hybrid",
                  ("Fc = w Fc_skyhook + (1 - w) Fc_groundhook",),
                  output=hybrid_force,
                  params=("c_sky", "c_ground", "hybrid_weight"),
                  crossings=_zero_crossings("zs_dot", "zu_dot", "xdot"))
    return leaf(block, inputs=["zs_dot", "zu_dot", "xdot"], outputs=["Fc"],
                params=params, name=name)


def skyhook_on_off(params=None, name="skyhook_on_off"):
    """On-off skyhook: the current itself, no inner loop.

    Signals
    -------
    inputs : ``zs_dot``, ``xdot`` (m/s)
    outputs : ``i`` commanded current (A)
    params : ``i_min``, ``i_max`` (A)

    Equation
    --------
    i = Imax   if zs_dot xdot > 0
    i = Imin   otherwise
    """
    block = Block("mrdamper.blocks.control.skyhook_on_off",
                  ("i = Imax   if zs_dot xdot > 0", "i = Imin   otherwise"),
                  output=on_off_current, params=("i_min", "i_max"),
                  crossings=_zero_crossings("zs_dot", "xdot"))
    return leaf(block, inputs=["zs_dot", "xdot"], outputs=["i"],
                params=params, name=name)


def clipped_optimal(params=None, name="clipped_optimal"):
    """Clipped-optimal current law (Dyke et al. 1996): the current from the
    LQR's desired force and the measured force, no inner loop.

    Dyke's law is a step, i = Imax H((Fc - F) F). Between the step and the
    current filter of Eq 2.4 the loop slides on F = Fc, switching
    infinitely often (a located crossing at each switch would never end),
    so the step is taken as the limit of a ramp over a band of force
    error dF: the current rises from Imin to Imax as (Fc - F) sign(F)
    goes from 0 to dF
    (:data:`mrdamper.constants.vehicle.CLIPPED_FORCE_BAND_N`).
    It is still a current only where (Fc - F) F > 0.

    Signals
    -------
    inputs : ``Fc`` desired force (N), ``F`` damper force (N)
    outputs : ``i`` commanded current (A); ``force_error`` Fc - F (N)
    params : ``i_min``, ``i_max`` (A), ``force_band`` dF (N)

    Equation
    --------
    i = Imin + (Imax - Imin) clip((Fc - F) sign(F) / dF, 0, 1)
    (-> Imax H((Fc - F) F) as dF -> 0)
    """
    def surfaces(p):
        band = abs(p["force_band"])
        return (Crossing("F", 0.0), Crossing("force_error", 0.0),
                Crossing("force_error", band), Crossing("force_error", -band))

    block = Block("mrdamper.blocks.control.clipped_optimal",
                  ("i = Imin + (Imax - Imin) clip((Fc - F) sign(F) / dF, 0, 1)",),
                  output=clipped_current,
                  params=("i_min", "i_max", "force_band"),
                  crossings=surfaces)
    return leaf(block, inputs=["Fc", "F"], outputs=["i", "force_error"],
                params=params, name=name)


# Dyke's step itself, with its switch held in a latch the engine sets at
# each located crossing (blocks.Crossing's ``latch``): the right-hand side
# is then smooth between restarts, and where the loop slides on F = Fc the
# engine says so (chattering), or holds the switch as a sampled or real
# controller does (a switching hysteresis, a minimum dwell time:
# mrdamper.engine.restarts.Switching).

def clipped_switch_rate(on, Fc, F, i_min, i_max):
    """The latch's derivative: 0 (the engine sets it at each switch)."""
    return 0.0


def clipped_switch_current(on, Fc, F, i_min, i_max):
    """Dyke's law with its switch latched: i = Imax where the latch is on
    (the engine keeps it on while (Fc - F) F > 0), else Imin; the force
    error Fc - F and the switching signal (Fc - F) F."""
    return (i_max if on > 0.5 else i_min), Fc - F, (Fc - F) * F


def clipped_optimal_switch(params=None, name="clipped_optimal"):
    """Clipped-optimal current law (Dyke et al. 1996) as the hard switch
    it is, i = Imax H((Fc - F) F), no band.

    The switch is the latch ``on``, a state the engine sets (1 while the
    switching signal s = (Fc - F) F is above 0, 0 below) at the start of
    the run and at each located crossing of s through 0
    (:class:`blocks.Crossing` with ``latch``). Around the current filter
    of Eq 2.4 the loop slides on F = Fc, where the exact switch chatters
    and the run stops saying so; a switching hysteresis (a band of s, in
    N^2) or a minimum dwell time (the controller's sample time) goes
    through it as a sampled or real controller would
    (:class:`mrdamper.engine.restarts.Switching`).

    Signals
    -------
    inputs : ``Fc`` desired force (N), ``F`` damper force (N)
    states : ``on`` the latch (0 or 1)
    outputs : ``i`` commanded current (A); ``force_error`` Fc - F (N);
        ``s`` (Fc - F) F (N^2), the switching signal
    params : ``i_min``, ``i_max`` (A)

    Equation
    --------
    i = Imax   if on,  on = H((Fc - F) F) at each crossing
    i = Imin   otherwise
    """
    block = Block("mrdamper.blocks.control.clipped_optimal_switch",
                  ("i = Imax if on else Imin",
                   "on = H((Fc - F) F), set at each crossing of s = (Fc - F) F"),
                  update=clipped_switch_rate, output=clipped_switch_current,
                  params=("i_min", "i_max"),
                  crossings=lambda p: (Crossing("s", 0.0, latch="on"),))
    return leaf(block, inputs=["Fc", "F"], outputs=["i", "force_error", "s"],
                states=["on"], params=params, name=name)
