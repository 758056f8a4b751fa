"""One step of each family of the compiled integrator's methods, and what
a step needs: :func:`explicit_attempt`, one explicit Runge-Kutta trial
step over any explicit tableau, with its step-size rule
(:func:`explicit_control`) and dense output (:func:`explicit_dense`)
apart; :func:`rosenbrock_attempt`, one Rosenbrock trial step over any
stiffly accurate Rosenbrock tableau, with Rodas's step-size rule
(:func:`rodas_control`), its dense output, the Jacobian and the LU
solve; the error norm and the first step's size. The tableaus are
:mod:`mrdamper.engine.tableaus`; the loop that steps them is
:mod:`mrdamper.engine.integrator`.

Compiled into :func:`mrdamper.engine.integrator.solve_segment` by numba; its
disk
cache is keyed by every module of the engine
(:mod:`mrdamper.engine.kernelcache`), so an edit here recompiles it.
"""

import numba
import numpy as np

import mrdamper.engine.kernelcache  # noqa: F401  (keys numba's cache)
from mrdamper.engine.tableaus import (EPS, MAX_FACTOR, MIN_FACTOR,
                                      RO_FAC_MAX, RO_FAC_MIN, SAFETY)

#: Helpers compiled into the integrator; numpy's error model (no checks
#: for a division by zero: inf and NaN are tested for where they matter).
JIT = numba.njit(cache=True, error_model="numpy")


@JIT
def is_finite(v):
    """True when every entry of ``v`` is finite."""
    return head_finite(v, v.size)


@JIT
def head_finite(v, n):
    """True when the first ``n`` entries of ``v`` are finite."""
    for i in range(n):
        if not np.isfinite(v[i]):
            return False
    return True


@JIT
def weighted_sum(K, table, r, s, i):
    """sum_{j < s} table[r, j] K[j, i]: stage j's weight in row r of a
    tableau, component i (the table indexed whole: a row sliced per call
    costs three times as much)."""
    acc = 0.0
    for j in range(s):
        acc += table[r, j] * K[j, i]
    return acc


@JIT
def rms_norm(v, scale, n):
    """SciPy's ``norm(v / scale)`` over the first ``n`` entries: their RMS
    of v / scale (0 if none)."""
    s = 0.0
    for i in range(n):
        s += (v[i] / scale[i]) ** 2
    return np.sqrt(s / n) if n else 0.0


@JIT
def error_norm(err, y, y_new, rtol, atol, scale, n):
    """RMS of err / (atol + rtol max(|y|, |y_new|)) over the first ``n``
    entries; inf if not finite."""
    for i in range(n):
        scale[i] = atol + rtol * max(abs(y[i]), abs(y_new[i]))
    e = rms_norm(err, scale, n)
    return e if np.isfinite(e) else np.inf


@JIT
def initial_step(rhs, p, t0, y0, f0, t_end, max_step, order, rtol, atol,
                  scale, y1, f1, nc, ns):
    """SciPy's ``select_initial_step`` (Hairer, Norsett & Wanner II.4) on
    the first ``nc`` entries (the controlled states), the first ``ns``
    moved for the rhs call; one rhs call."""
    interval = t_end - t0
    for i in range(nc):
        scale[i] = atol + abs(y0[i]) * rtol
    d0, d1 = rms_norm(y0, scale, nc), rms_norm(f0, scale, nc)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(ns):
        y1[i] = y0[i] + h0 * f0[i]
    rhs(t0 + h0, y1, p, f1)
    for i in range(nc):
        f1[i] -= f0[i]
    d2 = rms_norm(f1, scale, nc) / h0
    if not np.isfinite(d2):
        h1 = h0
    elif d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1))
    return min(100 * h0, h1, interval, max_step)


