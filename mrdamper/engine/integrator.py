"""A compiled ODE integrator: one ``scipy.integrate.solve_ivp`` call with
terminal events, run in machine code from start to end.

Why: SciPy's integrators call the right-hand side back in Python at every
stage of every step, so even a numba-compiled right-hand side pays a Python
round trip per call. :func:`solve_segment` runs a whole segment compiled
(:func:`solve_observed_segment` the same with an observer of its steps):
the right-hand side ``rhs(t, x, p, dx)`` and the event probe ``probe(t, x,
p, g)`` arrive as numba first-class functions (:data:`KERNEL`), so each
entry point is compiled once per machine (one signature, numba's disk
cache) and generated right-hand sides are compiled on their own. Python
calls it through :func:`run_segment`: an :class:`OutputSpec` (output times,
the stops it restarts at, an optional :class:`Observer`) in, a
:class:`Segment` (its :class:`Status`, outputs and event) out.

Methods (:data:`METHODS`, tableaus in :mod:`mrdamper.engine.tableaus`, one
step for each family in :mod:`mrdamper.engine.stepping`, the step-size
rules apart): ``RK45`` (0), Dormand-Prince 5(4), and ``RK23`` (1),
Bogacki-Shampine 3(2), as SciPy's methods of those names (tableau, RMS
error norm, step-size controller, initial step, dense output ``P``), so
each takes SciPy's steps, both stepped by one explicit Runge-Kutta step;
``Rodas4`` (2), Hairer and Wanner's stiffly accurate Rosenbrock method of
order 4(3) (``rodas.f``, METH=1) with its 3rd-order dense output, step-size
rule and Gustafsson's predictive controller, the Jacobian and df/dt by
one-sided differences, forward or backward per column, whichever is smaller
(so a restart on a switching surface does not difference across the switch;
kept across a rejected step), 2 n + 7 rhs calls a step.

Events as ``solve_ivp``'s, all terminal: g_j = probe[j] - levels[j] (an
exact 0.0 counts as +1e-300: a signal resting on its level does not cross)
compared at the start and end of each accepted step, ``directions`` as
``event.direction``, the root by SciPy's ``brentq`` (ported, xtol = rtol =
4 eps) on the step's dense output, the earliest root of a step winning;
of brentq's final bracket the end past the crossing is the event's time,
so a restart there sees the right-hand side after the switch.
``t_eval`` is served by the dense output, except a time equal to t0 (x0)
or to a step's end (its state, so t_end's column is the end state).

With an :class:`Observer`, a segment takes the same steps (the same
outputs, bit for bit) and also shows each accepted step to it (or, with a
state layout, carries integrals as states outside the error control and
shows the steps its screen picks: :func:`solve_observed_segment`,
:mod:`mrdamper.engine.quadrature`), the outputs sampled on the step's dense
output at given fractions of it (the step's own states at 0 and 1), for
what is integrated over a run rather than read off its output times
(:mod:`mrdamper.engine.steps`): nothing of the steps is stored.

A non-finite rhs value rejects the trial step (factor 0.2), as SciPy's NaN
error norm does; when the step then falls below 10 ulp of t the status is
-2 (not -1), ``t_event`` where the value was not finite. A non-finite value
at an accepted state (f(t0, x0), a Rodas Jacobian) stops at once.

numba's disk cache checks only the file of the function it caches; the
engine's kernels compile helpers from several modules (this one,
:mod:`mrdamper.engine.stepping`, :mod:`mrdamper.engine.events`), so their
cache is keyed by every module of the engine
(:mod:`mrdamper.engine.kernelcache`): editing any of them recompiles
``solve`` instead of loading a stale machine code.

The evidence (compile and call costs, the speed against SciPy's): docs/
evidence.md, "The compiled integrator"; ``python3 tests/test_integrator.py``
measures it again.
"""

import functools
from collections import namedtuple
from dataclasses import dataclass
from enum import IntEnum

import numba
import numpy as np
from numba import types
from numba.core.types.function_type import WrapperAddressProtocol
from numba.core.typing.typeof import typeof_impl

