"""One entry point to simulate a diagram under a scenario.

Speed. :func:`simulate` flattens the diagram (:mod:`mrdamper.engine.fastpath`):
each block's function is called once per right-hand-side call, where
python-control's interconnect iterates every block's output function to a
fixed point, and the outputs are evaluated at the output times only.
``simulate(..., fast=False)`` runs the plain interconnect; both give the
same states and outputs (``tests/test_fastpath.py``), and ``mrdamper
bench`` times them against a hand-written flat right-hand side.
``simulate(..., backend="compiled")`` integrates the same diagram as
compiled code in a compiled integrator, restarted at the same times
(:mod:`mrdamper.engine.backends`, which states its own solver); what follows
is the Python backend's.

Solver. The default (:data:`DEFAULT_SOLVER`) is LSODA with rtol = atol =
1e-10 and max_step = 0.01 s. Every run is integrated segment by segment,
restarted wherever a block of the diagram declares that its output or
state derivative jumps or kinks (:mod:`mrdamper.blocks`, gathered by
:func:`mrdamper.engine.discontinuities.gather`): at each velocity reversal the
hysteresis sees, at each edge of a source, and at each located crossing,
so no solver step crosses one. The controller of Eq 3.1 declares where
the current switches (:func:`mrdamper.blocks.control.switching_surfaces`: F
through 0, and the force error Fc - G F through 0 and +-Imin/B,
+-Imax/B), and :func:`simulate` locates each crossing (``solve_ivp``
events) and restarts there, with the default solver, as Simulink's
zero-crossing detection does for its Sign and Saturation blocks. Without
located crossings the loop needs steps shorter than the shortest window
in which Eq 3.1 commands Imin, 0.55 ms (:data:`CLOSED_LOOP_SOLVER` steps
at most 0.5 ms). ``mrdamper bench --solvers`` measures the solvers again;
``tests/test_simulation.py`` and the ``convergence`` entry of
``results.json`` repeat the convergence check.

The evidence for this choice: docs/evidence.md, section "The Python
backend's solver".
"""

import functools
from dataclasses import dataclass, field, replace
from math import isfinite, pi
from typing import Mapping

import numpy as np
import control as ct
from scipy.integrate import solve_ivp

from mrdamper.engine import backends

from mrdamper.engine import interconnects
from mrdamper.engine.discontinuities import gather
from mrdamper.engine.fastpath import FlatSystem, flatten
# ZeroCrossings, the Python backend's events, is named here as before
from mrdamper.engine.restarts import (NO_SWITCHING, Piece, SimulationError,
                                      Switching, ZeroCrossings, restarted)
from mrdamper.constants.thesis import DURATION_S, EXCITATION
from mrdamper.constants.validation import validate_params


#: Output times a period of the fastest excitation needs: a sampled sine's
#: peak is then within 1 - cos(pi / 200) = 1.2e-4 of the true peak.
SAMPLES_PER_PERIOD = 200

#: Fewest output times per second.
MIN_SAMPLES_PER_SECOND = 1000.0


def output_rate(fastest_hz):
    """Default output rate (samples/s): at least
    :data:`MIN_SAMPLES_PER_SECOND`, and :data:`SAMPLES_PER_PERIOD` per period
    of the fastest excitation (``fastest_hz``, Hz)."""
    return max(MIN_SAMPLES_PER_SECOND, SAMPLES_PER_PERIOD * fastest_hz)


@dataclass(frozen=True)
class Solver:
    """The ODE solver and its tolerances (see the module docstring)."""
    method: str = "LSODA"
    rtol: float = 1e-10
    atol: float = 1e-10
    max_step: float = 0.01

    def tightened(self, factor=100.0):
        """The same solver with tolerances and step bound ``factor`` smaller
        (the step bound by sqrt(factor)), for a convergence check."""
        return replace(self, rtol=self.rtol / factor, atol=self.atol / factor,
                       max_step=self.max_step / np.sqrt(factor))

    def as_dict(self):
        """The settings, as ``solve_ivp`` takes them and results report them."""
        return {"method": self.method, "rtol": self.rtol, "atol": self.atol,
                "max_step": self.max_step}


