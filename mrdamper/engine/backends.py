"""Which code integrates a run: the Python backend or the compiled one.

``simulate(..., backend="python")`` integrates the diagram compiled to one
Python right-hand side (:mod:`mrdamper.engine.fastpath`) with SciPy's
``solve_ivp``; ``backend="compiled"`` integrates the same diagram with its
right-hand side generated from the blocks and compiled by numba
(:mod:`mrdamper.engine.codegen`) inside an integrator that is compiled too
(:mod:`mrdamper.engine.integrator`), so no step returns to the interpreter.
Both
backends restart at the same times (the velocity reversals and edges known
in advance, the located crossings), report the same output times (the
compiled backend evaluates the outputs with its generated ``output``, the
Python backend with its flattened diagram's), and fail the same way
(:class:`mrdamper.engine.simulation.SimulationError` on a solver failure, a
non-finite value or chattering).

The backend a call uses is its ``backend`` argument, else its scenario's
(:class:`mrdamper.engine.simulation.Scenario`, which carries it to worker
processes and clusters), else the default: the environment variable
``MRDAMPER_BACKEND`` if set, else ``"compiled"`` where numba imports and
``"python"`` where it does not (:func:`chosen`). The command line passes
``--backend`` down explicitly; it writes no environment variable.

If numba cannot be imported, or a diagram holds a constant the code
generator cannot take, ``"compiled"`` runs the Python backend and says why,
once. A leaf of the user's that numba cannot compile runs in Python inside
the compiled run instead (:mod:`mrdamper.engine.userleaves`).

The engine (numba, with the project's own compiled integrator) was chosen
from measurements (:mod:`mrdamper.bench.engines`; docs/evidence.md, section
"The compiled engine").

The compiled integrator's solver. A scenario's solver the integrator has
(``RK45``, ``RK23``, ``Rodas4``) is used as given; any other (LSODA, the
Python backend's default) becomes :data:`NATIVE_METHOD` with the tolerances
divided by :data:`NATIVE_TIGHTENING` (for the default, RK45 at rtol =
atol = 1e-12), the first setting whose force error is at the level of the
reference (DOP853 at 1e-13). With it the two backends agree within
3.6e-7 N on every Chapter 4 run (``tests/test_compiled.py``). Rodas4 cannot
cross a switch whose jump of the state derivative is as large as the
quarter car's inner loop makes it: the run ends with that error rather
than stepping over the switch.

The evidence for this choice: docs/evidence.md, section "The compiled
backend's solver".
"""

import os
import warnings

import numpy as np

from mrdamper.constants.choices import BACKEND_VARIABLE, BACKENDS


class BackendUnavailable(UserWarning):
    """The compiled backend cannot run here; the Python backend runs."""


_EXPLAINED = set()


def explain_once(reason):
    """Warn, once per reason, that the Python backend runs instead."""
    if reason not in _EXPLAINED:
        _EXPLAINED.add(reason)
        warnings.warn(BackendUnavailable(
            f"the compiled backend is not available ({reason}); running "
            f"the Python backend"), stacklevel=3)


def chosen(backend=None):
    """The backend a call uses: ``backend`` when given, else the default,
    which the environment variable ``MRDAMPER_BACKEND`` may set, else
    ``"compiled"`` where numba imports and ``"python"`` where it does not.

    Raises
    ------
    ValueError
        For a name that is not one of :data:`BACKENDS`.
    """
    name = backend or os.environ.get(BACKEND_VARIABLE) or default()
    if name not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, "
                         f"got {name!r}")
    return name


def default():
    """``"compiled"`` where numba imports, else ``"python"``."""
    return "compiled" if compiled_engine() is None else "python"


def compiled_engine():
    """None if numba can be imported, else why not."""
    try:
        import numba
        del numba
    except ImportError as err:
        return f"numba cannot be imported: {err}; pip install numba"
    return None


def native_for(compiled, crossings, params, inputs):
    """The generated, compiled diagram
    (:class:`mrdamper.engine.codegen.NativeSystem`),
    or None after explaining once why it cannot be had."""
    reason = compiled_engine()
    if reason is None:
        from mrdamper.engine.codegen import NotCompilable, native_system
        try:
            return native_system(compiled, [c.combo for c in crossings],
                                 params, inputs)
        except NotCompilable as err:
            reason = f"{compiled.name}: {err}"
    explain_once(reason)
    return None


