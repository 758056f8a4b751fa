"""The numba kernel of
:class:`mrdamper.studies.runstatistics.RunStatistics`: a run's metrics
integrated over the steps its solver took, not read off its output
times, one step at a time (:func:`observe_step`).

Each step arrives as the diagram's outputs on the step's dense output at
:data:`mrdamper.engine.steps.FRACTIONS` (the five Gauss-Legendre nodes;
why five and no ends: :mod:`mrdamper.engine.steps`), and
:func:`observe_step` adds it to an accumulator. Then

- the integral of a signal, or of its square, over the step is the
  Gauss-Legendre sum (exact for polynomials of degree 9: the square of
  RK45's quartic dense output);
- the signal anywhere in the step is the quartic through its five
  samples (the signal itself where it is linear in RK45's states), whose
  largest value is located where its derivative vanishes (Newton from the
  largest of its values at the ends and the samples, in the steps whose
  bound can beat the largest value so far), and whose time below a level
  is found from its roots;
- a linear filter (ISO 2631-1's Wk) is run exactly over the same
  polynomials from rest: split into modes zeta' = p zeta + a(t), each is
  advanced over a step by the Taylor series of its exact solution in the
  step's fraction s, n b_n = p h b_(n-1) + h a_(n-1) (b_0 the state at the
  step's start, a_k the input polynomial's coefficients), which for a
  polynomial input is the solution itself, summed to rounding; the
  output, sum_m Re(r_m zeta_m), is then one real series, and its square
  is integrated like any other signal's.

The step kernel is numba code: on the compiled backend the compiled
integrator calls it after every step
(:func:`mrdamper.engine.integrator.solve_segment`), on the Python backend
:func:`observe_steps` calls it over each batch of steps. Since the
solver's steps do not depend on the output times, nor do the metrics:
they agree at any ``samples_per_second`` to rounding.

numba's disk cache of these kernels is keyed by every module of the
engine and the studies (:mod:`mrdamper.engine.kernelcache`), so editing
a helper they compile in recompiles them; the Python side that builds
their arguments and reads their results is
:mod:`mrdamper.studies.runstatistics`.
"""

import math

import numba
import numpy as np

from mrdamper.engine.integrator import KERNEL
from mrdamper.engine.kernelcache import compiled_alone
from mrdamper.engine.steps import FRACTIONS, GAUSS_NODES, GAUSS_WEIGHTS

_jit = numba.njit(cache=True, error_model="numpy")

_F = len(FRACTIONS)
#: Coefficients (in s^0 .. s^4) of the polynomial through the samples of a
#: step at :data:`FRACTIONS`: ``_MONOMIAL @ values``.
_MONOMIAL = np.ascontiguousarray(
    np.linalg.inv(np.vander(FRACTIONS, increasing=True)))
#: Where the step's polynomial is looked at for its extremes and its time
#: below a level: the step's ends (the polynomial's value there) and the
#: samples.
_BREAKS = np.concatenate([[0.0], FRACTIONS, [1.0]])
_B = _BREAKS.size
#: sum k (k - 1) |c_k| bounds |p''| on [0, 1]; between two breaks g apart
#: a function with |p''| <= C exceeds the larger of them by at most
#: C g^2 / 8.
_CURVATURE = np.arange(_F) * (np.arange(_F) - 1.0)
_GAP2_8 = float(np.max(np.diff(_BREAKS))) ** 2 / 8.0

_NODES = np.ascontiguousarray(GAUSS_NODES)
_WEIGHTS = np.ascontiguousarray(GAUSS_WEIGHTS)
#: The Gauss nodes and the step's end, where a filter's output is had.
_FILTER_POINTS = np.concatenate([GAUSS_NODES, [1.0]])
_P = _FILTER_POINTS.size
#: A filter's mode is advanced over pieces of a step no longer than this
#: (in |p h|), where its Taylor series loses no accuracy.
_PIECE_Z = 4.0
_SERIES_TERMS = 96
#: 1 / n (a multiplication is cheaper than a complex division).
_INVERSE = 1.0 / np.maximum(np.arange(_SERIES_TERMS), 1)

