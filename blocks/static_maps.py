"""Static maps: memoryless subsystems (scheduling, sums, force equations)."""

import numpy as np
import control as ct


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
    def output(t, state, u, p):
        return [p[offset] + p[slope] * u[0]]

    return ct.nlsys(None, output, inputs=["u"], outputs=[coefficient],
                    params=dict(params or {}),
                    name=name or f"{coefficient}_schedule")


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
    return ct.nlsys(None, lambda t, s, w, p: np.array([w[0] - w[1]]),
                    inputs=["xdot", "ydot"], outputs=["xdot_rel"], name=name)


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
    def output(t, state, w, p):
        # one time: Python floats (faster than numpy scalars); many: rows
        alpha, c0, k0, z, x, xdot = w.tolist() if w.ndim == 1 else w
        return [alpha * z + c0 * xdot + k0 * (x - p["x0"])]

    return ct.nlsys(None, output,
                    inputs=["alpha", "c0", "k0", "z", "x", "xdot"],
                    outputs=["F"], params=dict(params or {}), name=name)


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
    def output(t, state, w, p):
        c1, ydot, x = w
        return np.array([c1 * ydot + p["k1"] * (x - p["x0"])])

    return ct.nlsys(None, output, inputs=["c1", "ydot", "x"], outputs=["F"],
                    params=dict(params or {}), name=name)
