"""A run's metrics integrated over the steps its solver took, not read
off its output times: :class:`RunStatistics`, an observer of the
integration (:func:`mrdamper.engine.simulation.chunks`' ``observer``),
gathers them as the run proceeds with the numba kernel of
:mod:`mrdamper.studies.stepkernel` (how each step is integrated, its
extremes located and a filter run over it) and reads them out: means,
RMS, weighted RMS, extremes, the time below a level. Since the solver's
steps do not depend on the output times, nor do the metrics: they agree
at any ``samples_per_second`` to rounding.
"""

import math
from dataclasses import replace

import numpy as np

from mrdamper.studies.screening import screen_room, screen_step
from mrdamper.studies.stepkernel import (ACC_HEAD, ACC_PART, ACC_SIGNAL,
                                         acc_room, observe_step,
                                         observe_steps)

#: The longest step, times the fastest mode of the weighting filter, that
#: the filter's modes carried as states outside the error control are
#: integrated over (the run's steps are bounded by it,
#: :attr:`mrdamper.engine.quadrature.Quadrature.max_step`): RK45's error on a
#: mode over a step of z = p h is about
#: |z|^6 / 720 of it, 2e-5 at |z| = 0.5, on the few longest steps. A 5 s
#: ride on road C (compiled, its longest step 0.72 ms, |z| = 0.45 for
#: Wk's 628 1/s modes) gives the weighted RMS of the exact series
#: (:mod:`mrdamper.studies.stepkernel`) to 6e-14.
LONGEST_FILTER_STEP = 0.5


def modes(tf):
    """A strictly proper transfer function with distinct poles as partial
    fractions, W(s) = sum_i r_i / (s - p_i): (poles, residues, factors),
    a conjugate pair taken once with the factor 2 (the output is sum_i
    factor_i Re(r_i zeta_i), zeta_i' = p_i zeta_i + a)."""
    num = np.asarray(tf.num[0][0], dtype=float)
    den = np.asarray(tf.den[0][0], dtype=float)
    if len(np.trim_zeros(num, "f")) >= len(np.trim_zeros(den, "f")):
        raise ValueError("the filter must be strictly proper")
    poles = np.roots(den)
    if len(np.unique(np.round(poles, 9))) < len(poles):
        raise ValueError("the filter's poles must be distinct")
    residues = np.polyval(num, poles) / np.polyval(np.polyder(den), poles)
    keep = poles.imag >= 0
    poles, residues = poles[keep], residues[keep]
    return poles, residues, np.where(poles.imag > 0, 2.0, 1.0)


