"""Dynamic blocks: the subsystems of Chapter 3 that hold a state."""

import numpy as np
import control as ct


def current_filter(params=None, name="current_filter"):
    """First-order current filter, Eq 2.4 (Figs 3.6 and 3.12).

    Signals
    -------
    inputs : ``i`` commanded (applied) current (A); the thesis's v
    outputs : ``u`` filtered (effective) current (A)
    states : ``u``
    params : ``eta`` filter rate (1/s)

    Equation
    --------
    du/dt = -eta (u - i)                                    (2.4)

    A step of height I from u = 0 gives u = I (1 - exp(-eta t)).
    """
    def update(t, u, i, p):
        return [-p["eta"] * (u[0] - i[0])]

    # No output function: the output is the state (no direct feedthrough).
    return ct.nlsys(update, None, inputs=["i"],
                    outputs=["u"], states=["u"], params=dict(params or {}),
                    name=name)


def hysteresis(velocity="xdot", params=None, name="hysteresis"):
    """Bouc-Wen hysteretic variable z, Eq 2.2 (Fig 3.10) and Eq 2.6 (Fig 3.16).

    One block serves both models: the Bouc-Wen model feeds it the piston
    velocity ``xdot`` (Eq 2.2), the modified model the relative velocity
    ``xdot - ydot`` (Eq 2.6). The name of the input signal is chosen by
    ``velocity`` so that ``control.interconnect`` wires it by name.

    Signals
    -------
    inputs : ``velocity`` (m/s), named ``xdot`` by default
    outputs : ``z`` (-)
    states : ``z``
    params : ``A``, ``beta``, ``gamma`` (1/m^n), ``n``

    Equation (with Eq 2.2's misprinted ``beta x |z|^n`` read as
    ``beta xdot |z|^n``, Bouc-Wen's form)
    --------
    dz/dt = -gamma |v| z |z|^(n-1) - beta v |z|^n + A v     (2.2), (2.6)

    From rest, |z| stays below z_max = (A / (beta + gamma))^(1/n).
    """
    def update(t, z, v, p):
        (v,), (zz,) = v.tolist(), z.tolist()   # Python floats: faster
        az = abs(zz)
        return [-p["gamma"] * abs(v) * zz * az ** (p["n"] - 1)
                - p["beta"] * v * az ** p["n"] + p["A"] * v]

    # No output function: the output is the state (no direct feedthrough).
    return ct.nlsys(update, None, inputs=[velocity],
                    outputs=["z"], states=["z"], params=dict(params or {}),
                    name=name)


def hysteresis_bound(params):
    """z_max = (A / (beta + gamma))^(1/n), the bound of |z| from rest (Eq 2.2).

    On a loading branch dz/dt -> 0 as |z| -> z_max, so z saturates there.
    """
    return (params["A"] / (params["beta"] + params["gamma"])) ** (1.0 / params["n"])


def internal_displacement(params=None, name="internal_displacement"):
    """Internal displacement y of the modified Bouc-Wen model, Eq 2.7 (Fig 3.17).

    Signals
    -------
    inputs : ``z``, ``x`` (m), ``xdot`` (m/s), ``alpha`` (N), ``c0``, ``c1`` (N s/m)
    outputs : ``y`` (m), ``ydot`` (m/s)
    states : ``y``
    params : ``k0`` (N/m)

    Equation
    --------
    dy/dt = (alpha z + c0 xdot + k0 (x - y)) / (c0 + c1)   (2.7)

    c0 + c1 > 0 for every valid parameter set. python-control's plain
    ``interconnect`` makes its first fixed-point sweep with every internal
    signal still 0, so c0 + c1 = 0 occurs there only; the block returns 0 for
    that sweep instead of nan, which would poison the sweep's matrix product.
    """
    def ydot(y, inputs, p):
        z, x, xdot, alpha, c0, c1 = inputs
        damping = c0 + c1
        if damping == 0.0:
            return 0.0
        return (alpha * z + c0 * xdot + p["k0"] * (x - y[0])) / damping

    return ct.nlsys(
        lambda t, y, w, p: np.array([ydot(y, w, p)]),
        lambda t, y, w, p: np.array([y[0], ydot(y, w, p)]),
        inputs=["z", "x", "xdot", "alpha", "c0", "c1"],
        outputs=["y", "ydot"], states=["y"], params=dict(params or {}),
        name=name)
