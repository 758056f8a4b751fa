"""A run's metrics integrated over the steps its solver took, not read
off its output times: :class:`RunStatistics`, an observer of the
integration (:func:`mrdamper.engine.simulation.chunks`' ``observer``).

Each step arrives as its dense output sampled at
:data:`mrdamper.engine.steps.FRACTIONS` (both ends and the five
Gauss-Legendre nodes). Then

- the integral of a signal, or of its square, over the step is the
  Gauss-Legendre sum (exact for polynomials of degree 9: the square of
  RK45's quartic dense output);
- the signal anywhere in the step is the polynomial through its seven
  samples (exact for a dense output of degree 6 or less), whose largest
  value is located where its derivative vanishes (:class:`Extreme`), and
  whose time below a level is found from its roots;
- a linear filter (ISO 2631-1's Wk) is run exactly over the same
  polynomials from rest (:class:`ModalFilter`), and its output's square
  integrated like any other signal's.

Since the solver's steps do not depend on the output times, nor do the
metrics: they agree at any ``samples_per_second`` to rounding.
"""

import math

import numpy as np

from blocks.weighting import wk_weighting
from mrdamper.engine.steps import (FRACTIONS, GAUSS_COLUMNS, GAUSS_NODES,
                                   GAUSS_WEIGHTS, StepSamples)


def lagrange_matrix(points, nodes=FRACTIONS):
    """L of shape (len(points), len(nodes)): ``values @ L.T`` is the
    polynomial through (nodes, values) at ``points``."""
    points = np.asarray(points, dtype=float).ravel()
    matrix = np.ones((len(points), len(nodes)))
    for j, xj in enumerate(nodes):
        for m, xm in enumerate(nodes):
            if m != j:
                matrix[:, j] *= (points - xm) / (xj - xm)
    return matrix


#: Coefficients (in s^0 .. s^6) of the polynomial through the samples of a
#: step at :data:`FRACTIONS`: ``values @ _MONOMIAL.T``.
_MONOMIAL = np.linalg.inv(np.vander(FRACTIONS, increasing=True))
_POWERS = np.arange(len(FRACTIONS))
#: The widest gap between the sampled fractions.
_GAP = float(np.max(np.diff(FRACTIONS)))


def _coefficients(values):
    return values @ _MONOMIAL.T


def _overshoot(coefficients):
    """How far each step's polynomial can rise above its largest sample
    (or fall below its smallest): |p''| <= sum k (k - 1) |c_k| on [0, 1],
    and between two samples g apart a function with |p''| <= C exceeds the
    larger of them by at most C g^2 / 8."""
    curvature = np.abs(coefficients[:, 2:]) @ (_POWERS[2:] * (_POWERS[2:] - 1))
    return curvature * _GAP ** 2 / 8.0


def _polynomial_max(coefficients, values):
    """The largest value of the polynomial on [0, 1] and where (s): at an
    end or where its derivative vanishes."""
    derivative = coefficients[1:] * _POWERS[1:]
    candidates = [0.0, 1.0]
    if np.any(derivative != 0.0):
        top = np.max(np.nonzero(derivative)[0])
        roots = np.roots(derivative[:top + 1][::-1]) if top > 0 else []
        for root in roots:
            if abs(root.imag) <= 1e-9 and 0.0 < root.real < 1.0:
                candidates.append(float(root.real))
    s = np.array(candidates)
    found = np.polyval(coefficients[::-1], s)
    found[0], found[1] = values[0], values[-1]   # the samples themselves
    best = int(np.argmax(found))
    return float(found[best]), float(s[best])