# -- the accumulator's layout -------------------------------------------------
# config: [window_start, n_signals, weighted signal, below signal, below
#          level, n_modes, columns..., (pole re, im, residue re, im,
#          factor) per mode]   (a signal: its index among the columns)
# acc:    [start, end, steps, weighted square, time below, pad x3,
#          per signal (window, run) x (integral, square, max, t_max, min,
#          t_min), per mode (state re, im), then the kernel's room: per
#          signal its step's coefficients (_F) and values at _BREAKS (_B),
#          the filter's points and output (_P each), its output's series
#          and a mode's (re, im) (_SERIES_TERMS each)]
_HEAD = 6
#: Slots of acc's head, of a signal's part (window or run), of a signal:
#: what :class:`mrdamper.studies.runstatistics.RunStatistics` reads.
ACC_HEAD = 8
ACC_PART = 6
ACC_SIGNAL = 2 * ACC_PART


def acc_room(n_signals):
    """The kernel's room at the end of ``acc``, for ``n_signals``."""
    return n_signals * (_F + _B) + 2 * _P + 3 * _SERIES_TERMS


@_jit
def _coefficients(values, column, out):
    """The coefficients of the polynomial through column ``column`` of
    ``values`` (one row per fraction) into ``out``."""
    for k in range(_F):
        total = 0.0
        for j in range(_F):
            total += _MONOMIAL[k, j] * values[j, column]
        out[k] = total


@_jit
def _poly(c, s):
    total = 0.0
    for k in range(c.size - 1, -1, -1):
        total = total * s + c[k]
    return total


@_jit
def _poly_slope(c, s):
    total = 0.0
    for k in range(c.size - 1, 0, -1):
        total = total * s + k * c[k]
    return total


@_jit
def _poly_curve(c, s):
    total = 0.0
    for k in range(c.size - 1, 1, -1):
        total = total * s + k * (k - 1) * c[k]
    return total


@_jit
def _at_breaks(c, values, column, out):
    """The step's polynomial (coefficients c, through column ``column``
    of ``values``) at :data:`_BREAKS`: its samples, and its value at the
    ends."""
    out[0] = c[0]
    for j in range(_F):
        out[1 + j] = values[j, column]
    end = 0.0
    for k in range(_F):
        end += c[k]
    out[_B - 1] = end


@_jit
def _overshoot(c):
    total = 0.0
    for k in range(2, c.size):
        total += _CURVATURE[k] * abs(c[k])
    return total * _GAP2_8


@_jit
def _peak_near(c, lo, hi, s):
    """Newton on p' = 0 from s, kept in [lo, hi]: (value, s) of the best
    point met."""
    best_s, best = s, _poly(c, s)
    for _ in range(40):
        slope, curve = _poly_slope(c, s), _poly_curve(c, s)
        if curve >= 0.0:                 # not a maximum's neighbourhood:
            step = (hi - lo) * 0.25 * (1.0 if slope > 0 else -1.0)
        else:
            step = -slope / curve
        new = min(max(s + step, lo), hi)
        value = _poly(c, new)
        if value > best:
            best, best_s = value, new
        if abs(new - s) <= 1e-15:
            break
        s = new
    return best, best_s


@_jit
def _polynomial_max(c, at, sign):
    """The largest value of p (coefficients c) on [0, 1] and where (s),
    ``at`` sign * p's values at :data:`_BREAKS`: from each break whose
    value is the largest of its neighbours, Newton on p'."""
    best, best_s = -np.inf, 0.0
    for j in range(_B):
        v = sign * at[j]
        if v > best:
            best, best_s = v, _BREAKS[j]
    for j in range(_B):
        v = sign * at[j]
        left = sign * at[j - 1] if j > 0 else -np.inf
        right = sign * at[j + 1] if j < _B - 1 else -np.inf
        if v >= left and v >= right:
            lo = _BREAKS[j - 1] if j > 0 else 0.0
            hi = _BREAKS[j + 1] if j < _B - 1 else 1.0
            value, s = _peak_near(c, lo, hi, _BREAKS[j])
            if value > best:
                best, best_s = value, s
    return best, best_s


