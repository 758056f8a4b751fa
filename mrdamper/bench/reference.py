"""The benchmark's fully compiled reference: the two bench cases' equations
written out by hand as numba functions, for the same compiled integrator
(:mod:`mrdamper.engine.integrator`) the compiled backend uses.

As :func:`mrdamper.bench.suite.flat_open_loop` and
:func:`mrdamper.bench.suite.flat_closed_loop` are the Python backend's yardstick,
these are the compiled backend's: they re-write the model's equations on
purpose, so that the generated code is measured against what a person
would write. Each takes ``p``, the numbers of :func:`packed`, in that
order; :func:`reference` gives a bench case's function and numbers, and
:func:`integrate_reference` integrates it as the compiled backend
integrates the case's diagram.
"""

from types import SimpleNamespace

import numba
import numpy as np
from numba import types

_SIGNATURE = types.void(types.float64, types.float64[::1],
                        types.float64[::1], types.float64[::1])

#: The parameters :func:`packed` lays out, in order.
OPEN_LOOP = ("eta", "gamma", "beta", "A", "n", "X", "omega", "current")
CLOSED_LOOP = ("eta", "gamma", "beta", "A", "n", "X", "omega", "alpha_a",
               "alpha_b", "c0a", "c0b", "k0a", "k0b", "x0", "gain_b",
               "gain_g", "i_min", "i_max", "Fc_amplitude", "Fc_period",
               "Fc_phase")


def packed(names, params):
    """``params`` as the reference functions read them."""
    return np.array([float(params[name]) for name in names])


@numba.njit(_SIGNATURE, cache=True)
def open_loop(t, s, p, ds):
    """The Bouc-Wen model of Fig 3.11 (Eqs 2.2, 2.4), state (u, z)."""
    eta, gamma, beta, A, n, X, w, current = (p[0], p[1], p[2], p[3], p[4],
                                             p[5], p[6], p[7])
    u, z = s[0], s[1]
    xdot = X * w * np.cos(w * t)
    az = abs(z)
    ds[0] = -eta * (u - current)                                    # (2.4)
    ds[1] = (-gamma * abs(xdot) * z * az ** (n - 1)                 # (2.2)
             - beta * xdot * az ** n + A * xdot)


@numba.njit(_SIGNATURE, cache=True)
def closed_loop(t, s, p, ds):
    """The sine force-tracking loop of Fig 3.21 around the Bouc-Wen damper
    (Eqs 2.1-2.4, 3.1), state (u, z)."""
    eta, gamma, beta, A, n, X, w = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    alpha_a, alpha_b, c0a, c0b, k0a, k0b, x0 = (p[7], p[8], p[9], p[10],
                                                p[11], p[12], p[13])
    B, G, i_min, i_max = p[14], p[15], p[16], p[17]
    amplitude, period, phase = p[18], p[19], p[20]
    u, z = s[0], s[1]
    x, xdot = X * np.sin(w * t), X * w * np.cos(w * t)
    F = ((alpha_a + alpha_b * u) * z + (c0a + c0b * u) * xdot
         + (k0a + k0b * u) * (x - x0))                              # (2.1)
    Fc = amplitude * np.sin(2 * np.pi * t / period + phase)         # Fig 3.20
    sign = (F > 0) - (F < 0)
    i = min(max(B * (Fc - G * F) * sign, i_min), i_max)            # (3.1)
    az = abs(z)
    ds[0] = -eta * (u - i)                                          # (2.4)
    ds[1] = (-gamma * abs(xdot) * z * az ** (n - 1)                 # (2.2)
             - beta * xdot * az ** n + A * xdot)


@numba.njit(_SIGNATURE, cache=True)
def no_probe(t, s, p, g):
    """Nothing watched (the reference locates nothing)."""
    return


def reference(case, params, scenario):
    """``(rhs, p)``: the hand-written compiled right-hand side of a bench
    case (``"open_loop"`` or ``"closed_loop"``) and its parameter vector
    (the open loop's current is the scenario's input ``i``)."""
    function, names = {"open_loop": (open_loop, OPEN_LOOP),
                       "closed_loop": (closed_loop, CLOSED_LOOP)}[case]
    return function, packed(names, {**params,
                                    "current": scenario.inputs.get("i", 0.0)})


def integrate_reference(rhs, p, diagram, scenario, nstates):
    """Integrate the compiled ``rhs(t, x, p, dx)`` from rest as the
    compiled backend integrates ``diagram`` (the same integrator, solver
    settings, restarts and output times; nothing located).

    Returns
    -------
    times, states, rhs_calls
    """
    from mrdamper.engine import integrator
    from mrdamper.engine.backends import native_pieces
    from mrdamper.engine.simulation import discontinuities
    native = SimpleNamespace(rhs=integrator.kernel(rhs),
                             probe=integrator.kernel(no_probe),
                             raise_python_error=lambda: None)  # no leaf
    parts = list(native_pieces(native, p, np.zeros(nstates), scenario,
                               discontinuities(diagram, scenario).times, ()))
    return (np.concatenate([part[0] for part in parts]),
            np.concatenate([part[1] for part in parts], axis=1),
            sum(part[2] for part in parts))