from mrdamper.engine.kernelcache import compile_entry_points  # keys the cache
from mrdamper.engine.events import (brentq_root, crossed_levels, emit_outputs,
                                    event_values, observed_step)
from mrdamper.engine.restarts import ON_THE_LEVEL
from mrdamper.engine.stepping import (JIT, dense_value, explicit_attempt,
                                      explicit_control, explicit_dense,
                                      head_finite, initial_step, is_finite,
                                      jacobian, rodas_control, rodas_dense,
                                      rosenbrock_attempt)
from mrdamper.engine.tableaus import (BS_A, BS_B_ROW, BS_C, BS_E_ROW,
                                      BS_ERROR_ORDER, BS_Q, BS_STAGES, DP_A,
                                      DP_B_ROW, DP_C, DP_E_ROW,
                                      DP_ERROR_ORDER, DP_Q, DP_STAGES, EPS,
                                      RK23, RK45, RO_A, RO_C, RO_D, RO_GAMMA,
                                      RO_ERROR_ORDER, RO_H, RO_T, RODAS4,
                                      STAGE_ROWS)

f8, f8v = types.float64, types.float64[::1]
#: The type of a right-hand side, and of a probe: ``f(t, x, p, out)``
#: writes dx/dt (or the watched signals) into ``out``. Compile one with
#: ``numba.njit(KERNEL, cache=True)``.
KERNEL = types.void(f8, f8v, f8v, f8v)
#: rhs(t, x, p, dx): writes dx/dt into dx; p is a parameter vector
RHS = types.FunctionType(KERNEL)
#: probe(t, x, p, g): writes the watched signals' values into g
PROBE = types.FunctionType(KERNEL)

#: Method name -> code for :func:`solve_segment`: SciPy's explicit
#: methods of the same names, and Rodas4.
METHODS = {"RK45": RK45, "RK23": RK23, "Rodas4": RODAS4}
#: Status codes of :func:`solve_segment` (:class:`Status`), in words.
STATUS = {0: "reached t_end", 1: "a terminal event occurred",
          -1: "required step size is less than spacing between numbers"
              " (or more than MAX_STEPS steps)",
          -2: "a non-finite derivative or state",
          -3: "unknown method code, or a state layout other than an "
              "explicit method's 0 < nc <= ns <= ni <= n",
          -4: "the steps collapsed: SLIDE_STEPS trial steps advanced t by "
              "less than SLIDE_SPAN_S"}
#: Trial steps allowed in one call.
MAX_STEPS = 10_000_000
#: A solve whose every SLIDE_STEPS trial steps advance t by less than
#: SLIDE_SPAN_S stops with status -4: a mean step below 10 ns. No model
#: of the project's comes near it (the hysteresis at rtol 1e-10 steps
#: some 1e-5 s at a reversal); a switch the right-hand side makes without
#: a declared crossing (a Heaviside in a user's output function) does,
#: sliding on its surface in steps of a few ulp of t, each of them cheap
#: and the run without end: 100,000 trial steps, a few seconds even with
#: a leaf that runs in Python, end it.
SLIDE_STEPS = 100_000
SLIDE_SPAN_S = 1e-3


# -- the loop over the steps ------------------------------------------------

@JIT
def explicit_tableau(method):
    """What the loop needs of an explicit method's tableau (a code of
    :data:`METHODS`): its dense output Q, its stages, its step-size
    rule's exponent and its first step's order (its error estimator's,
    as SciPy's)."""
    if method == RK23:
        return BS_Q, BS_STAGES, -1 / (BS_ERROR_ORDER + 1), BS_ERROR_ORDER
    return DP_Q, DP_STAGES, -1 / (DP_ERROR_ORDER + 1), DP_ERROR_ORDER