def native_watched(native, p, crossings, switching=None):
    """The :class:`mrdamper.engine.restarts.Watched` of a compiled run:
    ``crossings``' bookkeeping, the signals probed by the generated
    ``probe``."""
    from mrdamper.engine.restarts import Watched
    values = np.zeros(len(crossings))

    def probe(t, x):
        native.probe_values(t, np.ascontiguousarray(x, dtype=float), p,
                            values)
        native.raise_python_error()
        return values.copy()

    return Watched([c.level for c in crossings],
                   [c.describe() for c in crossings], crossings, switching,
                   probe)


def native_pieces(native, p, state, scenario, breakpoints, crossings,
                  observer=None, watched=None, progress=None):
    """:func:`mrdamper.engine.simulation.pieces` on the compiled backend:
    yields
    ``(times, states, rhs_calls, None)`` for consecutive runs of output
    times (every accepted step shown to ``observer``'s compiled kernel
    inside the solve when given, :mod:`mrdamper.engine.steps`),
    restarting at every one of ``breakpoints`` (inside the compiled
    solve, :func:`mrdamper.engine.integrator.run_segment`) and at every
    located crossing of ``crossings`` (the
    :class:`mrdamper.engine.discontinuities.LocatedCrossing` s;
    :func:`mrdamper.engine.restarts.restarted`). After each restart every
    signal
    is watched for leaving the side it is on (the integrator restarts on a
    crossing's far side), where the Python backend, whose restart may sit
    on either side of its crossing, turns the fired event's direction
    around. ``watched`` is :func:`native_watched`'s, by default for
    ``crossings`` under exact switching; ``progress`` as
    :func:`mrdamper.engine.restarts.restarted`'s."""
    from mrdamper.engine import integrator
    from mrdamper.engine.restarts import (ON_THE_LEVEL, Piece,
                                          SimulationError, restarted)
    from mrdamper.engine.steps import FRACTIONS
    method, rtol, atol, max_step = native_solver(scenario.solver)
    observe = (None if observer is None
               else integrator.kernel(observer.kernel))
    if watched is None:
        watched = native_watched(native, p, crossings)
    values = np.zeros(len(crossings))
    # the observer of every solve's steps, made once for the run; with
    # integrals carried as states (mrdamper.engine.quadrature), their rhs
    # (the diagram's plain one is then never compiled)
    carry = None
    quadrature = getattr(observer, "quadrature", None)
    rhs = native.rhs if quadrature is None else None
    shown_to = None if observer is None else integrator.Observer(
        native.output, observe, FRACTIONS, native.compiled.noutputs,
        observer.config, observer.acc)
    if quadrature is not None:
        from mrdamper.engine.quadrature import quadrature_rhs
        n = native.compiled.nstates
        *layout, total = quadrature.layout(n)
        rhs = integrator.kernel(quadrature_rhs(native, quadrature))
        carry = np.zeros(total - n)
        max_step = min(max_step, quadrature.max_step)
        window = float(observer.window_start)
        if 0.0 < window < scenario.duration:     # a restart of its own
            breakpoints = np.union1d(np.asarray(breakpoints, dtype=float),
                                     [window])
        shown_to = integrator.Observer(
            native.output, observe, FRACTIONS, native.compiled.noutputs,
            observer.config, observer.acc, tuple(layout),
            integrator.kernel(observer.screen))
        if not window > 0.0:
            observer.carry(carry, at_window=True)

    def segment(t0, stops, times, state):
        """One call of the integrator; with carried entries, their values
        at its end set apart (and its states alone returned)."""
        nonlocal carry
        if carry is not None:
            state = np.concatenate([state, carry])
        # the levels of this solve (a latch's next level; +inf: not
        # watched, during a dwell time)
        levels = np.array(watched.levels, dtype=float)
        spec = integrator.OutputSpec(
            np.ascontiguousarray(times, dtype=float),
            np.ascontiguousarray(stops, dtype=float), shown_to)
        result = integrator.run_segment(
            rhs, native.probe, p, state, t0, spec, levels,
            np.array(watched.directions), method, rtol, atol, max_step)
        native.raise_python_error()
        if carry is None:
            return result
        carry = result.x_event[n:]          # a new array every call
        observer.carry(carry)
        return result._replace(x_event=result.x_event[:n])

    def solve(t0, stops, times, state):
        state = np.ascontiguousarray(state, dtype=float)
        steps = None
        split = (carry is not None and observer.carried_at_window is None
                 and t0 < window < stops[-1])
        if split:               # the window's start: a stop the call ends at
            j = int(np.searchsorted(stops, window))
            first = segment(t0, stops[:j + 1], times[times <= window], state)
            if first.status != 0:
                status, nfev, _, y, event, t_event, x_event = first
            else:
                observer.carry(carry, at_window=True)
                rest = segment(window, stops[j + 1:], times[times > window],
                               first.x_event)
                status, nfev, _, y, event, t_event, x_event = rest
                nfev += first.nfev
                y = np.concatenate([first.y, y], axis=1)
        if not split:
            status, nfev, _, y, event, t_event, x_event = segment(
                t0, stops, times, state)
            if (carry is not None and observer.carried_at_window is None
                    and status == 0 and stops[-1] == window):
                observer.carry(carry, at_window=True)
        n_out = y.shape[1]
        if status == -4:
            raise SimulationError(
                f"scenario {scenario.name!r}: the steps collapsed at t = "
                f"{t_event:.10g} s: {integrator.SLIDE_STEPS:,} steps "
                f"advanced the run by less than "
                f"{integrator.SLIDE_SPAN_S:g} s, as at a switch that "
                f"slides (chatters) where no block declares its crossing "
                f"(a step such as a Heaviside or sign in a function of a "
                f"block or of the user's); declare it (blocks.Crossing, "
                f"with a latch for a band or a dwell) or smooth the "
                f"switch")
        if status < 0:
            what = ("non-finite state derivative" if status == -2
                    else "the step size fell below the spacing of numbers")
            raise SimulationError(
                f"scenario {scenario.name!r}: compiled solver failed: "
                f"{what} at t = {t_event:g} s in [{t0:g}, {stops[-1]:g}] s"
                + (watched.stuck(t0) if status == -1 else ""))
        if event < 0:
            return Piece(times[:n_out], y[:, :n_out], nfev, None, steps,
                    (t_event, x_event))
        levels = np.array(watched.levels, dtype=float)   # the solve's
        watched.crossed(event, t_event)
        # The integrator restarts on the crossing's far side, so every
        # signal's side there is its side after the restart: each is
        # watched for leaving it. This also turns a signal that crossed at
        # the same instant (skyhook's desired force jumps across a limit
        # of Eq 3.1 where the stroke rate reverses), whose own crossing
        # the restart has passed by a few ulps and no step will see.
        native.probe_values(t_event, np.ascontiguousarray(x_event), p,
                            values)
        native.raise_python_error()
        sides = values - levels
        sides[sides == 0.0] = ON_THE_LEVEL
        watched.directions = [-float(np.sign(v)) for v in sides]
        return Piece(times[:n_out], y[:, :n_out], nfev, (t_event, x_event),
                     steps,
                (t_event, x_event))

    yield from restarted(solve, state, scenario, breakpoints, watched,
                         progress=progress)