@numba.njit(cache=True, error_model="numpy", inline="always")
def explicit_attempt(rhs, p, t, y, h, K, y_new, tmp, scale, rtol, atol, nc,
                     ns, ni, C, A, B, E, stages):
    """One explicit Runge-Kutta trial step from (t, y) over the tableau
    (``C``, ``A``, ``B``, ``E``, ``stages``: :mod:`mrdamper.engine.
    tableaus`), K[0] = f(t, y) on entry: fills K[1:stages + 1]
    (K[stages] = f(t + h, y_new), the first stage of the next step) and
    y_new, as SciPy's ``rk_step``. Returns (error norm, time of a
    non-finite rhs value or NaN); ``stages`` rhs calls.

    The state's layout (:func:`mrdamper.engine.integrator.solve_segment`):
    the first ``nc`` entries are controlled (the error norm and the
    finiteness test), the first ``ns`` are read by the rhs (their stage
    values are formed), the first ``ni`` are integrated; the rest are
    never written (the rhs's values there are signals, not rates). With
    nc = ns = ni = y.size the step is the plain one."""
    for s in range(1, stages):
        for i in range(ns):
            tmp[i] = y[i] + weighted_sum(K, A, s, s, i) * h
        rhs(t + C[s] * h, tmp, p, K[s])
        if not head_finite(K[s], nc):
            return np.inf, t + C[s] * h
    for i in range(ni):
        y_new[i] = y[i] + h * weighted_sum(K, B, 0, stages, i)
    rhs(t + h, y_new, p, K[stages])
    if not head_finite(K[stages], nc):
        return np.inf, t + h
    for i in range(nc):
        tmp[i] = weighted_sum(K, E, 0, stages + 1, i) * h
    return error_norm(tmp, y, y_new, rtol, atol, scale, nc), np.nan


@JIT
def explicit_control(err, h, rejected, exponent):
    """SciPy's step-size rule of its explicit Runge-Kutta methods,
    ``exponent`` = -1 / (the error estimator's order + 1): (accepted,
    next |h|)."""
    factor = MAX_FACTOR if err == 0 else SAFETY * err ** exponent
    if err < 1:
        return True, h * min(factor, 1.0 if rejected else MAX_FACTOR)
    return False, h * max(MIN_FACTOR, factor)


@JIT
def explicit_dense(K, Q, stages, h, D, ni):
    """Polynomial coefficients of the step's dense output, y(s) = y_old +
    sum_k D[:, k] s^k, from SciPy's Q = K.T @ P times h (row k of ``Q``
    the weights of s^(k+1), over the stages and the FSAL stage), for the
    first ``ni`` entries (the integrated ones); the degrees a tableau's
    output lacks are 0."""
    degree = Q.shape[0]
    for i in range(ni):
        D[i, 0] = 0.0
        for k in range(degree):
            D[i, k + 1] = h * weighted_sum(K, Q, k, stages + 1, i)
        for k in range(degree + 1, D.shape[1]):
            D[i, k] = 0.0


@JIT
def jacobian(rhs, p, t, y, f0, J, fx, tmp, ft):
    """One-sided differences df/dy into J and df/dt into fx at (t, y), f0
    = f(t, y), with rodas.f's increments sqrt(eps max(1e-5, |.|)). Each
    column is taken forward and backward and the smaller kept: right at a
    located crossing (a restart) the state sits on a switching surface,
    and the difference towards the surface's other side holds the jump
    of the switch divided by the increment, not the slope. Returns False
    when a value is not finite; 2 n + 2 rhs calls."""
    n = y.size
    for j in range(n):
        tmp[j] = y[j]
    for j in range(n):
        delta = np.sqrt(EPS * max(1e-5, abs(y[j])))
        tmp[j] = y[j] + delta
        rhs(t, tmp, p, ft)
        tmp[j] = y[j] - delta
        rhs(t, tmp, p, fx)
        tmp[j] = y[j]
        forward, backward = 0.0, 0.0
        for i in range(n):
            forward = max(forward, abs(ft[i] - f0[i]))
            backward = max(backward, abs(f0[i] - fx[i]))
        for i in range(n):
            J[i, j] = ((ft[i] - f0[i]) if forward <= backward
                       else (f0[i] - fx[i])) / delta
    delta = np.sqrt(EPS * max(1e-5, abs(t)))
    rhs(t + delta, y, p, ft)
    rhs(t - delta, y, p, tmp)
    forward, backward = 0.0, 0.0
    for i in range(n):
        forward = max(forward, abs(ft[i] - f0[i]))
        backward = max(backward, abs(f0[i] - tmp[i]))
    for i in range(n):
        fx[i] = ((ft[i] - f0[i]) if forward <= backward
                 else (f0[i] - tmp[i])) / delta
    return is_finite(fx) and is_finite(J.reshape(n * n))


@JIT
def lu_factor(M, piv):
    """In-place LU of M with partial pivoting; False if singular."""
    n = M.shape[0]
    for k in range(n):
        r = k
        for i in range(k + 1, n):
            if abs(M[i, k]) > abs(M[r, k]):
                r = i
        piv[k] = r
        if M[r, k] == 0.0:
            return False
        if r != k:
            for j in range(n):
                M[k, j], M[r, j] = M[r, j], M[k, j]
        for i in range(k + 1, n):
            M[i, k] /= M[k, k]
            for j in range(k + 1, n):
                M[i, j] -= M[i, k] * M[k, j]
    return True


