"""A run's steps as the solver took them, for what is integrated over the
run rather than read off its output times.

Both backends can hand each accepted step to an *observer*
(:func:`mrdamper.engine.simulation.chunks`' ``observer``): the step's ends
and its dense output (the solver's own interpolant over the step, the one
that also gives the output times) sampled at :data:`FRACTIONS` of the
step, the five Gauss-Legendre nodes. A signal's integral over a step is
then the Gauss-Legendre sum over those nodes, and its value anywhere in
the step the polynomial through the five samples.

Why five, and why no ends: Gauss-Legendre with m nodes is exact for
polynomials of degree 2m - 1. The compiled backend's RK45 has a quartic
dense output, so a signal linear in the states (the suspension travel;
the body acceleration and the Bouc-Wen force under a constant current) is
a quartic in the step's fraction, and its square, of degree 8, is
integrated exactly by 5 nodes and by no fewer (4 are exact to degree 7).
The five samples also determine that quartic: the polynomial through them
is the signal over the whole step, its value at the ends included, so
samples at the ends would add nothing. (Rodas4's dense output is cubic,
its square of degree 6: exact as well.) A signal that is not a quartic in
the fraction (the tyre load, which reads the road's spline at t; a
product of states, as the force under a varying current; any signal on
the Python backend, whose LSODA interpolants reach degree 12) is
integrated to O(h^10) and interpolated to O(h^5) per step of length h.
Nothing of this changes the steps: the solver steps as without an
observer, so the traces are the same bits, and the steps do not depend on
the output times.

- Python backend: :func:`recording` makes a subclass of SciPy's solver
  class that keeps each accepted step's interpolant (``dense_output()``,
  which ``solve_ivp`` itself calls for ``t_eval`` and events, and which
  changes nothing in the solver); :func:`sample` evaluates them.
- Compiled backend: :func:`mrdamper.engine.integrator.solve_segment`
  samples each step's dense output inside the integrator, evaluates the
  outputs there and calls the observer's compiled kernel, step by step:
  nothing of the steps is stored. With RK45 a run's metrics
  (:class:`mrdamper.studies.runstatistics.RunStatistics`) carry their
  integrals as states of the integration instead
  (:mod:`mrdamper.engine.quadrature`), and only the steps where an
  extreme or a crossing of a level may lie are sampled
  (:mod:`mrdamper.studies.screening`).

A step cut short by a located crossing is sampled over the part before the
crossing.
"""

import numpy as np

#: The five Gauss-Legendre nodes on [0, 1] and their weights (sum 1).
GAUSS_NODES, GAUSS_WEIGHTS = (
    (np.polynomial.legendre.leggauss(5)[0] + 1.0) / 2.0,
    np.polynomial.legendre.leggauss(5)[1] / 2.0)

#: Where in each step (fractions of it) the dense output is sampled: the
#: Gauss nodes.
FRACTIONS = GAUSS_NODES


def node_times(start, stop):
    """The times of :data:`FRACTIONS` of each step [start, stop]."""
    start, stop = np.asarray(start, float), np.asarray(stop, float)
    return start[:, None] + FRACTIONS[None, :] * (stop - start)[:, None]


def recording(method):
    """A subclass of SciPy's solver class for ``method`` (a name
    ``solve_ivp`` takes, or an ``OdeSolver`` class) whose instances keep
    the interpolant of every accepted step in the class's list
    ``interpolants``; one class per solve (``solve_ivp`` builds the
    instance)."""
    from scipy.integrate._ivp.ivp import METHODS
    base = METHODS[method] if isinstance(method, str) else method

    class Recording(base):
        interpolants = []

        def step(self):
            message = super().step()
            if self.status != "failed" and self.t != self.t_old:
                type(self).interpolants.append(self.dense_output())
            return message

    Recording.interpolants = []
    Recording.__name__ = f"Recording{base.__name__}"
    return Recording


def sample(interpolants, stop=None):
    """The steps of ``interpolants`` (SciPy dense outputs of consecutive
    steps), the last one ending at ``stop`` if given (a located crossing):
    ``(start, stop, states)``, states of shape (K, n, len(FRACTIONS)).

    LSODA's interpolants (Nordsieck polynomials) are evaluated together;
    any other one by its own call."""
    from scipy.integrate._ivp.lsoda import LsodaDenseOutput
    k = len(interpolants)
    starts = np.array([d.t_old for d in interpolants], dtype=float)
    stops = np.array([d.t for d in interpolants], dtype=float)
    if stop is not None and k:
        stops[-1] = stop
    if not k:
        return starts, stops, np.zeros((0, 0, len(FRACTIONS)))
    times = node_times(starts, stops)
    lsoda = [j for j, d in enumerate(interpolants)
             if type(d) is LsodaDenseOutput]
    n = len(np.atleast_1d(interpolants[0](times[0, 0])))
    states = np.empty((k, n, len(FRACTIONS)))
    if lsoda:
        order = max(interpolants[j].yh.shape[1] for j in lsoda) - 1
        yh = np.zeros((len(lsoda), n, order + 1))
        for row, j in enumerate(lsoda):
            d = interpolants[j]
            yh[row, :, :d.yh.shape[1]] = d.yh
        ref = np.array([interpolants[j].t for j in lsoda])
        h = np.array([interpolants[j].h for j in lsoda])
        x = (times[lsoda] - ref[:, None]) / h[:, None]
        powers = x[:, :, None] ** np.arange(order + 1)[None, None, :]
        states[lsoda] = np.einsum("knq,kfq->knf", yh, powers)
    done = set(lsoda)
    for j, d in enumerate(interpolants):
        if j not in done:
            states[j] = np.asarray(d(times[j])).reshape(n, -1)
    return starts, stops, states


#: Steps passed to an observer at once (a long solve's are cut into
#: batches of this many): the outputs at their samples then take a few
#: tens of megabytes at most.
BATCH_STEPS = 16_384


def observing(scenario, output, observer):
    """The Python backend's way to ``observer``: a function of one solve's
    sampled steps ``(start, stop, states)`` (states of shape (K, n,
    len(FRACTIONS))) that evaluates the outputs there with ``output(t,
    x)`` (the backend's outputs at many times, states one column per time)
    and passes them, :data:`BATCH_STEPS` steps at a time, to
    ``observer.steps(start, stop, values)``, values of shape (K,
    len(FRACTIONS), outputs).

    Raises
    ------
    mrdamper.engine.restarts.SimulationError
        When an output is not finite at a sample.
    """
    from mrdamper.engine.restarts import SimulationError

    def observe(start, stop, states):
        for first in range(0, len(start), BATCH_STEPS):
            part = slice(first, first + BATCH_STEPS)
            observe_batch(start[part], stop[part], states[part])

    def observe_batch(start, stop, states):
        k, n, f = states.shape
        t = node_times(start, stop).ravel()
        x = np.ascontiguousarray(states.transpose(1, 0, 2).reshape(n, k * f))
        try:
            with np.errstate(over="raise", invalid="raise", divide="raise"):
                y = np.asarray(output(t, x))
        except FloatingPointError as err:
            raise SimulationError(f"scenario {scenario.name!r}: {err} while "
                                  f"evaluating the outputs at the steps"
                                  ) from err
        if not np.all(np.isfinite(y)):
            bad = np.argwhere(~np.isfinite(y))[0]
            raise SimulationError(f"scenario {scenario.name!r}: non-finite "
                                  f"outputs at t = {t[bad[1]]:g} s")
        observer.steps(np.asarray(start, float), np.asarray(stop, float),
                       y.reshape(len(y), k, f).transpose(1, 2, 0))
    return observe
