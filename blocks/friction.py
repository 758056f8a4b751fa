"""Friction-type models of an MR damper (not of the thesis's review):
Dahl's friction state, the viscous-plus-Dahl force of Ikhouane and Dyke
2007 and a LuGre-type force on the same state (their descriptions:
:mod:`mrdamper.models.dahl`, :mod:`mrdamper.models.lugre`)."""

from mrdamper.blocks import Block, Crossing, leaf


def friction_rate(w, xdot, rho):
    """dw/dt of the friction state (Dahl's, as Ikhouane and Dyke 2007 use
    it)."""
    return rho * (xdot - abs(xdot) * w)


def friction_state(params=None, name="friction_state"):
    """The friction state w (Dahl's, P. R. Dahl 1968) of the viscous-plus-
    Dahl MR damper model (F. Ikhouane and S. J. Dyke, "Modeling and
    identification of a shear mode magnetorheological damper", Smart
    Materials and Structures 16, 605-616, 2007), and, as rho times the
    bristle deflection, of the LuGre-type model (:func:`lugre_force`).

    Signals
    -------
    inputs : ``xdot`` (m/s)
    outputs : ``w`` (-)
    states : ``w``
    params : ``rho`` (1/m)

    Equation
    --------
    dw/dt = rho (xdot - |xdot| w)

    From rest |w| stays below 1. Along a stroke of one sign w relaxes
    exponentially in the displacement: w = s - (s - w0) exp(-rho |x - x0|),
    s = sgn(xdot), from w0 at x0 (Eq 2.2 with n = 1, beta = 0 and A =
    gamma = rho).

    Discontinuity: dw/dt kinks where xdot changes sign (|xdot|); a solver
    must not step across it.
    """
    block = Block("mrdamper.blocks.friction.friction_state",
                  ("dw/dt = rho (xdot - |xdot| w)",),
                  update=friction_rate, params=("rho",),
                  crossings=lambda p: (Crossing("xdot", 0.0),))
    return leaf(block, inputs=["xdot"], outputs=["w"], states=["w"],
                params=params, name=name)


def dahl_sum(u, xdot, w, kx_a, kx_b, kw_a, kw_b, f0):
    """The viscous-plus-Dahl force."""
    return (kx_a + kx_b * u) * xdot + (kw_a + kw_b * u) * w + f0


def dahl_force(params=None, name="force"):
    """Viscous-plus-Dahl model (Ikhouane and Dyke 2007): a viscous term
    and Dahl's friction state, each coefficient affine in the command.

    Signals
    -------
    inputs : ``u`` filtered command, ``xdot`` (m/s), ``w`` Dahl's state
        (:func:`friction_state`)
    outputs : ``F`` (N)
    params : ``kx_a``, ``kx_b`` (N s/m, per unit of command), ``kw_a``,
        ``kw_b`` (N, per unit of command), ``f0`` (N)

    Equation
    --------
    F = kx(u) xdot + kw(u) w + f0,  kx = kx_a + kx_b u,  kw = kw_a + kw_b u

    Continuous: w is a state.
    """
    block = Block("mrdamper.blocks.friction.dahl_force",
                  ("F = (kx_a + kx_b u) xdot + (kw_a + kw_b u) w + f0",),
                  output=dahl_sum,
                  params=("kx_a", "kx_b", "kw_a", "kw_b", "f0"),
                  vectorized=True)
    return leaf(block, inputs=["u", "xdot", "w"], outputs=["F"],
                params=params, name=name)


def lugre_sum(u, xdot, w, rho, kz_a, kz_b, sigma_1, c_a, c_b, f0):
    """The LuGre-type force, from Dahl's normalised state w = rho z."""
    zdot = xdot - abs(xdot) * w
    return ((kz_a + kz_b * u) * w / rho + sigma_1 * zdot
            + (c_a + c_b * u) * xdot + f0)


def lugre_force(params=None, name="force"):
    """LuGre-type model of an MR damper (after R. Jiménez and L.
    Álvarez-Icaza, "LuGre friction model for a magnetorheological damper",
    Structural Control and Health Monitoring 12, 91-116, 2005): a bristle
    deflection z whose stiffness is affine in the command, its
    micro-damping, and a viscous term affine in the command.

    Signals
    -------
    inputs : ``u`` filtered command, ``xdot`` (m/s), ``w`` the normalised
        deflection rho z (:func:`friction_state`: w' = rho (xdot - |xdot| w),
        which is z' = xdot - rho |xdot| z times rho)
    outputs : ``F`` (N)
    params : ``rho`` (1/m, the paper's sigma_0 a_0), ``kz_a``, ``kz_b``
        (N/m, per unit of command: sigma_a, sigma_0), ``sigma_1`` (N s/m),
        ``c_a``, ``c_b`` (N s/m, per unit of command: sigma_2, sigma_b),
        ``f0`` (N)

    Equation
    --------
    z' = xdot - rho |xdot| z
    F = (kz_a + kz_b u) z + sigma_1 z' + (c_a + c_b u) xdot + f0

    Continuous: z is a state (F jumps with z' where xdot changes sign,
    by 2 sigma_1 |xdot| z, zero at the reversal itself).
    """
    block = Block("mrdamper.blocks.friction.lugre_force",
                  ("F = (kz_a + kz_b u) w / rho + sigma_1 (xdot - |xdot| w)"
                   " + (c_a + c_b u) xdot + f0",),
                  output=lugre_sum,
                  params=("rho", "kz_a", "kz_b", "sigma_1", "c_a", "c_b",
                          "f0"), vectorized=True)
    return leaf(block, inputs=["u", "xdot", "w"], outputs=["F"],
                params=params, name=name)