@JIT
def lu_solve(M, piv, b):
    """Solve M x = b in place, M and piv from :func:`lu_factor`."""
    n = M.shape[0]
    for k in range(n):
        r = piv[k]
        if r != k:
            b[k], b[r] = b[r], b[k]
        for i in range(k + 1, n):
            b[i] -= M[i, k] * b[k]
    for k in range(n - 1, -1, -1):
        for j in range(k + 1, n):
            b[k] -= M[k, j] * b[j]
        b[k] /= M[k, k]


@JIT
def rosenbrock_attempt(rhs, p, t, y, f0, J, fx, h, E, piv, K, y_new, tmp,
                       scale, rtol, atol, gamma, T, D, A, C):
    """One Rosenbrock trial step of a stiffly accurate tableau (``gamma``,
    nodes ``T``, ``D`` the df/dt weights, ``A``, ``C``: its rows one per
    stage, the last stage's solution the embedded one, the last stage the
    error estimate; Rodas4's in :mod:`mrdamper.engine.tableaus`) from (t,
    y) with f0 = f(t, y), J and fx at (t, y): the stages into K, y_new.
    Returns (error norm, time of a non-finite rhs value or NaN); a rhs
    call per stage but the first."""
    n, stages = y.size, T.size
    fac = 1.0 / (h * gamma)
    for i in range(n):
        for j in range(n):
            E[i, j] = -J[i, j]
        E[i, i] += fac
    if not lu_factor(E, piv):
        return np.inf, np.nan
    for s in range(stages):
        if s == 0:
            for i in range(n):
                tmp[i] = f0[i]
        else:
            for i in range(n):
                y_new[i] = y[i] + weighted_sum(K, A, s, s, i)
            rhs(t + T[s] * h, y_new, p, tmp)
            if not is_finite(tmp):
                return np.inf, t + T[s] * h
        for i in range(n):
            K[s, i] = (tmp[i] + h * D[s] * fx[i]
                       + weighted_sum(K, C, s, s, i) / h)
        lu_solve(E, piv, K[s])
    last = stages - 1
    for i in range(n):
        y_new[i] += K[last, i]
    return error_norm(K[last], y, y_new, rtol, atol, scale, n), np.nan


@JIT
def rodas_control(err, h, rejected, ctrl):
    """rodas.f's step-size rule with Gustafsson's predictive controller;
    ctrl = [h, err of the last accepted step, accepted steps]:
    (accepted, next |h|)."""
    if not np.isfinite(err):
        return False, MIN_FACTOR * h
    fac = max(RO_FAC_MIN, min(RO_FAC_MAX, err ** 0.25 / SAFETY))
    if err > 1.0:
        return False, h / fac
    if ctrl[2] >= 1:
        gus = ctrl[0] / h * (err * err / ctrl[1]) ** 0.25 / SAFETY
        fac = max(fac, max(RO_FAC_MIN, min(RO_FAC_MAX, gus)))
    ctrl[0], ctrl[1], ctrl[2] = h, max(1e-2, err), ctrl[2] + 1
    h_new = h / fac
    return True, min(h_new, h) if rejected else h_new


@JIT
def rodas_dense(K, H, y, y_new, D):
    """rodas.f's dense output as polynomial coefficients in s: y(s) = y0 +
    s (y1 - y0 + d2) + s^2 (d3 - d2) - s^3 d3, d = ``H`` @ K (its rows
    over the stages but the last)."""
    stages = H.shape[1]
    for i in range(y.size):
        d2, d3 = (weighted_sum(K, H, 0, stages, i),
                  weighted_sum(K, H, 1, stages, i))
        D[i, 0], D[i, 1] = 0.0, y_new[i] - y[i] + d2
        D[i, 2], D[i, 3], D[i, 4] = d3 - d2, -d3, 0.0


@JIT
def dense_value(t, t_old, h, y_old, D, out):
    """The step's dense output at t into out (Horner in s), its first
    ``out.size`` entries."""
    s = (t - t_old) / h
    for i in range(out.size):
        out[i] = y_old[i] + s * (D[i, 1] + s * (D[i, 2] + s * (
            D[i, 3] + s * D[i, 4])))