DEFAULT_SOLVER = Solver()

#: The force-tracking loop of Fig 3.21 without located switching (see the
#: module docstring): steps of at most 0.5 ms, shorter than the shortest
#: window in which Eq 3.1 commands Imin in any of the project's runs. The
#: benchmark integrates the loop this way, since its flat right-hand side
#: locates nothing.
CLOSED_LOOP_SOLVER = Solver(max_step=5e-4)


@dataclass(frozen=True)
class Scenario:
    """What to simulate: inputs, parameters, duration, output times, solver.

    Parameters
    ----------
    name : str
        Identifies the run in results, traces and error messages.
    model : str
        Key of the damper diagram (``"bw"`` or ``"mbw"``), see
        :data:`mrdamper.engine.runs.MODELS`.
    inputs : mapping
        Constant value of each named diagram input, e.g. ``{"i": 1.0}``;
        an input not named is 0.
    duration : float
        Simulated time (s), from t = 0.
    samples_per_second : float, optional
        Output times: uniform, this many per second, both ends included.
        By default at least 1000, and 200 per period of the fastest
        excitation (the excitation's, the sine's ``omega`` parameter, the
        desired force's ``Fc_period``; :func:`output_rate`),
        resolved when the scenario is made.
    params : mapping
        Overrides of the diagram's parameters (Table 3.1 and the
        excitation's ``X``, ``omega`` by default).
    edges : tuple of float
        Restart times (s) beyond those the diagram's blocks declare.
    solver : Solver
    locate_crossings : bool
        Locate the crossings the blocks declare and restart there (the
        default); False integrates over them, for measuring what locating
        them gains.
    waveform : str, optional
        For a force-tracking run (Fig 3.21), the desired force's waveform;
        None for the open-loop damper (Fig 3.11 or 3.19).
    excitation : mrdamper.files.inputs.Excitation, optional
        The motion, replacing the diagram's Sine Wave; None keeps it (x = X
        sin(omega t) with the ``X`` and ``omega`` parameters).
    current : mrdamper.files.inputs.Current, optional
        A commanded current that changes in time, driving the damper's
        input ``i`` (a constant one is ``inputs={"i": ...}``).
    backend : {"compiled", "python"}, optional
        Which code integrates the run (:mod:`mrdamper.engine.backends`);
        None: the default, :func:`mrdamper.engine.backends.chosen`'s. A
        scenario carries it to the worker process or the cluster that runs
        it, so a study runs on the backend it was asked for.
    switching : Switching
        How the diagram's latched switches (a :class:`blocks.Crossing`
        with a ``latch``) change state: exactly at each located crossing
        (the default, where a sliding mode stops the run as chattering,
        :class:`mrdamper.engine.restarts.Chattering`), or with a
        switching hysteresis band or a minimum dwell time, as a sampled
        or real controller switches.
    """
    name: str
    model: str = "bw"
    inputs: Mapping[str, float] = field(default_factory=dict)
    duration: float = DURATION_S
    samples_per_second: float | None = None
    params: Mapping[str, float] = field(default_factory=dict)
    edges: tuple = ()
    solver: Solver = DEFAULT_SOLVER
    locate_crossings: bool = True
    waveform: str | None = None
    excitation: object = None
    current: object = None
    backend: str | None = None
    switching: Switching = NO_SWITCHING

    def __post_init__(self):
        if self.samples_per_second is None:
            object.__setattr__(self, "samples_per_second",
                               output_rate(self.fastest_hz()))

    def fastest_hz(self):
        """The highest frequency among the excitation and the desired
        force (Hz)."""
        if self.excitation is not None:
            fastest = self.excitation.fastest_hz()
        else:
            fastest = self.params.get("omega", EXCITATION["omega"]) / (2 * pi)
        if "Fc_period" in self.params:
            fastest = max(fastest, 1.0 / self.params["Fc_period"])
        return fastest

    def start(self):
        """The time the integration starts at (s): 0, whatever the first
        output time."""
        return 0.0

    def times(self):
        """The output times."""
        count = int(round(self.duration * self.samples_per_second)) + 1
        return np.linspace(0.0, self.duration, max(count, 2))