@JIT
def _solve(rhs, probe, p, x0, t0, t_end, t_eval, levels, directions, method,
           rtol, atol, max_step, record, output, observe, fractions,
           n_outputs, config, acc, layout, screen, layout_fresh):
    """One piece of :func:`solve_segment` (to ``t_end``), with
    ``record`` every accepted step shown to ``observe`` (with a
    ``layout``, those ``screen`` asks for; its first step marked fresh
    when ``layout_fresh``)."""
    n, m, ie = x0.size, levels.size, 0
    nc, ns, ni = n, n, n
    screened = layout.size == 3
    if screened:
        nc, ns, ni = layout[0], layout[1], layout[2]
    nw = n - ni
    y_out, x_event = np.empty((nc, t_eval.size)), x0.copy()
    y, y_new, tmp, scale = x0.copy(), x0.copy(), np.empty(n), np.empty(n)
    K, D, J, E = (np.empty((STAGE_ROWS, n)), np.zeros((n, 5)),
                  np.empty((n, n)), np.empty((n, n)))
    ends = np.empty(3 + 2 * nw if screened else 0)
    fx, f0, piv, ctrl = (np.empty(n), np.empty(n), np.empty(n, np.int64),
                         np.zeros(3))
    g_old, g_new, gs = np.empty(m), np.empty(m), np.empty(m)
    values = np.empty((fractions.size if record else 0, n_outputs))
    row = np.empty(1 + values.size)
    sampled, fresh = np.empty(nc), True
    explicit = method != RODAS4
    if (method != RK45 and method != RK23 and explicit) or (
            screened and (not explicit or not 0 < nc <= ns <= ni <= n)):
        return -3, 0, 0, y_out, -1, t0, x_event
    Q, stages, exponent, order = explicit_tableau(method)
    if not explicit:
        order = RO_ERROR_ORDER
    while ie < t_eval.size and t_eval[ie] <= t0:
        y_out[:, ie] = x0[:nc]
        ie += 1
    if not t_end > t0:
        return 0, 0, ie, y_out, -1, t0, x_event
    rhs(t0, y, p, f0)
    K[0] = f0
    if not head_finite(f0, nc):
        return -2, 1, ie, y_out, -1, t0, x_event
    if m > 0:
        event_values(probe, p, t0, y, levels, g_old)
    h_abs = initial_step(rhs, p, t0, y, f0, t_end, max_step, order, rtol,
                         atol, scale, y_new, tmp, nc, ns)
    t, steps_taken, nfev = t0, 0, 2
    t_check = t0
    while t < t_end:
        if not explicit:                      # f, J and df/dt at (t, y)
            if t > t0:
                rhs(t, y, p, f0)
                nfev += 1
            finite = is_finite(f0)
            if finite:
                finite = jacobian(rhs, p, t, y, f0, J, fx, tmp, scale)
                nfev += 2 * n + 2
            if not finite:
                return -2, nfev, ie, y_out, -1, t, y
        min_step = 10 * (np.nextafter(t, np.inf) - t)
        h_abs = max(min(h_abs, max_step), min_step)
        rejected, t_bad = False, np.nan
        while True:                           # trial steps until accepted
            if h_abs < min_step or steps_taken >= MAX_STEPS:
                if np.isfinite(t_bad):
                    return -2, nfev, ie, y_out, -1, t_bad, y
                return -1, nfev, ie, y_out, -1, t, y
            t_new = min(t + h_abs, t_end)
            h = t_new - t
            steps_taken += 1
            if steps_taken % SLIDE_STEPS == 0:
                if t - t_check < SLIDE_SPAN_S:
                    return -4, nfev, ie, y_out, -1, t, y
                t_check = t
            # one explicit step for every tableau, each tableau's numbers
            # constants of its call (passed as arrays chosen at run time,
            # they cost a 24-state linear system's steps a fifth more)
            if method == RK45:
                err, t_bad = explicit_attempt(
                    rhs, p, t, y, h, K, y_new, tmp, scale, rtol, atol, nc, ns,
                    ni, DP_C, DP_A, DP_B_ROW, DP_E_ROW, DP_STAGES)
            elif method == RK23:
                err, t_bad = explicit_attempt(
                    rhs, p, t, y, h, K, y_new, tmp, scale, rtol, atol, nc, ns,
                    ni, BS_C, BS_A, BS_B_ROW, BS_E_ROW, BS_STAGES)
            if explicit:
                nfev += stages
                accepted, h_abs = explicit_control(err, h, rejected,
                                                   exponent)
            else:
                err, t_bad = rosenbrock_attempt(
                    rhs, p, t, y, f0, J, fx, h, E, piv, K, y_new, tmp, scale,
                    rtol, atol, RO_GAMMA, RO_T, RO_D, RO_A, RO_C)
                nfev += RO_T.size - 1
                accepted, h_abs = rodas_control(err, h, rejected, ctrl)
            if accepted:
                break
            rejected = True
        # the accepted step (t, y) -> (t_new, y_new): events, then outputs
        event, t_stop, dense = -1, t_new, False
        if m > 0:
            event_values(probe, p, t_new, y_new, levels, g_new)
            for j in range(m):
                if crossed_levels(g_old[j], g_new[j], directions[j]):
                    if not dense:
                        dense_of_step(explicit, K, Q, stages, h, y, y_new, D,
                                      ni)
                        dense = True
                    root = brentq_root(probe, p, levels, j, t, t_new, g_old[j],
                                   g_new[j], t, h, y, D, x_event, gs)
                    if event < 0 or root < t_stop:
                        event, t_stop = j, root
        if event >= 0:
            if t_stop == t_new:
                x_event[:] = y_new
            else:
                dense_value(t_stop, t, h, y, D, x_event)
            ie = emit_outputs(t_eval, ie, t_stop, t, h, y, D, t_stop, x_event,
                       y_out)
            if record:
                observed_step(observe, output, p, t, t_stop, t, h, y,
                              x_event, D, fractions, fresh or screened,
                              sampled, values, row, config, acc)
            return 1, nfev, ie, y_out, event, t_stop, x_event
        sample = record
        if screened:                          # the screen's verdict
            ends[0], ends[1] = t_new, 1.0 if fresh and layout_fresh else 0.0
            ends[2] = h
            for i in range(nw):
                ends[3 + i] = K[0, ni + i]
                ends[3 + nw + i] = K[stages, ni + i]
            screen(t, ends, config, acc)
            sample = ends[1] != 0.0
        if not dense and (sample or (ie < t_eval.size
                                     and t_eval[ie] < t_new)):
            dense_of_step(explicit, K, Q, stages, h, y, y_new, D, nc)
        ie = emit_outputs(t_eval, ie, t_new, t, h, y, D, t_new, y_new, y_out)
        if sample:
            observed_step(observe, output, p, t, t_new, t, h, y, y_new, D,
                     fractions, fresh or screened, sampled, values, row,
                     config, acc)
        fresh = False
        y[:] = y_new
        K[0] = K[stages]                      # f(t_new, y_new) (FSAL)
        g_old[:] = g_new
        t = t_new
    return 0, nfev, ie, y_out, -1, t, y


