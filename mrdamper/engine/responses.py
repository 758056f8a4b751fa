"""Any python-control system simulated as
``control.input_output_response`` simulates it, on the engine:
:func:`simulate` (``mrdamper.simulate``) takes its arguments and gives its
``control.TimeResponseData``.

The system may be the user's own: a ``StateSpace`` or ``TransferFunction``,
a ``NonlinearIOSystem``, or an interconnect of them with the project's
blocks and diagrams (a building with the Bouc-Wen damper of Fig 3.11
between its ground and first floor). The inputs ``U`` over ``T`` drive it
through a playback of their samples
(:func:`mrdamper.blocks.sources.sampled_signals`, joined linearly as
python-control joins them, or held), wired to the system's inputs in one
more interconnect; the run restarts at every sample where the input's
slope (linear) or value (held) changes, and at every discontinuity the
blocks declare, as :func:`mrdamper.engine.simulation.simulate` does, on
the compiled backend by default (:mod:`mrdamper.engine.backends`; the
user's leaves as :mod:`mrdamper.engine.userleaves` compiles them).

Bad input is refused before anything is integrated, each with a
``ValueError`` naming the argument and what it should be: ``T`` not
strictly increasing, ``U`` or ``X0`` of the wrong shape, a parameter no
block has, a leaf whose function raises on the first call.
"""

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import control as ct

from mrdamper.blocks.sources import sampled_signals
from mrdamper.engine import interconnects
from mrdamper.engine.boundsystem import LeafError
from mrdamper.engine.fastpath import AlgebraicLoopError, flatten
from mrdamper.engine.simulation import (CHUNK_ROWS, DEFAULT_SOLVER, Scenario,
                                        Solver, chunks as scenario_chunks)
from mrdamper.constants.validation import validate_params

#: How the inputs are played back between their samples: joined linearly
#: (python-control's ``input_output_response`` and ``forced_response``) or
#: held from each sample to the next (zero-order hold).
HOLDS = ("linear", "zoh")


@dataclass(frozen=True)
class TimedScenario(Scenario):
    """A :class:`mrdamper.engine.simulation.Scenario` whose output times
    are given (``at``, from ``at[0]`` to ``duration``)."""
    at: np.ndarray = field(default=None, compare=False)

    def start(self):
        """The run starts at its first output time, ``T[0]``."""
        return float(self.at[0])

    def times(self):
        return np.asarray(self.at, dtype=float)


def _times(T):
    T = np.asarray(T, dtype=float)
    if T.ndim != 1 or len(T) < 2 or not np.all(np.isfinite(T)):
        raise ValueError(f"T must be a 1-D array of at least 2 finite times "
                         f"(s), got shape {T.shape}")
    if not np.all(np.diff(T) > 0):
        k = int(np.flatnonzero(np.diff(T) <= 0)[0])
        raise ValueError(f"T must be strictly increasing; T[{k + 1}] = "
                         f"{T[k + 1]:g} s follows T[{k}] = {T[k]:g} s")
    return T