def input_vector(system, scenario):
    """The diagram's constant input vector under ``scenario``."""
    unknown = set(scenario.inputs) - set(system.input_labels)
    if unknown:
        raise ValueError(f"scenario {scenario.name!r}: inputs {sorted(unknown)}"
                         f" are not inputs of {system.name}")
    return np.array([float(scenario.inputs.get(label, 0.0))
                     for label in system.input_labels])


def bind(system, scenario):
    """``system`` (a diagram or its :class:`FlatSystem`) compiled and
    bound to ``scenario``'s parameters and constant inputs."""
    compiled = (system if isinstance(system, FlatSystem)
                else flatten(system))
    bound = compiled.bind(scenario.params)
    bound.set_inputs(input_vector(compiled.system, scenario))
    return bound


def discontinuities(system, scenario):
    """The restarts of ``system`` under ``scenario``
    (:func:`mrdamper.engine.discontinuities.gather`, with the scenario's
    ``edges``)."""
    compiled = (system if isinstance(system, FlatSystem)
                else flatten(system))
    return gather(compiled, compiled.resolve_params(scenario.params),
                  scenario.duration, scenario.edges)


#: Output times per chunk of :func:`chunks` (50,000 rows of a few signals:
#: a few megabytes).
CHUNK_ROWS = 50_000


def simulate(system, scenario, initial_state=None, fast=True, backend=None,
             observer=None, progress=None):
    """Simulate ``system`` under ``scenario``.

    The integration runs segment by segment between the restart times the
    diagram's blocks declare (velocity reversals known in advance, source
    edges; :func:`discontinuities`), each segment a
    ``scipy.integrate.solve_ivp`` from the state where the previous one
    ended, so no solver step crosses one. Inside a segment, every crossing
    the blocks declare that is not known in advance is located
    (``solve_ivp`` events) and the integration restarts there too, as
    Simulink's zero-crossing detection does for its Sign block: the
    controller of Eq 3.1 jumps where the force crosses zero.

    With ``fast`` (the default) the diagram is flattened once by
    :func:`mrdamper.engine.fastpath.flatten` (each block evaluated once per
    right-hand-side call, parameters resolved once). With ``fast=False`` the
    same integration calls the plain interconnect's own right-hand side and
    output (:func:`mrdamper.engine.interconnects.plain_functions`), for
    comparison; both give the same states and outputs
    (``tests/test_fastpath.py``). The crossings, internal signals
    python-control does not expose, are evaluated from the compiled wiring
    on both paths. Outputs are evaluated at the output times only, after
    the integration.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        A diagram (or block) with named inputs, as in :mod:`mrdamper.diagrams`.
    scenario : Scenario
    initial_state : array_like, optional
        Defaults to all zeros (the damper at rest, z = 0, u = 0).
    fast : bool
        Flatten the diagram into one right-hand side (default) or run
        python-control's interconnect.
    backend : {"compiled", "python"}, optional
        Integrate with the diagram generated as compiled code inside a
        compiled integrator (``"compiled"``) or with SciPy's ``solve_ivp``
        (``"python"``; :mod:`mrdamper.engine.backends`); by default the
        scenario's ``backend``, else :func:`mrdamper.engine.backends.chosen`'s
        default. ``fast=False`` runs the Python backend.
    observer : object, optional
        Given every accepted step of the integration, for what is
        integrated over the run rather than read off the output times
        (:mod:`mrdamper.engine.steps`): ``observer.begin(backend, solver,
        labels)`` is called first with the backend, the solver
        (:func:`mrdamper.engine.backends.solver_ran`) that integrate the
        run and its output labels; then the outputs on each step's dense
        output at :data:`mrdamper.engine.steps.FRACTIONS` go, in time
        order, to the compiled ``observer.kernel(t_a, t_b, values,
        observer.config, observer.acc)``: inside the compiled integrator on
        the compiled backend, through ``observer.steps(start, stop,
        values)`` in batches on the Python backend. The steps, and so the
        outputs, are the same with or without one.
    progress : callable, optional
        Called with the simulated time reached (s) after every solve
        between restarts, as the run proceeds (e.g.
        ``mrdamper.studies.progress.Progress(...).at``), so a run that
        slows down keeps reporting.

    Returns
    -------
    control.TimeResponseData
        Outputs, states and inputs at ``scenario.times()``, with the
        system's signal names; its ``notes`` (a list of str) say what the
        latched switches did (:meth:`mrdamper.engine.restarts.Watched.
        notes`), its ``backend`` (``"compiled"`` or ``"python"``) and
        ``solver`` (:func:`mrdamper.engine.backends.solver_ran`) what
        integrated the run.

    Raises
    ------
    mrdamper.constants.validation.ParameterError
        If a parameter of the diagram or the scenario is outside its
        physical range (checked before anything runs).
    SimulationError
        If the solver fails, or any output or state is not finite;
        :class:`mrdamper.engine.restarts.Chattering` if a located crossing
        chatters (:data:`mrdamper.engine.restarts.CHATTER_RULES`).
    """
    return next(iter(chunks(system, scenario, initial_state, fast,
                            rows=None, backend=backend, observer=observer,
                            progress=progress)))