@JIT
def dense_of_step(explicit, K, Q, stages, h, y, y_new, D, ni):
    """The accepted step's dense output coefficients into D: an explicit
    tableau's (``Q``, ``stages``; the first ``ni`` entries) or Rodas4's."""
    if explicit:
        explicit_dense(K, Q, stages, h, D, ni)
    else:
        rodas_dense(K, RO_H, y, y_new, D)


@JIT
def _through(rhs, probe, p, x0, t0, stops, t_eval, levels, directions,
             method, rtol, atol, max_step, record, output, observe,
             fractions, n_outputs, config, acc, layout, screen):
    """:func:`_solve` from ``t0`` to each of ``stops`` in turn, restarting
    at each (a fresh first step, as a new call from the state there), to
    the last or to the first event; the outputs of ``t_eval`` up to each
    stop from its piece."""
    n = x0.size
    y_out = np.empty((layout[0] if layout.size == 3 else n, t_eval.size))
    x, t, ie, nfev = x0.copy(), t0, 0, 0
    for k in range(stops.size):
        stop = stops[k]
        j = ie
        while j < t_eval.size and t_eval[j] <= stop:
            j += 1
        status, calls, n_out, y, event, t_event, x_event = _solve(
            rhs, probe, p, x, t, stop, t_eval[ie:j], levels, directions,
            method, rtol, atol, max_step, record, output, observe,
            fractions, n_outputs, config, acc, layout, screen, k == 0)
        nfev += calls
        for c in range(n_out):
            y_out[:, ie + c] = y[:, c]
        ie += n_out
        if status != 0:
            return status, nfev, ie, y_out, event, t_event, x_event
        x, t = x_event, stop
    return 0, nfev, ie, y_out, -1, t, x


