"""Dynamic blocks: the subsystems of Chapter 3 that hold a state."""

import numpy as np

from mrdamper.blocks import Block, Crossing, leaf


def filter_rate(u, i, eta):
    """du/dt of the current filter, Eq 2.4."""
    return -eta * (u - i)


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

    A step of height I from u = 0 gives u = I (1 - exp(-eta t)). The
    output is the state, so a jump of ``i`` only kinks ``u``; the source
    of the jump declares it.
    """
    block = Block("mrdamper.blocks.dynamics.current_filter",
                  ("du/dt = -eta (u - i)   (2.4)",),
                  update=filter_rate, params=("eta",))
    return leaf(block, inputs=["i"], outputs=["u"], states=["u"],
                params=params, name=name)


def hysteresis_rate(z, v, A, beta, gamma, n):
    """dz/dt of the Bouc-Wen hysteresis, Eq 2.2 and Eq 2.6 (with Eq 2.2's
    misprinted ``beta x |z|^n`` read as ``beta xdot |z|^n``)."""
    az = abs(z)
    return -gamma * abs(v) * z * az ** (n - 1) - beta * v * az ** n + A * v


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

    Discontinuity: dz/dt kinks where the velocity changes sign (|v|), and
    z turns from one flat branch to the other there; a solver must not
    step across it.
    """
    block = Block(
        "mrdamper.blocks.dynamics.hysteresis",
        (f"dz/dt = -gamma |{velocity}| z |z|^(n-1) - beta {velocity} |z|^n"
         f" + A {velocity}   (2.2), (2.6)",),
        update=hysteresis_rate, params=("A", "beta", "gamma", "n"),
        crossings=lambda p: (Crossing(velocity, 0.0),))
    return leaf(block, inputs=[velocity], outputs=["z"], states=["z"],
                params=params, name=name)


def hysteresis_bound(params):
    """z_max = (A / (beta + gamma))^(1/n), the bound of |z| from rest (Eq 2.2).

    On a loading branch dz/dt -> 0 as |z| -> z_max, so z saturates there.
    """
    return (params["A"] / (params["beta"] + params["gamma"])) ** (1.0 / params["n"])


def saturated_peak(params, current, velocity):
    """Peak force the Bouc-Wen equations give on the saturated branch at a
    converged constant current: alpha(I) z_max + c0(I) * velocity (Eqs
    2.1-2.3, x = 0 at peak velocity)."""
    return ((params["alpha_a"] + params["alpha_b"] * current)
            * hysteresis_bound(params)
            + (params["c0a"] + params["c0b"] * current) * velocity)


def internal_velocity(y, z, x, xdot, alpha, c0, c1, k0):
    """dy/dt of the modified model's internal displacement, Eq 2.7.

    c0 + c1 > 0 for every valid parameter set. python-control's plain
    ``interconnect`` makes its first fixed-point sweep with every internal
    signal still 0, so c0 + c1 = 0 occurs there only; 0 is returned for that
    sweep instead of nan, which would poison the sweep's matrix product.
    """
    damping = c0 + c1
    if damping == 0.0:
        return 0.0
    return (alpha * z + c0 * xdot + k0 * (x - y)) / damping


def internal_displacement_outputs(y, z, x, xdot, alpha, c0, c1, k0):
    """The outputs y and dy/dt of Eq 2.7's block."""
    return y, internal_velocity(y, z, x, xdot, alpha, c0, c1, k0)


def internal_displacement_many(y, z, x, xdot, alpha, c0, c1, k0):
    """:func:`internal_displacement_outputs` at many times (rows of
    values): the same operations element by element, the same numbers."""
    damping = np.asarray(c0 + c1)
    held = damping == 0.0
    rate = (alpha * z + c0 * xdot + k0 * (x - y)) / np.where(held, 1.0,
                                                             damping)
    return y, np.where(held, 0.0, rate)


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
    """
    block = Block(
        "mrdamper.blocks.dynamics.internal_displacement",
        ("dy/dt = (alpha z + c0 xdot + k0 (x - y)) / (c0 + c1)   (2.7)",),
        update=internal_velocity, output=internal_displacement_outputs,
        params=("k0",), vectorized=True,
        array_output=internal_displacement_many)
    return leaf(block, inputs=["z", "x", "xdot", "alpha", "c0", "c1"],
                outputs=["y", "ydot"], states=["y"], params=params, name=name)


def body_acceleration(zs, zu, F, ms, ks):
    """The sprung mass's acceleration: ms zs'' = -ks (zs - zu) - F."""
    return (-ks * (zs - zu) - F) / ms


def quarter_car_rates(zs, zs_dot, zu, zu_dot, F, zr, ms, mu, ks, kt):
    """d/dt (zs, zs_dot, zu, zu_dot) of the quarter car: Newton's second
    law for the body and the wheel (the body's in
    :func:`body_acceleration`)."""
    wheel = (ks * (zs - zu) + F - kt * (zu - zr)) / mu
    return zs_dot, body_acceleration(zs, zu, F, ms, ks), zu_dot, wheel


def quarter_car(params=None, name="quarter_car"):
    """The quarter car: sprung mass (body) and unsprung mass (wheel), the
    suspension spring and the tyre, with the damper's force between body
    and wheel (2 DOF).

    Sign convention: displacements up from static equilibrium (gravity
    balanced by the springs' preload); the damper's stroke is x = zs - zu,
    so its force F (positive resisting extension, as the damper models of
    Eqs 2.1 and 2.5 give it for xdot > 0) pulls the body down and the
    wheel up.

    Signals
    -------
    inputs : ``F`` damper force (N), ``zr`` road displacement under the
        tyre (m)
    outputs : the states (no feedthrough, so a damper fed from them and
        feeding F back forms no algebraic loop)
    states : ``zs``, ``zs_dot`` body displacement (m) and velocity (m/s);
        ``zu``, ``zu_dot`` wheel displacement (m) and velocity (m/s)
    params : ``ms``, ``mu`` (kg), ``ks``, ``kt`` (N/m)

    Equation
    --------
    ms zs'' = -ks (zs - zu) - F
    mu zu'' =  ks (zs - zu) + F - kt (zu - zr)

    The tyre stays on the road (no lift-off): the dynamic tyre load
    kt (zr - zu) is tracked, and the static load (ms + mu) g is not
    modelled.
    """
    block = Block("mrdamper.blocks.dynamics.quarter_car",
                  ("ms zs'' = -ks (zs - zu) - F",
                   "mu zu'' = ks (zs - zu) + F - kt (zu - zr)"),
                  update=quarter_car_rates, params=("ms", "mu", "ks", "kt"))
    states = ["zs", "zs_dot", "zu", "zu_dot"]
    return leaf(block, inputs=["F", "zr"], outputs=states, states=states,
                params=params, name=name)
