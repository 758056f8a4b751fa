"""The compiled integrator's events and outputs within a step: the
watched signals against their levels, a crossing located by brentq on the
step's dense output, the output times a step serves, and a step shown to
an observer. Driven by :mod:`mrdamper.engine.integrator`; numba's disk
cache keyed as :mod:`mrdamper.engine.stepping`'s.
"""

import numpy as np

from mrdamper.engine.restarts import ON_THE_LEVEL
from mrdamper.engine.stepping import JIT, dense_value
from mrdamper.engine.tableaus import EPS


@JIT
def event_values(probe, p, t, x, levels, g):
    """g_j = probe(t, x)[j] - levels[j], an exact 0 taken as +1e-300."""
    probe(t, x, p, g)
    for j in range(g.size):
        g[j] -= levels[j]
        if g[j] == 0.0:
            g[j] = ON_THE_LEVEL


@JIT
def brentq_root(probe, p, levels, j, xa, xb, fa, fb, t_old, h, y_old, D, xs,
            gs):
    """SciPy's ``brentq`` (scipy/optimize/Zeros/brentq.c), xtol = rtol =
    4 eps, on event j bracketed by (xa, fa), (xb, fb) of opposite signs.

    Of the final bracket's two ends (within 4 eps of each other) the one
    on the crossing's far side (the sign of fb) is returned, so the
    restart there evaluates the right-hand side after the switch: a stiff
    method's first step, built on f and its Jacobian at the restart,
    would otherwise carry the jump of the switch in every stage and its
    step shrink to nothing."""
    xtol = rtol = 4 * EPS
    xpre, xcur, fpre, fcur = xa, xb, fa, fb
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    for _ in range(100):
        if fpre != 0 and fcur != 0 and (fpre < 0) != (fcur < 0):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur if (fcur < 0) == (fb < 0) else xblk
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:                      # interpolate
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:                                 # extrapolate
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = (-fcur * (fblk * dblk - fpre * dpre)
                        / (dblk * dpre * (fblk - fpre)))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
                spre, scur = scur, stry           # good short step
            else:
                spre = scur = sbis                # bisect
        else:
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else (delta if sbis > 0
                                                else -delta)
        dense_value(xcur, t_old, h, y_old, D, xs)
        event_values(probe, p, xcur, xs, levels, gs)
        fcur = gs[j]
    return xcur if (fcur < 0) == (fb < 0) else xblk


@JIT
def crossed_levels(g_old, g_new, direction):
    """solve_ivp's ``find_active_events`` for one event."""
    up = g_old <= 0 and g_new >= 0
    down = g_old >= 0 and g_new <= 0
    return (up and direction > 0) or (down and direction < 0) or (
        (up or down) and direction == 0)


@JIT
def emit_outputs(t_eval, ie, t_stop, t_old, h, y_old, D, t_end_state, x_end,
          y_out):
    """Fill y_out's columns for t_eval[ie:] <= t_stop from the dense
    output (x_end exactly at t_end_state); returns the next index."""
    while ie < t_eval.size and t_eval[ie] <= t_stop:
        if t_eval[ie] == t_end_state:
            y_out[:, ie] = x_end[:y_out.shape[0]]
        else:
            dense_value(t_eval[ie], t_old, h, y_old, D, y_out[:, ie])
        ie += 1
    return ie


@JIT
def observed_step(observe, output, p, t_a, t_b, t_old, h, y_old, y_end, D,
             fractions, fresh, x, values, row, config, acc):
    """Show the piece [t_a, t_b] of the step from t_old to ``observe``:
    row j of ``values`` the outputs at ``fractions[j]`` of it (the states
    there y_old and y_end exactly at the fractions 0 and 1, the dense
    output between); row 0 is reused from the step before (its last row)
    unless ``fresh``; ``row`` is [t_b, values.ravel()]."""
    f = fractions.size
    for j in range(f):
        c = fractions[j]
        if j == 0 and c == 0.0 and not fresh:
            continue
        if c == 0.0 and t_a == t_old:
            x[:] = y_old[:x.size]
        elif c == 1.0:
            x[:] = y_end[:x.size]
        else:
            dense_value(t_a + c * (t_b - t_a), t_old, h, y_old, D, x)
        output(t_a + c * (t_b - t_a), x, p, values[j])
    row[0] = t_b
    n_out = values.shape[1]
    for j in range(f):
        for i in range(n_out):
            row[1 + j * n_out + i] = values[j, i]
    observe(t_a, row, config, acc)
    if fractions[0] == 0.0 and fractions[f - 1] == 1.0:
        values[0] = values[f - 1]