#: An observer of steps has :data:`KERNEL`'s type: ``observe(t_a, row,
#: config, acc)``, row = [t_b, the outputs at each fraction] (see
#: :func:`solve_segment`).
OBSERVER = RHS


#: The compiled entry points' types: :func:`solve_segment` and
#: :func:`solve_observed_segment` (its observer's arguments added).
SIGNATURE = types.Tuple((types.int64, types.int64, types.int64,
                         types.float64[:, ::1], types.int64, f8, f8v))(
    RHS, PROBE, f8v, f8v, f8, f8v, f8v, f8v, f8v, types.int64, f8, f8, f8)
OBSERVED_SIGNATURE = SIGNATURE.return_type(
    *SIGNATURE.args, RHS, OBSERVER, f8v, types.int64, f8v, f8v,
    types.int64[::1], OBSERVER)


@numba.njit(cache=True, error_model="numpy")
def solve_segment(rhs, probe, p, x0, t0, stops, t_eval, levels, directions,
                  method, rtol, atol, max_step):
    """Integrate x' = rhs(t, x, p) from (t0, x0) through restarts at each
    of the sorted ``stops`` in turn (each piece integrated from the state
    where the last ended, its first step fresh), to the last stop or the
    first event; ``t_eval``: sorted output times from t0, served by the
    dense output. All float64, arrays C-contiguous; ``method`` a code of
    :data:`METHODS`. :func:`solve_observed_segment` also shows every
    accepted step to ``observe``: ``output(t, x, p, y)`` writes the ``n_outputs`` outputs
    at (t, x); after each step [t_a, t_b] (one stopped by the event ends
    at the event), ``observe(t_a, row, config, acc)`` is called with
    ``row`` = [t_b, values.ravel()], row j of ``values`` (len(fractions),
    n_outputs) the outputs at ``t_a + fractions[j] (t_b - t_a)`` on the
    step's dense output (at the fractions 0 and 1 the step's own states),
    and may update ``acc``. Python calls both through :func:`run_segment`,
    the one entry point: two compiled forms, not one taking ``record``,
    since numba unboxes every argument of every call (seven more cost
    12 us a call, 4 % of a quarter car's run restarted 8,469 times), and a
    constant ``record`` lets the plain form drop the observer's code.

    Returns
    -------
    status : int
        A :class:`Status`.
    nfev : int
        Right-hand side calls (initial step and Jacobians included).
    n_out : int
        Columns of ``y_out`` filled: those of ``t_eval[:n_out]``.
    y_out : ndarray, shape (n, len(t_eval))
    event : int
        Index of the event that stopped the segment, else -1.
    t_event, x_event : float, ndarray
        Where the segment stopped: the event's root, the last stop, or
        where it failed (for -2 the time of the non-finite value, x_event
        the last accepted state).
    """
    return _through(rhs, probe, p, x0, t0, stops, t_eval, levels,
                    directions, method, rtol, atol, max_step, False, rhs,
                    rhs, np.empty(0), 0, np.empty(0), np.empty(0),
                    np.empty(0, np.int64), rhs)