def _inputs(U, sys, T):
    """``U`` as (ninputs, len(T)), shaped as ``input_output_response``
    takes it: a scalar for every input and time, one row (or a 1-D array)
    per input, a 1-D array over T for a single input."""
    n, count = sys.ninputs, len(T)
    expected = (f"U must be a number, or an array of shape (ninputs, len(T))"
                f" = ({n}, {count})" + (f" or ({count},)" if n == 1 else ""))
    if isinstance(U, (list, tuple)) and len(U) == n and n > 1 and any(
            np.ndim(row) for row in U):
        try:
            U = np.vstack([np.broadcast_to(np.asarray(row, dtype=float),
                                           (count,)) for row in U])
        except ValueError:
            raise ValueError(f"{expected}; a list needs one number or "
                             f"{count} values per input") from None
    try:
        U = np.asarray(U, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{expected}, got {type(U).__name__}") from None
    if U.ndim == 0:
        return np.full((n, count), float(U))
    if U.shape == (count,) and n == 1:
        return U.reshape(1, count)
    if U.shape == (n, count):
        return U
    raise ValueError(f"{expected}, got shape {U.shape}")


def _initial_state(X0, sys):
    n = sys.nstates
    if isinstance(X0, (list, tuple)) and any(np.ndim(v) for v in X0):
        X0 = np.hstack([np.asarray(v, dtype=float).reshape(-1) for v in X0])
    X0 = np.asarray(X0, dtype=float)
    if X0.ndim == 0:
        return np.full(n, float(X0))
    if X0.size != n:
        raise ValueError(f"X0 must be a number or {n} initial states (the "
                         f"states of {sys.name}), got {X0.size} values")
    return X0.reshape(n)


def _known_params(sys):
    """Every parameter name a block of ``sys`` (or an interconnect level)
    has."""
    known = set(sys.params)
    if interconnects.is_interconnect(sys):
        for sub in interconnects.subsystems(sys):
            known |= _known_params(sub)
    return known


def _parameters(params, sys):
    if params is None:
        return {}
    if not isinstance(params, Mapping):
        raise ValueError(f"params must be a dict of parameter values, got "
                         f"{type(params).__name__}")
    known = sorted(_known_params(sys))
    unknown = sorted(set(params) - set(known))
    if unknown:
        raise ValueError(f"params: {', '.join(map(repr, unknown))} is a "
                         f"parameter of no block of {sys.name}; params must "
                         f"name its blocks' parameters: "
                         f"{', '.join(known) or 'none'}")
    params = dict(params)
    validate_params(params)
    return params


def _system(sys):
    if isinstance(sys, ct.TransferFunction):
        sys = ct.ss(sys, inputs=sys.input_labels, outputs=sys.output_labels,
                    name=sys.name)
    if not isinstance(sys, ct.NonlinearIOSystem):
        raise ValueError(f"sys must be a python-control system (StateSpace, "
                         f"TransferFunction, NonlinearIOSystem or an "
                         f"interconnect), got {type(sys).__name__}")
    if not sys.isctime():
        raise ValueError(f"sys must be continuous-time; {sys.name} has "
                         f"dt = {sys.dt}")
    return sys


def _kinks(T, U, hold):
    """Interior sample times where the played-back input is not smooth:
    its slope changes (linear) or its value does (held)."""
    if hold == "zoh":
        change = np.any(U[:, 1:] != U[:, :-1], axis=0)
        return T[1:][change]
    slope = np.diff(U, axis=1) / np.diff(T)
    change = np.any(slope[:, 1:] != slope[:, :-1], axis=0)
    return T[1:-1][change]


def _driven(sys, T, U, hold):
    """``sys`` with its inputs played back from ``U`` over ``T``: a new
    interconnect of the playback and ``sys``, the same outputs and states
    in the same order."""
    names = [f"U{k}" for k in range(sys.ninputs)]
    times, values = T, U
    if len(T) < 4:
        # the playback needs 4 samples: more on the same interpolant
        times = np.linspace(T[0], T[-1], 7)
        index = np.searchsorted(T, times, side="right") - 1
        values = (np.array([np.interp(times, T, row) for row in U])
                  if hold == "linear" else U[:, np.minimum(index,
                                                           len(T) - 1)])
    source_name = "U" if sys.name != "U" else "U_samples"
    source = sampled_signals(times, values, names,
                             held=names if hold == "zoh" else (),
                             name=source_name)
    return ct.interconnect(
        [source, sys],
        connections=[[(1, k), (0, k)] for k in range(sys.ninputs)],
        inplist=[], outlist=[(1, j) for j in range(sys.noutputs)],
        inputs=0, outputs=list(sys.output_labels),
        states=list(sys.state_labels), name=f"{sys.name} driven by U",
        params={}, check_unused=False)


def _solver(solver, method, rtol, atol, max_step, solve_ivp_method,
            solve_ivp_kwargs):
    if solver is None:
        solver = DEFAULT_SOLVER
    elif isinstance(solver, str):
        solver = Solver(method=solver)
    elif not isinstance(solver, Solver):
        raise ValueError(f"solver must be a method name or a "
                         f"mrdamper.engine.simulation.Solver, got "
                         f"{type(solver).__name__}")
    settings = dict(solve_ivp_kwargs or {})
    unknown = set(settings) - {"method", "rtol", "atol", "max_step"}
    if unknown:
        raise ValueError(f"solve_ivp_kwargs: {sorted(unknown)} are not "
                         f"taken (method, rtol, atol, max_step are)")
    for name, value in (("method", solve_ivp_method), ("method", method),
                        ("rtol", rtol), ("atol", atol),
                        ("max_step", max_step)):
        if value is not None:
            settings[name] = value
    for name in ("rtol", "atol", "max_step"):
        if name in settings and not (np.isfinite(settings[name])
                                     and settings[name] > 0):
            raise ValueError(f"{name} must be a finite number > 0, got "
                             f"{settings[name]!r}")
    return Solver(**{**solver.as_dict(), **settings})


def _check_first_call(driven, params, T, X0):
    """Refuse the run if a leaf's function raises on its first call (or
    the diagram has an algebraic loop)."""
    try:
        compiled = flatten(driven, params)
    except AlgebraicLoopError:
        # a leaf that raises is probed as feeding everything through:
        # say that it raises rather than that it closes a loop
        for leaf, leaf_params in zip(_leaves(driven),
                                     interconnects.resolve_params(
                                         driven, params)):
            system = leaf[1]
            for what, function, size in (
                    ("output", system.outfcn, system.noutputs),
                    ("update", system.updfcn, system.nstates)):
                if function is not None and size:
                    try:
                        function(T[0], np.zeros(system.nstates),
                                 np.zeros(system.ninputs), leaf_params)
                    except Exception as err:
                        raise ValueError(
                            f"sys: {leaf[0]}: its {what} function raises on "
                            f"the first call: {type(err).__name__}: "
                            f"{err}") from err
        raise
    try:
        compiled.bind(params).first_call(T[0], X0)
    except LeafError as err:
        raise ValueError(f"sys: {err}") from err


def _leaves(system, path=()):
    if interconnects.is_interconnect(system):
        for name, sub in interconnects.layout(system).subsystems:
            yield from _leaves(sub, path + (name,))
    else:
        yield ".".join(path) or system.name, system


def chunks(sys, T, U=0.0, X0=0.0, params=None, *, hold="linear",
           backend=None, solver=None, method=None, rtol=None, atol=None,
           max_step=None, solve_ivp_method=None, solve_ivp_kwargs=None,
           rows=CHUNK_ROWS, transpose=False, return_x=False, squeeze=None):
    """:func:`simulate`, the response given in consecutive chunks of at
    least ``rows`` output times as the integration proceeds (all at once
    when ``rows`` is None), so that a long run is written out without
    being held whole in memory; the chunks join into :func:`simulate`'s
    response.

    Yields
    ------
    control.TimeResponseData
    """
    sys = _system(sys)
    T = _times(T)
    U = _inputs(U, sys, T)
    X0 = _initial_state(X0, sys)
    params = _parameters(params, sys)
    if hold not in HOLDS:
        raise ValueError(f"hold must be one of {', '.join(HOLDS)}, got "
                         f"{hold!r}")
    solver = _solver(solver, method, rtol, atol, max_step, solve_ivp_method,
                     solve_ivp_kwargs)
    constant = bool(np.all(U == U[:, :1]))
    if constant or sys.ninputs == 0:
        driven = _driven_constant(sys)
        inputs = dict(zip(driven.input_labels, U[:, 0].tolist()))
        edges = ()
    else:
        driven = _driven(sys, T, U, hold)
        inputs = {}
        edges = tuple(_kinks(T, U, hold).tolist())
    _check_first_call(driven, params, T, X0)
    scenario = TimedScenario(
        name=sys.name, inputs=inputs, duration=float(T[-1]),
        samples_per_second=1.0, params=params, edges=edges, solver=solver,
        backend=backend, at=T)
    start = 0
    for part in scenario_chunks(driven, scenario, X0, rows=rows,
                                backend=backend):
        stop = start + len(part.time)
        response = ct.TimeResponseData(
            part.time, part.outputs, part.states, U[:, start:stop],
            params=params, issiso=sys.issiso(),
            output_labels=sys.output_labels, input_labels=sys.input_labels,
            state_labels=sys.state_labels, sysname=sys.name,
            title="Input/output response for " + sys.name,
            transpose=transpose, return_x=return_x, squeeze=squeeze)
        response.backend, response.solver = part.backend, part.solver
        start = stop
        yield response


def _driven_constant(sys):
    """``sys`` itself where its inputs are constant: a leaf alone or an
    interconnect, its inputs the scenario's constant inputs."""
    if len(set(sys.input_labels)) != sys.ninputs:
        return ct.interconnect(
            [sys], inplist=[(0, k) for k in range(sys.ninputs)],
            inputs=[f"U{k}" for k in range(sys.ninputs)],
            outlist=[(0, j) for j in range(sys.noutputs)],
            outputs=list(sys.output_labels), states=list(sys.state_labels),
            name=sys.name, params={}, check_unused=False)
    return sys


def simulate(sys, T, U=0.0, X0=0.0, params=None, *, hold="linear",
             backend=None, solver=None, method=None, rtol=None, atol=None,
             max_step=None, solve_ivp_method=None, solve_ivp_kwargs=None,
             transpose=False, return_x=False, squeeze=None):
    """Simulate any python-control system as
    ``control.input_output_response`` does, on the engine.

    Parameters
    ----------
    sys : control.StateSpace, TransferFunction, NonlinearIOSystem or
        InterconnectedSystem
        Continuous time; an interconnect may mix the project's blocks and
        diagrams with the user's systems.
    T : array_like, shape (N,)
        Strictly increasing output times (s); the run starts at T[0].
    U : float or array_like
        The inputs at ``T``: a number for every input and time, an array
        (ninputs, N), or for one input an array (N,); between the samples
        joined linearly (``hold="linear"``, as python-control joins them)
        or held (``hold="zoh"``).
    X0 : float or array_like
        The initial state, a number for every state or one value per state
        (a list of per-subsystem states is joined).
    params : dict, optional
        Parameters, as python-control passes them to every block (numbers
        or arrays, e.g. a gain matrix); each must be a parameter of some
        block, and within its physical range where the project knows one
        (:mod:`mrdamper.constants.validation`).
    hold : {"linear", "zoh"}
    backend : {"compiled", "python"}, optional
        As :func:`mrdamper.engine.simulation.simulate` takes it; the
        compiled backend compiles the user's leaves where it can
        (:mod:`mrdamper.engine.userleaves`) and runs any other in Python
        inside the same run, saying which and why in one line.
    solver : str or mrdamper.engine.simulation.Solver, optional
        The method, or the whole solver; default
        :data:`mrdamper.engine.simulation.DEFAULT_SOLVER` (on the compiled
        backend as :func:`mrdamper.engine.backends.native_solver` makes
        it).
    method, rtol, atol, max_step : optional
        Override the solver's settings (``solve_ivp_method`` and
        ``solve_ivp_kwargs`` as python-control names them are taken too).
    transpose, return_x, squeeze
        As ``control.input_output_response`` takes them.

    Returns
    -------
    control.TimeResponseData
        Time, outputs, states and inputs at ``T`` with the system's signal
        names; its ``backend`` (``"compiled"`` or ``"python"``) and
        ``solver`` (:func:`mrdamper.engine.backends.solver_ran`) say what
        integrated the run.

    Raises
    ------
    ValueError
        For bad input, before anything is integrated (the module
        docstring); :class:`mrdamper.engine.fastpath.AlgebraicLoopError`
        for a loop through feed-through outputs.
    mrdamper.engine.restarts.SimulationError
        If the integration fails.
    """
    parts = list(chunks(sys, T, U, X0, params, hold=hold, backend=backend,
                        solver=solver, method=method, rtol=rtol, atol=atol,
                        max_step=max_step, solve_ivp_method=solve_ivp_method,
                        solve_ivp_kwargs=solve_ivp_kwargs, rows=None,
                        transpose=transpose, return_x=return_x,
                        squeeze=squeeze))
    return parts[0]