class Extreme:
    """The largest value of a signal over the steps it is shown, located
    on each step's polynomial through its samples (:data:`FRACTIONS`):
    only the steps whose bound (largest sample plus :func:`_overshoot`) is
    above the best value found are searched, from the highest bound down.
    """

    def __init__(self):
        self.value, self.time = -math.inf, math.nan

    def update(self, start, stop, values):
        if not len(values):
            return
        largest = values.max(axis=1)
        first = int(np.argmax(largest))
        if largest[first] > self.value:
            column = int(np.argmax(values[first]))
            self.value = float(largest[first])
            self.time = float(start[first] + FRACTIONS[column]
                              * (stop[first] - start[first]))
        coefficients = _coefficients(values)
        bound = largest + _overshoot(coefficients)
        for k in np.argsort(-bound):
            if bound[k] <= self.value:
                break
            value, s = _polynomial_max(coefficients[k], values[k])
            if value > self.value:
                self.value = value
                self.time = float(start[k] + s * (stop[k] - start[k]))


def _time_below(start, stop, values, level):
    """The time (s) each step's polynomial spends below ``level``, summed."""
    h = stop - start
    coefficients = _coefficients(values)
    margin = _overshoot(coefficients)
    below = values.max(axis=1) + margin < level
    total = float(np.sum(h[below]))
    mixed = np.flatnonzero(~below & (values.min(axis=1) - margin < level))
    for k in mixed:
        c = coefficients[k].copy()
        c[0] -= level
        top = np.max(np.nonzero(c)[0]) if np.any(c != 0) else 0
        roots = np.roots(c[:top + 1][::-1]) if top > 0 else []
        cuts = np.sort([0.0, 1.0] + [float(r.real) for r in roots
                                     if abs(r.imag) <= 1e-9
                                     and 0.0 < r.real < 1.0])
        middles = (cuts[:-1] + cuts[1:]) / 2
        inside = np.polyval(c[::-1], middles) < 0
        total += float(h[k] * np.sum(np.diff(cuts)[inside]))
    return total


def split_steps(samples, at):
    """``samples`` with the step that holds time ``at`` inside it cut in
    two there, each part resampled at :data:`FRACTIONS` from the step's
    polynomial, so that every step is either before ``at`` or after it."""
    start, stop = samples.start, samples.stop
    inside = np.flatnonzero((start < at) & (at < stop))
    if not len(inside):
        return samples
    k = int(inside[0])
    s0 = (at - start[k]) / (stop[k] - start[k])
    before = lagrange_matrix(s0 * FRACTIONS)
    after = lagrange_matrix(s0 + (1.0 - s0) * FRACTIONS)

    def cut(array, first, second):
        return np.concatenate([array[:k], [first, second], array[k + 1:]])
    values = {name: np.concatenate([v[:k], v[k:k + 1] @ before.T,
                                    v[k:k + 1] @ after.T, v[k + 1:]])
              for name, v in samples.values.items()}
    return StepSamples(cut(start, start[k], at), cut(stop, at, stop[k]),
                       values)


def _gauss(n):
    """The n-point Gauss-Legendre nodes and weights on [0, 1]."""
    nodes, weights = np.polynomial.legendre.leggauss(n)
    return (nodes + 1.0) / 2.0, weights / 2.0


#: The pieces of a step between consecutive sampled fractions, over which
#: :class:`ModalFilter` advances its states; their lengths are symmetric,
#: so only three differ (the exponentials are computed for those).
_PIECE_START, _PIECE_LENGTH = FRACTIONS[:-1], np.diff(FRACTIONS)
_LENGTHS, _LENGTH_OF_PIECE = np.unique(np.round(_PIECE_LENGTH, 12),
                                       return_inverse=True)
_LENGTHS = np.array([_PIECE_LENGTH[_LENGTH_OF_PIECE == j][0]
                     for j in range(len(_LENGTHS))])


def _piece_rule(n):
    """An n-point Gauss-Legendre rule on each piece: its nodes u, weights
    and the matrix giving the input there from the step's samples."""
    u, w = _gauss(n)
    points = _PIECE_START[:, None] + _PIECE_LENGTH[:, None] * u[None, :]
    return u, w, lagrange_matrix(points)