class RunStatistics:
    """What a run's metrics are made of, gathered from its steps as the
    solver takes them (an observer for
    :func:`mrdamper.engine.simulation.chunks`).

    For each of ``signals``: the integrals of it and of its square over the
    window [``window_start``, end] and over the whole run (Gauss-Legendre
    on each step's dense output), and its largest and smallest values over
    both, located inside their steps; for ``weighted``, the same integral
    of its square weighted by ``filter`` (a python-control transfer
    function, by default ISO 2631-1's Wk,
    :func:`mrdamper.blocks.weighting.wk_weighting`), run from rest at t = 0;
    for
    ``below`` = (signal, level), the time the signal spends below the
    level. ``begin`` records the backend and the solver that integrated
    the run and where the signals are among the outputs.

    Attributes
    ----------
    kernel : numba dispatcher
        :func:`mrdamper.studies.stepkernel.observe_step`, ``kernel(t_a,
        row, config, acc)``.
    screen : numba dispatcher
        :func:`mrdamper.studies.screening.screen_step`, which steps
        ``kernel`` sees when the integrals are carried as states.
    config, acc : ndarray
        Their arguments for this run (set by :meth:`begin`).
    quadrature : mrdamper.engine.quadrature.Quadrature or None
        On the compiled backend's RK45, what the integration carries as
        states for this run (set by :meth:`begin`): each signal's
        integral and its square's, the weighting filter's modes and its
        output's square, the signals watched at every step's ends. The
        extremes and the time below are then located by ``kernel`` on the
        steps ``screen`` picks. Elsewhere (the Python backend, Rodas4),
        None: every step is shown to ``kernel``, which integrates too.
    """

    kernel = observe_step
    screen = screen_step

    def __init__(self, signals, window_start=0.0, weighted=None, below=None,
                 filter=None, carried=True):
        self.signals = tuple(dict.fromkeys(
            [*signals, *([weighted] if weighted else []),
             *([below[0]] if below else [])]))
        self.window_start = float(window_start)
        self.weighted, self.below = weighted, below
        self._whole = self.window_start <= 0.0
        if weighted and filter is None:
            from mrdamper.blocks.weighting import wk_weighting
            filter = wk_weighting()
        self.modes = modes(filter) if weighted else (np.zeros(0),) * 3
        self.carried_where_compiled = bool(carried)
        self.backend = self.solver = None
        self.config = self.acc = self.quadrature = None
        self.carried = self.carried_at_window = None

    def begin(self, backend, solver, labels):
        """Before the run: the backend and solver that integrate it, and
        the run's output labels (the values' columns)."""
        self.backend, self.solver = backend, solver
        labels = list(labels)
        missing = [s for s in self.signals if s not in labels]
        if missing:
            raise ValueError(f"{missing} are not outputs of the run")
        columns = [labels.index(s) for s in self.signals]
        self.quadrature = None
        if (self.carried_where_compiled and backend == "compiled"
                and solver["method"] == "RK45"):
            from mrdamper.engine.quadrature import Quadrature, modal_filter
            self.quadrature = Quadrature(
                integrands=tuple((c, power) for c in columns
                                 for power in (1, 2)),
                filters=((modal_filter(labels.index(self.weighted),
                                       *self.modes),)
                         if self.weighted else ()),
                watched=tuple(columns))
            if self.weighted:
                bound = LONGEST_FILTER_STEP / self.quadrature.fastest_rate()
                self.quadrature = replace(self.quadrature, max_step=bound)
                if bound < solver["max_step"]:      # what the run then uses
                    self.solver = {
                        **solver, "max_step": bound,
                        "text": f"{solver['method']}, rtol = "
                                f"{solver['rtol']:g}, atol = "
                                f"{solver['atol']:g}, max_step = {bound:.3g}"
                                f" s (the weighting filter's modes)"}
        self.carried = self.carried_at_window = None
        poles, residues, factors = self.modes
        if self.quadrature is not None:          # the filter is carried
            poles, residues, factors = (np.zeros(0),) * 3
        config = [self.window_start, len(self.signals),
                  self.signals.index(self.weighted)
                  if self.weighted and self.quadrature is None else -1,
                  self.signals.index(self.below[0]) if self.below else -1,
                  self.below[1] if self.below else 0.0, len(poles),
                  *[labels.index(s) for s in self.signals]]
        for p, r, f in zip(poles, residues, factors):
            config += [p.real, p.imag, r.real, r.imag, f]
        self.config = np.array(config, dtype=float)
        self.acc = np.zeros(ACC_HEAD + len(self.signals) * ACC_SIGNAL
                            + 2 * len(poles) + acc_room(len(self.signals))
                            + screen_room(len(self.signals)))
        for k in range(len(self.signals)):
            for part in (0, ACC_PART):
                at = ACC_HEAD + k * ACC_SIGNAL + part
                self.acc[at + 2] = self.acc[at + 4] = -np.inf
                self.acc[at + 3] = self.acc[at + 5] = np.nan

    def steps(self, start, stop, values):
        """Take the next steps of the run: ``values`` of shape (steps,
        len(FRACTIONS), outputs), the outputs at the fractions of each."""
        observe_steps(np.ascontiguousarray(start, dtype=float),
                      np.ascontiguousarray(stop, dtype=float),
                      np.ascontiguousarray(values, dtype=float),
                      self.config, self.acc)

    # -- results --------------------------------------------------------------

    @property
    def start(self):
        return float(self.acc[0])

    @property
    def end(self):
        return float(self.acc[1])

    @property
    def steps_seen(self):
        return int(self.acc[2])

    def _at(self, name, part):
        if part not in ("window", "run"):
            raise ValueError(f"part must be 'window' or 'run', got {part!r}")
        whole = part == "run" or self._whole
        return (ACC_HEAD + self.signals.index(name) * ACC_SIGNAL
                + (ACC_PART if whole else 0))

    def _length(self, part):
        if self.acc is None or self.steps_seen == 0:
            raise ValueError("no step of the run was observed")
        first = (self.window_start if part == "window" and not self._whole
                 else self.start)
        length = self.end - first
        if not length > 0:
            raise ValueError(f"the window from {self.window_start:g} s holds "
                             f"none of the run (to {self.end:g} s)")
        return length

    def carry(self, values, at_window=False):
        """What the integration carried past the diagram's states
        (:attr:`quadrature`'s entries) at the end of a solve, or at the
        window's start (``at_window``): the compiled backend's call."""
        if at_window:
            self.carried_at_window = np.array(values, dtype=float)
        else:                       # the integrator's, never written again
            self.carried = values

    def _carried_integral(self, position, part):
        """Integral ``position`` (after the filters' modes) of the carried
        entries over the window or the run."""
        first = sum(f.nstates for f in self.quadrature.filters)
        end = self.carried[first + position]
        if part == "window" and not self._whole:
            if self.carried_at_window is None:
                raise ValueError(f"the run ended before the window's start "
                                 f"at {self.window_start:g} s")
            end = end - self.carried_at_window[first + position]
        return float(end)

    def _integral(self, name, part, power):
        """The integral of ``name`` (power 1) or of its square (2)."""
        if self.quadrature is None:
            return float(self.acc[self._at(name, part) + power - 1])
        self._at(name, part)
        return self._carried_integral(
            len(self.quadrature.filters)
            + 2 * self.signals.index(name) + power - 1, part)

    def mean(self, name, part="window"):
        """The time average of ``name`` over the window or the run."""
        length = self._length(part)
        return self._integral(name, part, 1) / length

    def rms(self, name, part="window"):
        """sqrt(integral of name^2 dt / duration) over the window or the
        run."""
        length = self._length(part)
        return math.sqrt(self._integral(name, part, 2) / length)

    @property
    def longest_step(self):
        """The longest step of the run (s), where the integrals were
        carried as states (else None)."""
        if self.quadrature is None:
            return None
        return float(self.acc[self.acc.size - screen_room(
            len(self.signals)) + len(self.signals)])

    def weighted_rms(self):
        """The weighted RMS of ``weighted`` over the window.

        Raises
        ------
        ValueError
            Where the filter's modes were carried as states and the run's
            longest step, times the filter's fastest mode, exceeds
            :data:`LONGEST_FILTER_STEP`: the modes, outside the error
            control, would not be integrated to the solver's accuracy.
        """
        length = self._length("window")
        if self.quadrature is None:
            return math.sqrt(self.acc[3] / length)
        rate = self.quadrature.fastest_rate()
        z = self.longest_step * rate
        if z > LONGEST_FILTER_STEP * (1.0 + 1e-9):      # the bound, rounded
            raise ValueError(
                f"the run's longest step, {self.longest_step:.3g} s, is too "
                f"long for the weighting filter's fastest mode "
                f"({rate:.4g} 1/s): |p h| = {z:.3g} > "
                f"{LONGEST_FILTER_STEP:g}; bound the solver's max_step to "
                f"{LONGEST_FILTER_STEP / rate:.3g} s, or run it on the "
                f"Python backend")
        return math.sqrt(self._carried_integral(0, "window") / length)

    def maximum(self, name, part="window"):
        """The largest value of ``name`` (located) and its time."""
        self._length(part)
        at = self._at(name, part)
        return float(self.acc[at + 2]), float(self.acc[at + 3])

    def minimum(self, name, part="window"):
        """The smallest value of ``name`` (located) and its time."""
        self._length(part)
        at = self._at(name, part)
        return -float(self.acc[at + 4]), float(self.acc[at + 5])

    def peak(self, name, part="window"):
        """The largest |name| (located)."""
        return max(self.maximum(name, part)[0], -self.minimum(name, part)[0])

    def fraction_below(self):
        """The share of the run during which ``below``'s signal is below
        its level."""
        length = self._length("run")
        return float(self.acc[4]) / length
