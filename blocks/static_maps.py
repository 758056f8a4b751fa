"""Static maps: memoryless subsystems (scheduling, sums, force equations)."""

from blocks import Block, leaf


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
    block = Block("blocks.static_maps.scheduled_coefficient",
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
    block = Block("blocks.static_maps.relative_velocity",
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
    block = Block("blocks.static_maps.bouc_wen_force",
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
    block = Block("blocks.static_maps.spencer_force",
                  ("F = c1 ydot + k1 (x - x0)   (2.5)",), output=spencer_sum,
                  params=("k1", "x0"), vectorized=True)
    return leaf(block, inputs=["c1", "ydot", "x"], outputs=["F"],
                params=params, name=name)