@_jit
def _extreme(t_a, h, at, sign, acc, where, c):
    """acc[where], acc[where + 1]: the largest sign * signal and its
    time, if the step's polynomial ``c`` (``at`` its values at
    :data:`_BREAKS`) beats it."""
    value, s = _polynomial_max(c * sign, at, sign)
    if value > acc[where]:
        acc[where], acc[where + 1] = value, t_a + s * h


@_jit
def _part(t_a, h, values, column, acc, base, parts, c, at):
    """The step's integral, square and extremes of one signal, added to
    the ``parts`` parts (window, run) from ``base`` on (``c`` and ``at``
    the step's polynomial's coefficients and values at
    :data:`_BREAKS`)."""
    integral, square = 0.0, 0.0
    for j in range(_F):
        v = values[j, column]
        integral += _WEIGHTS[j] * v
        square += _WEIGHTS[j] * v * v
    high, low = -np.inf, np.inf
    for j in range(_B):
        high = max(high, at[j])
        low = min(low, at[j])
    margin = _overshoot(c)
    for part in range(parts):
        where = base + part * ACC_PART
        acc[where] += h * integral
        acc[where + 1] += h * square
        # (checked here: a call costs more than the check)
        if high + margin > acc[where + 2]:
            _extreme(t_a, h, at, 1.0, acc, where + 2, c)
        if margin - low > acc[where + 4]:
            _extreme(t_a, h, at, -1.0, acc, where + 4, c)


@_jit
def _resampled(c, s0, n_columns, column):
    """Samples at FRACTIONS of [s0, 1] of the polynomial c, in one column
    of an array shaped as a step's values."""
    out = np.zeros((_F, n_columns))
    for j in range(_F):
        out[j, column] = _poly(c, s0 + (1.0 - s0) * FRACTIONS[j])
    return out


@_jit
def _below(h, c, at, level):
    """The time the step's polynomial (coefficients c, values ``at`` at
    :data:`_BREAKS`) spends below ``level``."""
    low, high = np.inf, -np.inf
    for j in range(_B):
        low = min(low, at[j])
        high = max(high, at[j])
    margin = _overshoot(c)
    if high + margin < level:
        return h
    if low - margin >= level:
        return 0.0
    total = 0.0
    for j in range(_B - 1):
        a, b = _BREAKS[j], _BREAKS[j + 1]
        fa, fb = at[j] - level, at[j + 1] - level
        if fa < 0.0 and fb < 0.0:
            total += b - a
        elif (fa < 0.0) != (fb < 0.0):
            lo, hi, flo = a, b, fa         # bisection on the sign change
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                fm = _poly(c, mid) - level
                if (fm < 0.0) == (flo < 0.0):
                    lo, flo = mid, fm
                else:
                    hi = mid
                if hi - lo <= 1e-16:
                    break
            root = 0.5 * (lo + hi)
            total += (root - a) if fa < 0.0 else (b - root)
    return h * total


@_jit
def _series(zeta0, z, h, ca, b_re, b_im):
    """A mode zeta' = p zeta + a over a step or a piece of one (z = p h,
    |z| <= :data:`_PIECE_Z`, a the polynomial with coefficients ca in its
    fraction s) from zeta0: the Taylor series of zeta in s, n b_n = z
    b_(n-1) + h a_(n-1), into ``b_re``, ``b_im`` until a term is below
    1e-18 of |b_0| + |b_1|; returns how many terms."""
    n_in = ca.size
    b = zeta0
    b_re[0], b_im[0] = b.real, b.imag
    floor = 0.0
    for n in range(1, _SERIES_TERMS):
        forcing = h * ca[n - 1] if n - 1 < n_in else 0.0
        previous = b
        b = (z * b + forcing) * _INVERSE[n]
        b_re[n], b_im[n] = b.real, b.imag
        if n == 1:                      # the terms' scale, |b_0| + |b_1|
            floor = 1e-18 * (abs(previous) + abs(b)) + 1e-300
            floor *= floor
        if n > n_in and b.real * b.real + b.imag * b.imag <= floor:
            return n + 1
    return _SERIES_TERMS


