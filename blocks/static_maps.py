"""Static maps: memoryless subsystems (scheduling, sums, force equations)."""

from mrdamper.blocks import Block, leaf
from mrdamper.blocks.dynamics import body_acceleration


def scheduled(u, offset, slope):
    """A coefficient linear in the filtered current, Eq 2.3 and Eq 2.8."""
    return offset + slope * u


def scheduled_coefficient(coefficient, offset, slope, params=None, name=None):
    """A coefficient linear in the filtered current, Eq 2.3 and Eq 2.8.

    One block per coefficient, as the thesis draws one subsystem each:
    alpha, k0, c0 for the Bouc-Wen model (Figs 3.7, 3.8, 3.9; Eq 2.3) and
    c0, c1, alpha for the modified model (Figs 3.13, 3.14, 3.15; Eq 2.8).

    Signals
    -------
    inputs : ``u`` filtered current (A)
    outputs : ``coefficient`` (e.g. ``alpha``)
    params : ``offset``, ``slope`` (e.g. ``alpha_a``, ``alpha_b``)

    Equation
    --------
    coefficient(u) = offset + slope u                       (2.3), (2.8)
    """
    block = Block("mrdamper.blocks.static_maps.scheduled_coefficient",
                  (f"{coefficient}(u) = {offset} + {slope} u   (2.3), (2.8)",),
                  output=scheduled, params=(offset, slope), vectorized=True)
    return leaf(block, inputs=["u"], outputs=[coefficient], params=params,
                name=name or f"{coefficient}_schedule")


def difference(a, b):
    """a - b."""
    return a - b


def relative_velocity(name="relative_velocity"):
    """Sum block xdot - ydot feeding the hysteresis of Fig 3.16 (Eq 2.6).

    Signals
    -------
    inputs : ``xdot``, ``ydot`` (m/s)
    outputs : ``xdot_rel`` (m/s)

    Equation
    --------
    xdot_rel = xdot - ydot                                  (2.6)
    """
    block = Block("mrdamper.blocks.static_maps.relative_velocity",
                  ("xdot_rel = xdot - ydot   (2.6)",), output=difference,
                  vectorized=True)
    return leaf(block, inputs=["xdot", "ydot"], outputs=["xdot_rel"],
                name=name)


def bouc_wen_sum(alpha, c0, k0, z, x, xdot, x0):
    """The Bouc-Wen damper force, Eq 2.1."""
    return alpha * z + c0 * xdot + k0 * (x - x0)


def bouc_wen_force(params=None, name="force"):
    """Damping force of the Bouc-Wen model, Eq 2.1 (the sum in Fig 3.11).

    Signals
    -------
    inputs : ``alpha`` (N), ``c0`` (N s/m), ``k0`` (N/m), ``z``, ``x`` (m), ``xdot`` (m/s)
    outputs : ``F`` (N)
    params : ``x0`` (m), the spring's rest position

    Equation
    --------
    F = alpha z + c0 xdot + k0 (x - x0)                     (2.1)
    """
    block = Block("mrdamper.blocks.static_maps.bouc_wen_force",
                  ("F = alpha z + c0 xdot + k0 (x - x0)   (2.1)",),
                  output=bouc_wen_sum, params=("x0",), vectorized=True)
    return leaf(block, inputs=["alpha", "c0", "k0", "z", "x", "xdot"],
                outputs=["F"], params=params, name=name)


def spencer_sum(c1, ydot, x, k1, x0):
    """The modified (Spencer) damper force, Eq 2.5 in Spencer's form."""
    return c1 * ydot + k1 * (x - x0)


def spencer_force(params=None, name="force"):
    """Damping force of the modified Bouc-Wen model, Eq 2.5 (Fig 3.18).

    Eq 2.5 prints F = alpha z + c0 (xdot - ydot) + k0 (x - y) + k1 (x - y).
    By Eq 2.7, alpha z + c0 (xdot - ydot) + k0 (x - y) = c1 ydot, so the
    force is Spencer's F = c1 ydot + k1 (x - x0), which is what is built
    here (the printed last term k1 (x - y) is Spencer's k1 (x - x0)).

    Signals
    -------
    inputs : ``c1`` (N s/m), ``ydot`` (m/s), ``x`` (m)
    outputs : ``F`` (N)
    params : ``k1`` (N/m), ``x0`` (m)

    Equation
    --------
    F = c1 ydot + k1 (x - x0)                               (2.5)
    """
    block = Block("mrdamper.blocks.static_maps.spencer_force",
                  ("F = c1 ydot + k1 (x - x0)   (2.5)",), output=spencer_sum,
                  params=("k1", "x0"), vectorized=True)
    return leaf(block, inputs=["c1", "ydot", "x"], outputs=["F"],
                params=params, name=name)