@numba.njit(cache=True, error_model="numpy")
def solve_observed_segment(rhs, probe, p, x0, t0, stops, t_eval, levels,
                           directions, method, rtol, atol, max_step, output,
                           observe, fractions, n_outputs, config, acc,
                           layout, screen):
    """:func:`solve_segment` taking the same steps (the same results, bit
    for bit) and showing every accepted step to ``observe``.

    With an empty ``layout`` every step is shown. With ``layout`` = [nc,
    ns, ni] (explicit methods only, 0 < nc <= ns <= ni <= x0.size) the
    state carries more than the controlled states x0[:nc]: x0[nc:ni] are
    integrated along, outside the error control (the step-size rule, the
    first step's size and the finiteness test see x0[:nc] alone, so the
    steps and the controlled states are those of the plain solve, bit for
    bit), their stage values formed for x0[nc:ns] (states the rhs reads:
    a filter) and not for x0[ns:ni] (quadratures, which it does not); the
    rhs's values at x0[ni:] are signals, never integrated. ``y_out`` then
    holds the controlled states alone (nc rows), the dense output is
    formed for the rest only where an event needs it, and ``x_event``
    holds the whole state. After every accepted step ``screen(t_a, ends,
    config, acc)`` is called with ``ends`` = [t_b, fresh, h, those
    signals at t_a, at t_b] (fresh 1.0 on the call's first step; at its
    later stops the state goes on as it was, and the screen may go on
    from the steps before): where it sets ``ends[1]`` nonzero, the step
    is shown to ``observe`` as above; a step stopped by an event always is."""
    return _through(rhs, probe, p, x0, t0, stops, t_eval, levels,
                    directions, method, rtol, atol, max_step, True, output,
                    observe, fractions, n_outputs, config, acc, layout,
                    screen)


#: The entry points, each compiled for its signature alone at import
#: (:func:`mrdamper.engine.kernelcache.compile_entry_points`).
ENTRY_POINTS = ((solve_segment, SIGNATURE),
                (solve_observed_segment, OBSERVED_SIGNATURE))
compile_entry_points(ENTRY_POINTS)


@numba.njit(KERNEL, cache=True)
def no_probe(t, x, p, g):
    """The probe of a segment without events (``levels`` empty)."""


class Kernel(WrapperAddressProtocol):
    """A rhs, probe, output or observer (a dispatcher compiled with
    :data:`KERNEL`) as numba
    unboxes it fastest: its type and its C wrapper's address held, not
    rebuilt per call (numba's wrapper address protocol)."""

    def __init__(self, dispatcher):
        result = dispatcher.get_compile_result(KERNEL)
        self.address = result.library.get_pointer_to_function(
            result.fndesc.llvm_cfunc_wrapper_name)
        self.dispatcher = dispatcher      # keeps the machine code alive

    def __wrapper_address__(self):
        return self.address

    def signature(self):
        return KERNEL


@typeof_impl.register(Kernel)
def _typeof_kernel(value, context):
    """A Kernel's numba type, the same object every call."""
    return RHS


_KERNELS = {}


def kernel(function):
    """``function`` (a dispatcher or a Kernel) as a :class:`Kernel`, one
    per dispatcher."""
    if isinstance(function, Kernel):
        return function
    if function not in _KERNELS:
        _KERNELS[function] = Kernel(function)
    return _KERNELS[function]


class Status(IntEnum):
    """How a segment ended (:data:`STATUS` says each in words)."""
    REACHED_END = 0
    EVENT = 1
    STEP_TOO_SMALL = -1
    NOT_FINITE = -2
    UNKNOWN_METHOD = -3
    COLLAPSED = -4

    def describe(self):
        return STATUS[int(self)]


@dataclass(frozen=True)
class Observer:
    """What a segment shows every accepted step to (see
    :func:`solve_segment`): ``output`` and ``observe`` compiled with
    :data:`KERNEL`, the ``fractions`` of a step its outputs are sampled
    at, ``n_outputs``, the observer's ``config`` and its accumulator
    ``acc`` (updated in place); with a ``layout`` [nc, ns, ni] the state
    carries integrals and signals past its controlled entries, and only
    the steps ``screen`` asks for are shown (see
    :func:`solve_observed_segment`)."""
    output: object
    observe: object
    fractions: np.ndarray
    n_outputs: int
    config: np.ndarray
    acc: np.ndarray
    layout: tuple = ()
    screen: object = None

    @functools.cached_property
    def arguments(self):
        """The arguments :func:`solve_observed_segment` takes after
        :func:`solve_segment`'s, made once (a ride calls the integrator at
        every restart, some 1,700 times in 20 s)."""
        f = np.ascontiguousarray
        return (kernel(self.output), kernel(self.observe),
                f(self.fractions, dtype=float).reshape(-1),
                int(self.n_outputs),
                f(self.config, dtype=float).reshape(-1), self.acc,
                np.array(self.layout, dtype=np.int64).reshape(-1),
                kernel(self.observe if self.screen is None else self.screen))