@_jit
def _mode_at(zeta0, z, h, ca, points, out):
    """A mode zeta' = p zeta + a over a step (z = p h, a the polynomial
    with coefficients ca in the step's fraction s) from zeta0, by
    :func:`_series` over pieces with |z| <= :data:`_PIECE_Z` each: zeta
    at each of ``points`` (increasing fractions in (0, 1]) into ``out``;
    returns zeta at s = 1."""
    pieces = max(1, int(math.ceil(abs(z) / _PIECE_Z)))
    width = 1.0 / pieces
    b_re, b_im = np.empty(_SERIES_TERMS), np.empty(_SERIES_TERMS)
    local = np.empty(ca.size)
    k = 0
    start = zeta0
    for piece in range(pieces):
        s_a = piece * width
        # the input in the piece's own fraction u: a(s_a + width u)
        for m in range(ca.size):
            local[m] = 0.0
        for m in range(ca.size - 1, -1, -1):      # Horner's Taylor shift
            for q in range(ca.size - 1, 0, -1):
                local[q] = local[q] * s_a + local[q - 1]
            local[0] = local[0] * s_a + ca[m]
        scale = 1.0
        for m in range(ca.size):
            local[m] *= scale
            scale *= width
        terms = _series(start, z * width, h * width, local, b_re, b_im)
        s_b = 1.0 if piece == pieces - 1 else (piece + 1) * width
        while k < points.size and points[k] <= s_b:
            u = (points[k] - s_a) / width
            value = 0.0 + 0.0j
            for n in range(terms - 1, -1, -1):
                value = value * u + (b_re[n] + 1j * b_im[n])
            out[k] = value
            k += 1
        start = 0.0 + 0.0j
        for n in range(terms - 1, -1, -1):
            start = start + (b_re[n] + 1j * b_im[n])
    return start


@_jit
def _weighted(t_a, h, ca, config, acc, offset, points, y, combined, b_re,
              b_im):
    """Advance the filter's modes over the step (``ca`` the coefficients
    of its input's polynomial); the integral of its output's square over
    the step's part in the window. The output is sum_m factor_m Re(r_m
    zeta_m): over a step short beside a mode (|p h| <= :data:`_PIECE_Z`,
    nearly always) the mode's series goes into the output's own real
    series (``combined``, :data:`_SERIES_TERMS`), evaluated once at the
    points; a longer step's mode is evaluated piece by piece
    (:func:`_mode_at`). ``points`` and ``y`` (:data:`_P` each), ``b_re``
    and ``b_im`` (:data:`_SERIES_TERMS` each) are room."""
    n_modes = int(config[5])
    window = config[0]
    s0 = 0.0
    if t_a < window:
        s0 = (window - t_a) / h
    if s0 > 0.0:
        for j in range(_NODES.size):
            points[j] = s0 + (1.0 - s0) * _NODES[j]
        points[_NODES.size] = 1.0
    else:
        points[:] = _FILTER_POINTS
    modes = offset + int(config[1])
    y[:] = 0.0
    used = 0
    gap = t_a - acc[1]
    for m in range(n_modes):
        at = modes + 5 * m
        p = config[at] + 1j * config[at + 1]
        factor = config[at + 4]
        r_re, r_im = factor * config[at + 2], factor * config[at + 3]
        s = ACC_HEAD + int(config[1]) * ACC_SIGNAL + 2 * m
        zeta = acc[s] + 1j * acc[s + 1]
        if gap > 0.0:                         # free decay between steps
            zeta *= np.exp(p * gap)
        z = p * h
        if abs(z) <= _PIECE_Z:
            terms = _series(zeta, z, h, ca, b_re, b_im)
            while used < terms:
                combined[used] = 0.0
                used += 1
            end_re, end_im = 0.0, 0.0
            for n in range(terms):
                combined[n] += r_re * b_re[n] - r_im * b_im[n]
                end_re += b_re[n]
                end_im += b_im[n]
            end = end_re + 1j * end_im
        else:
            states = np.empty(_P, dtype=np.complex128)
            end = _mode_at(zeta, z, h, ca, points, states)
            for j in range(_P):
                y[j] += r_re * states[j].real - r_im * states[j].imag
        acc[s], acc[s + 1] = end.real, end.imag
    if s0 >= 1.0:
        return 0.0
    square = 0.0
    for j in range(_NODES.size):
        u = points[j]
        value = 0.0
        for n in range(used - 1, -1, -1):
            value = value * u + combined[n]
        value += y[j]
        square += _WEIGHTS[j] * value * value
    return (1.0 - s0) * h * square