def _set_up(system, scenario):
    """What a run of ``system`` under ``scenario`` needs before it
    integrates, every parameter checked: (constant inputs, the scenario's
    parameters, the flattened diagram, bound, its restarts, the crossings
    to locate)."""
    u = input_vector(system, scenario)
    params = dict(scenario.params)
    validate_params({**system.params, **params})
    compiled = flatten(system, params)
    bound = bind(compiled, scenario)
    found = gather(compiled, bound.params, scenario.duration, scenario.edges)
    # a run that starts after 0 (mrdamper.simulate's T) restarts only
    # after its start; a run whose output starts later (a score's window)
    # still integrates from 0 and keeps every restart
    start = scenario.start()
    if start > 0.0:
        found = replace(found, times=found.times[found.times > start])
    crossings = found.crossings if scenario.locate_crossings else ()
    if scenario.switching.active:
        latched = [c for c in crossings if c.latch is not None]
        if not latched:
            raise ValueError(
                f"scenario {scenario.name!r}: {scenario.switching.describe()}"
                f" holds latched switches, and no block of {system.name} "
                f"declares one (a blocks.Crossing with a latch)")
        # the crossings of each latched signal through its own level that
        # the band or the dwell holds, located to be counted
        crossings = tuple(crossings) + tuple(replace(c, held=True)
                                             for c in latched)
    return u, params, compiled, bound, found, crossings


def prepare(system, scenario, backend=None):
    """Generate and compile the compiled backend's code of ``system`` under
    ``scenario`` (:mod:`mrdamper.engine.codegen`) without integrating, so
    that the runs of it, in this process or in others sharing the cache,
    find it compiled; on the Python backend there is nothing to prepare.
    Returns whether compiled code is ready.

    A study with many runs prepares each of its diagrams once, spread over
    its worker processes, before the runs: no diagram is then compiled by
    two workers at once, and the compiling overlaps other work."""
    if backends.chosen(backend or scenario.backend) != "compiled":
        return False
    u, _, compiled, bound, _, crossings = _set_up(system, scenario)
    return backends.native_for(compiled, crossings, bound.params,
                               u) is not None