@dataclass(frozen=True)
class OutputSpec:
    """What a segment gives: its output ``times`` (sorted, from its
    start), the ``stops`` it restarts at (sorted; the last its end) and
    the :class:`Observer` its steps are shown to, if any."""
    times: np.ndarray
    stops: np.ndarray
    observer: Observer | None = None


#: What :func:`run_segment` and :func:`integrate` return: ``status`` a
#: :class:`Status`, ``nfev`` the rhs calls, ``t``, ``y`` the filled
#: output times and states, ``event`` the index of the event that ended
#: it (-1 for none), ``t_event``, ``x_event`` where it stopped.
Segment = namedtuple("Segment", "status nfev t y event t_event x_event")


def run_segment(rhs, probe, p, x0, t0, spec, levels, directions, method,
                rtol, atol, max_step):
    """:func:`solve_segment` (or, with an observer,
    :func:`solve_observed_segment`) for an :class:`OutputSpec`: a
    :class:`Segment`. ``rhs`` and ``probe`` dispatchers or
    :class:`Kernel` s, ``method`` a code of :data:`METHODS`, arrays as
    :func:`solve_segment` takes them."""
    f = np.ascontiguousarray
    times = f(spec.times, dtype=float).reshape(-1)
    rhs = kernel(rhs)
    observer = spec.observer
    args = (rhs, kernel(probe), p, x0, float(t0),
            f(spec.stops, dtype=float).reshape(-1), times, levels, directions,
            method, float(rtol), float(atol), float(max_step))
    if observer is None:
        result = solve_segment(*args)
    else:
        result = solve_observed_segment(*args, *observer.arguments)
    status, nfev, n_out, y, event, t_event, x_event = result
    return Segment(Status(status), nfev, times[:n_out], y[:, :n_out], event,
                   t_event, x_event)


def integrate(rhs, x0, t_span, t_eval=None, p=(), probe=no_probe,
              levels=(), directions=None, method="RK45", rtol=1e-3,
              atol=1e-6, max_step=np.inf, observed=None):
    """One segment (:func:`run_segment`) with solve_ivp-like arguments.

    Parameters
    ----------
    rhs, probe : numba dispatcher or Kernel
        ``rhs(t, x, p, dx)``, ``probe(t, x, p, g)`` compiled with
        :data:`KERNEL`; ``g`` has one entry per level.
    x0, t_span : array_like, (float, float)
        The state at ``t_span[0]``; the segment ends at ``t_span[1]``.
    t_eval : array_like, optional
        Sorted output times within ``t_span`` (default: the end).
    p : array_like
        Parameters passed through to ``rhs`` and ``probe``.
    levels, directions : array_like
        Event j: signal j crossing ``levels[j]`` rising (+1), falling
        (-1) or either (0, the default).
    method, rtol, atol, max_step : str, float, float, float
        A key of :data:`METHODS`; tolerances and step limit as solve_ivp's.
    observed : tuple, optional
        ``(output, observe, fractions, n_outputs, config, acc)``: show
        every accepted step to ``observe`` (an :class:`Observer`'s fields)
        (``output`` and ``observe`` dispatchers compiled with
        :data:`KERNEL`, ``acc`` updated in place).

    Returns
    -------
    Segment
    """
    f = np.ascontiguousarray
    t_eval = f([t_span[1]] if t_eval is None else t_eval, dtype=float)
    levels = f(levels, dtype=float).reshape(-1)
    directions = f(np.zeros(levels.size) if directions is None
                   else directions, dtype=float).reshape(-1)
    if directions.size != levels.size:
        raise ValueError("one direction per level")
    observer = None if observed is None else Observer(*observed)
    return run_segment(
        rhs, probe, f(p, dtype=float).reshape(-1),
        f(x0, dtype=float).reshape(-1), float(t_span[0]),
        OutputSpec(t_eval.reshape(-1), np.array([float(t_span[1])]),
                   observer), levels, directions, METHODS[method],
        float(rtol), float(atol), float(max_step))