@numba.njit(cache=True, error_model="numpy")
def observe_step(t_a, row, config, acc):
    """Add the step [t_a, row[0]] to ``acc`` (:class:`RunStatistics`'
    layout), ``row[1:]`` the outputs at :data:`FRACTIONS` of it, one
    fraction after another (the integrator's observer,
    :func:`mrdamper.engine.integrator.solve_segment`)."""
    t_b = row[0]
    values = row[1:].reshape((_F, (row.size - 1) // _F))
    h = t_b - t_a
    if not h > 0.0:
        return
    if acc[2] == 0.0:
        acc[0] = t_a
    window, n_signals = config[0], int(config[1])
    room = ACC_HEAD + n_signals * ACC_SIGNAL + 2 * int(config[5])
    breaks = room + n_signals * _F
    for k in range(n_signals):
        column = int(config[_HEAD + k])
        c = acc[room + k * _F:room + (k + 1) * _F]
        at = acc[breaks + k * _B:breaks + (k + 1) * _B]
        _coefficients(values, column, c)
        _at_breaks(c, values, column, at)
        base = ACC_HEAD + k * ACC_SIGNAL
        if t_a >= window:                   # the window and the run
            _part(t_a, h, values, column, acc, base, 2, c, at)
            continue
        _part(t_a, h, values, column, acc, base + ACC_PART, 1, c, at)  # run
        if t_b > window:                    # the step the window starts in
            inside = _resampled(c, (window - t_a) / h, values.shape[1],
                                column)
            c_in, at_in = np.empty(_F), np.empty(_B)
            _coefficients(inside, column, c_in)
            _at_breaks(c_in, inside, column, at_in)
            _part(window, t_b - window, inside, column, acc, base, 1, c_in,
                  at_in)
    filter_room = breaks + n_signals * _B
    series = filter_room + 2 * _P
    if config[2] >= 0:
        k = int(config[2])
        acc[3] += _weighted(t_a, h, acc[room + k * _F:room + (k + 1) * _F],
                            config, acc, _HEAD,
                            acc[filter_room:filter_room + _P],
                            acc[filter_room + _P:filter_room + 2 * _P],
                            acc[series:series + _SERIES_TERMS],
                            acc[series + _SERIES_TERMS:
                                series + 2 * _SERIES_TERMS],
                            acc[series + 2 * _SERIES_TERMS:
                                series + 3 * _SERIES_TERMS])
    if config[3] >= 0:
        k = int(config[3])
        acc[4] += _below(h, acc[room + k * _F:room + (k + 1) * _F],
                         acc[breaks + k * _B:breaks + (k + 1) * _B],
                         config[4])
    acc[1] = t_b
    acc[2] += 1.0


# compiled now, once however many processes import this at once
observe_step = compiled_alone(observe_step, KERNEL)


@_jit
def observe_steps(start, stop, values, config, acc):
    """:func:`observe_step` over consecutive steps, ``values`` of shape
    (steps, len(FRACTIONS), outputs)."""
    row = np.empty(1 + values.shape[1] * values.shape[2])
    for k in range(start.size):
        row[0] = stop[k]
        row[1:] = values[k].ravel()
        observe_step(start[k], row, config, acc)