def chunks(system, scenario, initial_state=None, fast=True, rows=CHUNK_ROWS,
           backend=None, observer=None, progress=None):
    """:func:`simulate`, the outputs given in consecutive chunks of at
    least ``rows`` output times as the integration proceeds (all at once
    when ``rows`` is None), so that a long run is written out without being
    held whole in memory. A chunk ends where a solve ends (at a restart:
    a velocity reversal, an edge, a located crossing), so the chunks join
    into exactly :func:`simulate`'s result, whatever ``rows``.

    Yields
    ------
    control.TimeResponseData
        The outputs, states and inputs at the next output times.
    """
    u, params, compiled, bound, found, crossings = _set_up(system, scenario)
    state = (np.zeros(system.nstates) if initial_state is None
             else np.asarray(initial_state, dtype=float))
    native = None
    if fast and backends.chosen(backend or scenario.backend) == "compiled":
        native = backends.native_for(compiled, crossings, bound.params, u)
    record = observer is not None
    if observer is not None:
        observer.begin(backend="compiled" if native is not None
                       else "python",
                       solver=backends.solver_ran(scenario.solver,
                                                  native is not None),
                       labels=system.output_labels)
    if native is not None:
        packed = native.pack(bound.params, u)
        watched = backends.native_watched(native, packed, crossings,
                                          scenario.switching)
        run = backends.native_pieces(native, packed, state, scenario,
                                     found.times, crossings,
                                     observer=observer, watched=watched,
                                     progress=progress)
        output = functools.partial(native.outputs, p=packed)
    else:
        if fast:
            rhs, output = bound.rhs, bound.outputs
        else:
            rhs, plain_output = interconnects.plain_functions(system, params,
                                                              u)

            def output(t, x):
                return np.column_stack([plain_output(tk, xk)
                                        for tk, xk in zip(t, x.T)])
        watched = ZeroCrossings(
            bound.probe([c.combo for c in crossings]),
            [c.level for c in crossings], [c.describe() for c in crossings],
            crossings, scenario.switching)
        run = pieces(rhs, state, scenario, found.times, watched,
                     record=record, progress=progress)
    if observer is not None:
        from mrdamper.engine.steps import observing
        observe = observing(scenario, output, observer)

    def response(parts):
        t, x = (np.concatenate(p, axis=-1) for p in zip(*parts))
        _check_finite(scenario, "states", t, x)
        try:
            with np.errstate(over="raise", invalid="raise", divide="raise"):
                y = output(t, x)
        except FloatingPointError as err:
            raise SimulationError(f"scenario {scenario.name!r}: {err} while "
                                  f"evaluating the outputs") from err
        _check_finite(scenario, "outputs", t, y)
        w = np.tile(u[:, None], (1, len(t)))
        result = ct.TimeResponseData(
            t, y, x, w, output_labels=system.output_labels,
            state_labels=system.state_labels, input_labels=system.input_labels,
            sysname=system.name, params=params, issiso=False,
            title=f"{scenario.name}: {system.name}")
        # what the latched switches did so far (the last chunk: the run),
        # which code integrated the run, and with which solver
        result.notes = watched.notes()
        result.backend = "compiled" if native is not None else "python"
        result.solver = backends.solver_ran(scenario.solver,
                                            native is not None)
        return result

    parts, held = [], 0
    for piece in run:
        if observer is not None and piece[3] is not None:
            observe(*piece[3])
        parts.append(piece[:2])
        held += len(piece[0])
        if rows is not None and held >= rows:
            yield response(parts)
            parts, held = [], 0
    if held or rows is None:
        yield response(parts)


def integrate(rhs, state, scenario, breakpoints, crossings=None):
    """Integrate ``rhs(t, x)`` from ``state`` over the scenario, restarted
    at every one of ``breakpoints`` and at every located crossing of
    ``crossings`` (a :class:`ZeroCrossings`), with the scenario's solver.

    Returns
    -------
    times : ndarray
        The scenario's output times.
    states : ndarray, shape (nstates, T)
    rhs_calls : int
        Right-hand-side calls the solver made.

    Raises
    ------
    SimulationError
        On a solver failure, a floating-point overflow or invalid value,
        or chattering crossings.
    """
    parts = list(pieces(rhs, state, scenario, breakpoints, crossings))
    t, x = (np.concatenate([p[k] for p in parts], axis=-1) for k in (0, 1))
    return t, x, sum(p[2] for p in parts)