#: Gauss-Legendre rules of 4 and 8 points on each piece. Over a piece of
#: length d h, the integrand is e^(p d h (1 - u)) times the input (a
#: polynomial of degree 6): the 4-point rule is exact for the polynomial
#: and within 6e-10 |z|^8 for the exponential, z = p d h; it serves where
#: |z| <= :data:`_SHORT_PIECE` (2e-12 of the piece's forcing; the ride's
#: steps of a few tenths of a millisecond give |z| about 0.03 at the Wk
#: filter's fastest pole, 628 rad/s), the 8-point rule (2e-23 |z|^16)
#: elsewhere.
_RULES = {4: _piece_rule(4), 8: _piece_rule(8)}
_SHORT_PIECE = 0.5
#: A run of steps integrated together spans at most this (s); see
#: :meth:`ModalFilter._starts`.
_GROUP_S = 0.5


class ModalFilter:
    """A strictly proper linear filter run exactly over a run's steps, from
    rest, its input the polynomial through each step's samples.

    The transfer function is split into partial fractions, W(s) = sum_i
    r_i / (s - p_i) (distinct poles), so the output is y = sum_i r_i
    zeta_i with zeta_i' = p_i zeta_i + a(t), one complex state per pole
    (a conjugate pair taken once, doubled). Over a step [t, t + h], with a
    the polynomial through the step's samples, each state is advanced
    piece by piece between the sampled fractions c_j < c_(j+1) (d their
    distance):

        zeta(c_(j+1)) = e^(p d h) zeta(c_j)
                        + d h integral_0^1 e^(p d h (1 - u)) a(c_j + d u) du,

    the integral by a Gauss-Legendre rule (:data:`_RULES`). So y is had at
    the step's Gauss nodes, and the integral of y^2 over the step is the
    same Gauss-Legendre sum as any other signal's.
    """

    def __init__(self, tf):
        num = np.asarray(tf.num[0][0], dtype=float)
        den = np.asarray(tf.den[0][0], dtype=float)
        if len(num) >= len(den):
            raise ValueError("the filter must be strictly proper")
        poles = np.roots(den)
        if len(np.unique(np.round(poles, 9))) < len(poles):
            raise ValueError("the filter's poles must be distinct")
        residues = np.polyval(num, poles) / np.polyval(np.polyder(den), poles)
        keep = poles.imag >= 0
        self.poles = poles[keep]
        self.residues = residues[keep]
        self.factor = np.where(self.poles.imag > 0, 2.0, 1.0)
        self.state = np.zeros(len(self.poles), dtype=complex)
        self.time = 0.0

    def update(self, start, stop, values):
        """Advance over the steps; the output at each step's Gauss nodes,
        shape (K, 5)."""
        h = stop - start
        k, pieces = len(h), len(_PIECE_LENGTH)
        longest = float(np.max(h)) * float(np.max(_PIECE_LENGTH)) * float(
            np.max(np.abs(self.poles)))
        u, w, inputs = _RULES[4 if longest <= _SHORT_PIECE else 8]
        a = (values @ inputs.T).reshape(k, pieces, len(u))
        length = h[:, None] * _PIECE_LENGTH[None, :]          # (K, pieces)
        distinct = h[:, None] * _LENGTHS[None, :]
        output = np.zeros((k, len(GAUSS_NODES)))
        for i, p in enumerate(self.poles):
            kernel = np.exp(p * distinct[:, :, None] * (1.0 - u))
            forced = length * ((kernel[:, _LENGTH_OF_PIECE] * a) @ w)
            # from each step's start to each fraction: the decay and the
            # forced response
            decay = np.exp(p * distinct)[:, _LENGTH_OF_PIECE]
            relative = np.empty((k, pieces), dtype=complex)
            reach = np.empty((k, pieces), dtype=complex)
            previous = np.zeros(k, dtype=complex)
            factor = np.ones(k, dtype=complex)
            for j in range(pieces):
                previous = decay[:, j] * previous + forced[:, j]
                factor = factor * decay[:, j]
                relative[:, j], reach[:, j] = previous, factor
            at_start = self._starts(i, p, start, stop, relative[:, -1])
            states = reach[:, :-1] * at_start[:, None] + relative[:, :-1]
            output += self.factor[i] * (self.residues[i] * states).real
        self.time = float(stop[-1])
        return output

    def _starts(self, i, p, start, stop, forced_end):
        """Mode i's state at each step's start, advancing ``self.state``
        to the last step's end.

        In a run of steps from t_g, Z_k = zeta(t_k) e^(-p (t_k - t_g))
        gains forced_end_k e^(-p (stop_k - t_g)) per step (a gap between
        steps is free decay), so Z is a cumulative sum; runs of steps span
        at most :data:`_GROUP_S`, where e^(-p t) stays far from overflow
        (e^222 at the Wk filter's fastest pole)."""
        result = np.empty(len(start), dtype=complex)
        zeta, now, j = self.state[i], self.time, 0
        while j < len(start):
            end = max(j + 1, int(np.searchsorted(stop, start[j] + _GROUP_S,
                                                 side="right")))
            origin = start[j]
            first = zeta * np.exp(p * (origin - now))
            if end == j + 1:
                result[j] = first
                zeta = np.exp(p * (stop[j] - origin)) * first + forced_end[j]
            else:
                terms = forced_end[j:end] * np.exp(-p * (stop[j:end] - origin))
                sums = np.cumsum(terms)
                result[j] = first
                result[j + 1:end] = (np.exp(p * (start[j + 1:end] - origin))
                                     * (first + sums[:-1]))
                zeta = np.exp(p * (stop[end - 1] - origin)) * (first + sums[-1])
            now, j = stop[end - 1], end
        self.state[i] = zeta
        return result