def native_solver(solver):
    """(method code, rtol, atol, max_step) of the compiled integrator for a
    scenario's :class:`mrdamper.engine.simulation.Solver`: its own method where
    the integrator has it, else :data:`NATIVE_METHOD`, with the solver's
    tolerances and step bound."""
    from mrdamper.engine import integrator
    if solver.method in integrator.METHODS:
        return (integrator.METHODS[solver.method], solver.rtol, solver.atol,
                solver.max_step)
    return (integrator.METHODS[NATIVE_METHOD], solver.rtol / NATIVE_TIGHTENING,
            solver.atol / NATIVE_TIGHTENING, solver.max_step)


def solver_ran(solver, compiled):
    """The solver that integrates a run, as
    :meth:`mrdamper.engine.simulation.Solver.as_dict` gives it, and in words
    (``"text"``): the scenario's ``solver`` on the Python backend, the
    compiled integrator's (:func:`native_solver`) when ``compiled``."""
    if compiled:
        from mrdamper.engine import integrator
        code, rtol, atol, max_step = native_solver(solver)
        method = {v: k for k, v in integrator.METHODS.items()}[code]
        used = {"method": method, "rtol": float(rtol), "atol": float(atol),
                "max_step": float(max_step)}
    else:
        used = dict(solver.as_dict())
    used["text"] = (f"{used['method']}, rtol = {used['rtol']:g}, atol = "
                    f"{used['atol']:g}, max_step = {used['max_step']:g} s")
    return used


#: The compiled integrator's method for a solver it does not have (SciPy's
#: LSODA, the Python backend's default), with the solver's tolerances
#: divided by :data:`NATIVE_TIGHTENING`: see the module docstring.
NATIVE_METHOD = "RK45"
NATIVE_TIGHTENING = 100.0