def stroke(zs, zu, zs_dot, zu_dot):
    """The damper's stroke and its rate between body and wheel."""
    return zs - zu, zs_dot - zu_dot


def suspension_stroke(name="stroke"):
    """The damper's displacement and velocity in the quarter car: the
    body's relative to the wheel's.

    Signals
    -------
    inputs : ``zs``, ``zu`` (m), ``zs_dot``, ``zu_dot`` (m/s)
    outputs : ``x`` suspension travel (m), ``xdot`` (m/s), the damper's
        inputs

    Equation
    --------
    x = zs - zu,  xdot = zs_dot - zu_dot
    """
    block = Block("mrdamper.blocks.static_maps.suspension_stroke",
                  ("x = zs - zu", "xdot = zs_dot - zu_dot"), output=stroke,
                  vectorized=True)
    return leaf(block, inputs=["zs", "zu", "zs_dot", "zu_dot"],
                outputs=["x", "xdot"], name=name)


def ride_loads(zs, zu, F, zr, ms, ks, kt):
    """The body's acceleration and the dynamic tyre load."""
    return body_acceleration(zs, zu, F, ms, ks), kt * (zr - zu)


def ride_outputs(params=None, name="ride"):
    """What ride comfort and road holding are judged by: the body's
    acceleration and the dynamic tyre load (the quarter car's own
    equation, :func:`mrdamper.blocks.dynamics.body_acceleration`).

    Signals
    -------
    inputs : ``zs``, ``zu`` (m), ``F`` (N), ``zr`` (m)
    outputs : ``zs_ddot`` body acceleration (m/s^2), ``tyre_load``
        dynamic tyre load (N, positive pressing the tyre on the road)
    params : ``ms`` (kg), ``ks``, ``kt`` (N/m)

    Equation
    --------
    zs_ddot = (-ks (zs - zu) - F) / ms,  tyre_load = kt (zr - zu)
    """
    block = Block("mrdamper.blocks.static_maps.ride_outputs",
                  ("zs_ddot = (-ks (zs - zu) - F) / ms",
                   "tyre_load = kt (zr - zu)"),
                  output=ride_loads, params=("ms", "ks", "kt"),
                  vectorized=True)
    return leaf(block, inputs=["zs", "zu", "F", "zr"],
                outputs=["zs_ddot", "tyre_load"], params=params, name=name)


def viscous(xdot, c):
    """A linear viscous damper's force."""
    return c * xdot


def viscous_damper(params=None, name="viscous_damper"):
    """A linear viscous damper, F = c xdot: the passive car damper the MR
    damper is compared with, and the case with closed-form ride figures.

    Signals
    -------
    inputs : ``xdot`` (m/s)
    outputs : ``F`` (N)
    params : ``c`` (N s/m)

    Equation
    --------
    F = c xdot
    """
    block = Block("mrdamper.blocks.static_maps.viscous_damper",
                  ("F = c xdot",),
                  output=viscous, params=("c",), vectorized=True)
    return leaf(block, inputs=["xdot"], outputs=["F"], params=params,
                name=name)


def state_feedback(x, zs_dot, zu, zr, zu_dot, k_travel, k_body, k_tyre,
                   k_wheel):
    """fc = -K (x, zs_dot, zu - zr, zu_dot)."""
    return -(k_travel * x + k_body * zs_dot + k_tyre * (zu - zr)
             + k_wheel * zu_dot)


def optimal_force(params=None, name="lqr"):
    """The desired force of an LQR design on the linear quarter car with an
    ideal force actuator (the outer loop of clipped-optimal control, Dyke
    et al. 1996), a full state feedback on the suspension travel, the body
    velocity, the tyre deflection and the wheel velocity.

    Signals
    -------
    inputs : ``x`` (m), ``zs_dot`` (m/s), ``zu``, ``zr`` (m), ``zu_dot`` (m/s)
    outputs : ``Fc`` desired damper force (N)
    params : ``k_travel``, ``k_tyre`` (N/m), ``k_body``, ``k_wheel``
        (N s/m): the gain K (:func:`mrdamper.studies.suspension.lqr_gains`)

    Equation
    --------
    Fc = -(k_travel x + k_body zs_dot + k_tyre (zu - zr) + k_wheel zu_dot)
    """
    block = Block("mrdamper.blocks.static_maps.optimal_force",
                  ("Fc = -(k_travel x + k_body zs_dot + k_tyre (zu - zr)"
                   " + k_wheel zu_dot)",),
                  output=state_feedback,
                  params=("k_travel", "k_body", "k_tyre", "k_wheel"),
                  vectorized=True)
    return leaf(block, inputs=["x", "zs_dot", "zu", "zr", "zu_dot"],
                outputs=["Fc"], params=params, name=name)