class RunStatistics:
    """What a run's metrics are made of, gathered from its steps as the
    solver takes them (an observer for
    :func:`mrdamper.engine.simulation.chunks`).

    For each of ``signals``: the integrals of it and of its square over the
    window [``window_start``, end] and over the whole run (Gauss-Legendre
    on each step's dense output), and its largest and smallest values over
    both, located inside their steps (:class:`Extreme`); for ``weighted``,
    the same integral of its Wk-weighted square (ISO 2631-1,
    :func:`blocks.weighting.wk_weighting` run by :class:`ModalFilter` from
    rest at t = 0); for ``below`` = (signal, level), the time the signal
    spends below the level. ``begin`` records the backend and solver that
    integrated the run.
    """

    def __init__(self, signals, window_start=0.0, weighted=None, below=None):
        self.signals = tuple(dict.fromkeys(
            [*signals, *([weighted] if weighted else []),
             *([below[0]] if below else [])]))
        self.window_start = float(window_start)
        self.weighted, self.below = weighted, below
        # a window from the run's start (t = 0) is the whole run
        self._whole = self.window_start <= 0.0
        self.filter = ModalFilter(wk_weighting()) if weighted else None
        zero = {s: 0.0 for s in self.signals}
        self._integral = {"window": dict(zero), "run": dict(zero)}
        self._square = {"window": dict(zero), "run": dict(zero)}
        self._weighted_square = 0.0
        self._time_below = 0.0
        self._highest = {(s, w): Extreme() for s in self.signals
                         for w in ("window", "run")}
        self._lowest = {(s, w): Extreme() for s in self.signals
                        for w in ("window", "run")}
        self.start = self.end = None
        self.backend = self.solver = None
        self.steps_seen = 0
        self._buffer, self._buffered = [], 0

    #: Steps gathered before they are integrated together (the compiled
    #: backend hands over a solve's steps, often only some hundreds,
    #: between two located crossings).
    BUFFER_STEPS = 8192

    def begin(self, backend, solver):
        self.backend, self.solver = backend, solver

    def steps(self, samples):
        """Take the next steps of the run (:class:`StepSamples`)."""
        if not len(samples):
            return
        self._buffer.append(samples)
        self._buffered += len(samples)
        self.steps_seen += len(samples)
        if self._buffered >= self.BUFFER_STEPS:
            self._flush()

    def _flush(self):
        if not self._buffer:
            return
        parts, self._buffer, self._buffered = self._buffer, [], 0
        if len(parts) == 1:
            samples = parts[0]
        else:
            samples = StepSamples(
                np.concatenate([p.start for p in parts]),
                np.concatenate([p.stop for p in parts]),
                {name: np.concatenate([p.values[name] for p in parts])
                 for name in self.signals})
        self._integrate(samples)

    def _integrate(self, samples):
        samples = split_steps(samples, self.window_start)
        start, stop = samples.start, samples.stop
        h = stop - start
        if self.start is None:
            self.start = float(start[0])
        self.end = float(stop[-1])
        window = start >= self.window_start
        parts = {"run": np.ones(len(h), dtype=bool)}
        if not self._whole:
            parts["window"] = window
        for name in self.signals:
            values = samples.values[name]
            gauss = values[:, GAUSS_COLUMNS]
            integral = h * (gauss @ GAUSS_WEIGHTS)
            square = h * ((gauss * gauss) @ GAUSS_WEIGHTS)
            for part, keep in parts.items():
                if not np.any(keep):
                    continue
                self._integral[part][name] += float(np.sum(integral[keep]))
                self._square[part][name] += float(np.sum(square[keep]))
                self._highest[name, part].update(start[keep], stop[keep],
                                                 values[keep])
                self._lowest[name, part].update(start[keep], stop[keep],
                                                -values[keep])
        if self.filter is not None:
            weighted = self.filter.update(start, stop,
                                          samples.values[self.weighted])
            square = h * ((weighted * weighted) @ GAUSS_WEIGHTS)
            self._weighted_square += float(np.sum(square[window]))
        if self.below is not None:
            name, level = self.below
            self._time_below += _time_below(start, stop,
                                            samples.values[name], level)

    # -- results --------------------------------------------------------------

    def _part(self, part):
        if part not in ("window", "run"):
            raise ValueError(f"part must be 'window' or 'run', got {part!r}")
        return "run" if self._whole else part

    def _length(self, part):
        self._flush()
        if self.end is None:
            raise ValueError("no step of the run was observed")
        first = self.window_start if part == "window" else self.start
        length = self.end - first
        if not length > 0:
            raise ValueError(f"the window from {self.window_start:g} s holds "
                             f"none of the run (to {self.end:g} s)")
        return length

    def mean(self, name, part="window"):
        """The time average of ``name`` over the window or the run."""
        length = self._length(part)
        return self._integral[self._part(part)][name] / length

    def rms(self, name, part="window"):
        """sqrt(integral of name^2 dt / duration) over the window or the
        run."""
        length = self._length(part)
        return math.sqrt(self._square[self._part(part)][name] / length)

    def weighted_rms(self):
        """The Wk-weighted RMS of ``weighted`` over the window."""
        length = self._length("window")
        return math.sqrt(self._weighted_square / length)

    def maximum(self, name, part="window"):
        """The largest value of ``name`` (located) and its time."""
        self._length(part)
        found = self._highest[name, self._part(part)]
        return found.value, found.time

    def minimum(self, name, part="window"):
        """The smallest value of ``name`` (located) and its time."""
        self._length(part)
        found = self._lowest[name, self._part(part)]
        return -found.value, found.time

    def peak(self, name, part="window"):
        """The largest |name| (located)."""
        return max(self.maximum(name, part)[0], -self.minimum(name, part)[0])

    def fraction_below(self):
        """The share of the run during which ``below``'s signal is below
        its level."""
        length = self._length("run")
        return self._time_below / length