def pieces(rhs, state, scenario, breakpoints, crossings=None, record=False,
           progress=None):
    """:func:`integrate` as it proceeds: yields ``(times, states,
    rhs_calls, steps)`` for consecutive runs of output times, from each
    solve between restarts (:func:`mrdamper.engine.restarts.restarted`);
    ``steps`` is None, or with ``record`` the solve's accepted steps
    sampled at :data:`mrdamper.engine.steps.FRACTIONS` (``(start, stop,
    states)``, :func:`mrdamper.engine.steps.sample`)."""
    from mrdamper.engine import steps as recorded
    crossings = crossings or ZeroCrossings(None, [], [])
    options = scenario.solver.as_dict()

    def checked(t, x):
        # Blocks compute in Python floats, which overflow to inf silently
        # (numpy's errstate does not see them): a derivative that is not
        # finite ends the run, where a solver would retry it forever.
        dx = rhs(t, x)
        if not isfinite(sum(dx.tolist())):
            raise FloatingPointError(f"non-finite state derivative at "
                                     f"t = {t:g} s")
        return dx

    def solve(t0, stops, times, state):
        # one stop a call (restarted's stops_per_call): the state there
        # from an output at it
        stop, = stops
        extra = not (len(times) and times[-1] == stop)
        t_eval = np.append(times, stop) if extra else times
        method = options["method"]
        if record:
            method = recorded.recording(method)
        try:
            with np.errstate(over="raise", invalid="raise", divide="raise"):
                segment = solve_ivp(checked, (t0, stop), state, t_eval=t_eval,
                                    events=crossings.events(t0, state),
                                    **{**options, "method": method})
        except FloatingPointError as err:
            raise SimulationError(f"scenario {scenario.name!r}: {err} in "
                                  f"[{t0:g}, {stop:g}] s") from err
        if segment.status == -1:
            raise SimulationError(
                f"scenario {scenario.name!r}: solve_ivp failed: "
                f"{segment.message} in [{t0:g}, {stop:g}] s"
                + crossings.stuck(t0))
        event = crossings.fired(segment) if segment.status == 1 else None
        # a solve stopped by an event before any t_eval point gives lists
        seg_t = np.asarray(segment.t, dtype=float)
        seg_y = np.asarray(segment.y, dtype=float).reshape(len(state), -1)
        steps = (recorded.sample(method.interpolants,
                                 None if event is None else event[0])
                 if record else None)
        end = None
        if event is None:
            end = (stop, seg_y[:, -1])
            if extra:
                seg_t, seg_y = seg_t[:-1], seg_y[:, :-1]
        return Piece(seg_t, seg_y, segment.nfev, event, steps, end)

    yield from restarted(solve, state, scenario, breakpoints, crossings,
                         stops_per_call=1, progress=progress)


def signal_values(response, name):
    """Signal ``name`` of ``response`` at every output time (outputs first,
    then inputs, a constant input broadcast, then states); ``None`` if it
    has none."""
    for labels, values in ((response.output_labels, response.outputs),
                           (response.input_labels, response.inputs),
                           (getattr(response, "state_labels", None),
                            getattr(response, "states", None))):
        if name in (labels or ()):
            data = np.asarray(values[name], dtype=float).ravel()
            return np.broadcast_to(data, response.time.shape).copy() \
                if data.size == 1 else data
    return None


def _check_finite(scenario, what, t, values):
    """SimulationError naming the first time where ``values`` is not finite."""
    if not np.all(np.isfinite(values)):
        bad = np.argwhere(~np.isfinite(values))[0]
        raise SimulationError(
            f"scenario {scenario.name!r}: non-finite {what} at t = "
            f"{t[bad[1]]:g} s")
