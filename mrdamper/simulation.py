"""One entry point to simulate a diagram under a scenario.

Speed. :func:`simulate` compiles the diagram (:mod:`mrdamper.fastpath`):
each block's function is called once per right-hand-side call, where
python-control's interconnect iterates every block's output function to a
fixed point, and the outputs are evaluated at the output times only.
``simulate(..., fast=False)`` runs the plain interconnect; both give the
same states and outputs (``tests/test_fastpath.py``), and ``mrdamper
bench`` times them against a hand-written flat right-hand side.

Solver choice, from evidence, per scenario class (``mrdamper bench
--solvers`` prints both tables; ``tests/test_simulation.py`` and the
``convergence`` entry of ``results.json`` repeat the convergence check).
Every run is integrated segment by segment, restarted at each velocity
reversal of the excitation and at each input edge a scenario declares, so
no solver step crosses one; LSODA without a bounded step could otherwise
step over a reversal while z sits on its flat branch.

Open loop (Figs 3.11 and 3.19). The hysteresis equation is stiff on
loading (about -1530 1/s at 1 m/s for the Bouc-Wen column). Against DOP853
at rtol = atol = 1e-13 over Table 4.1's six runs and the modified model's
run of Figs 4.1-4.3 (10 s, x = sin(t) m), the largest force error anywhere
on the traces and the right-hand-side calls per run were (errors below
about 1e-6 N are at the reference's own level: DOP853 at 1e-12 and 1e-13
differ by up to 2.5e-6 N):

=========================================  ============  ===========
solver                                      trace error   RHS calls
=========================================  ============  ===========
RK45   rtol = atol = 1e-8,  max_step 0.01   1.0e-4 N      21,600
DOP853 rtol = atol = 1e-10                  1.7e-4 N      25,300
Radau  rtol = atol = 1e-8                   1.1e-5 N       5,000
BDF    rtol = atol = 1e-8                   4.0e-5 N       2,200
LSODA  rtol = atol = 1e-8,  max_step 0.01   3.0e-5 N       2,300
LSODA  rtol = atol = 1e-10, max_step 0.01   2.1e-7 N       2,900
LSODA  rtol = atol = 1e-10, unbounded       2.8e-7 N       2,100
=========================================  ============  ===========

so the default is LSODA with rtol = atol = 1e-10 and max_step = 0.01 s
(:data:`DEFAULT_SOLVER`).

Closed loop (Fig 3.21). The controller of Eq 3.1 switches: just after each
zero crossing of the force, B (Fc - G Fd) sign(Fd) falls below Imin, so
the commanded current drops to Imin for a short window and the filtered
current dips, before Imax returns. The windows last 0.55 ms with Section
4.3's square-wave gains and 5.5-9.6 ms in the square-wave trials 7-11; a
solver that happens to take no step inside a window never sees it. Over
every tracking run of the project (Section 4.3's three, the same with B
and G swapped, the 42 appendix trials; 10 s each), against LSODA at
rtol = atol = 1e-10 stepping at most 0.1 ms:

=========================================  ============  ===========
solver                                      trace error   RHS calls
=========================================  ============  ===========
RK45   rtol = atol = 1e-8,  max_step 0.01   4.0e-4 N      23,800
DOP853 rtol = atol = 1e-10                  3.4 N         30,200
Radau  rtol = atol = 1e-8                   3.4 N          8,600
BDF    rtol = atol = 1e-8                   3.4 N          3,300
LSODA  rtol = atol = 1e-8,  max_step 0.01   3.4 N          3,200
LSODA  rtol = atol = 1e-10, max_step 0.01   38 N           4,100
LSODA  rtol = atol = 1e-10, unbounded       9.4e-7 N       3,700
LSODA  rtol = atol = 1e-10, max_step 2e-3   3.4 N          8,300
LSODA  rtol = atol = 1e-10, max_step 1e-3   3.4 N         15,000
LSODA  rtol = atol = 1e-10, max_step 5e-4   2.6e-7 N      28,800
=========================================  ============  ===========

The 3.4 N rows step over the 0.55 ms window of Section 4.3's square-wave
run, the 38 N row over the windows of trials 7-11. Which solver happens to
land a step inside a window is luck (0.01 s catches the short window and
misses the long ones, 1 ms the reverse); only a step bound shorter than
every window guarantees it, so the loop is integrated with LSODA at
rtol = atol = 1e-10 and max_step = 0.5 ms (:data:`CLOSED_LOOP_SOLVER`),
seven times the calls. Locating the switching times instead (as Simulink's
zero-crossing detection does for its Sign and Saturation blocks) would
remove both the cost and the bound's dependence on the shortest window.
"""

from dataclasses import dataclass, field, replace
from typing import Mapping

import numpy as np
import control as ct
from scipy.integrate import solve_ivp

from blocks.sources import velocity_reversals
from mrdamper.fastpath import compile_system
from mrdamper.thesis import DURATION_S, EXCITATION


class SimulationError(RuntimeError):
    """A simulation that did not finish, or finished with non-finite values."""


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
        return {"method": self.method, "rtol": self.rtol, "atol": self.atol,
                "max_step": self.max_step}


DEFAULT_SOLVER = Solver()

#: For the force-tracking loop of Fig 3.21 (see the module docstring): the
#: same solver with steps of at most 0.5 ms, shorter than the shortest
#: window in which Eq 3.1 commands Imin in any of the project's runs.
CLOSED_LOOP_SOLVER = Solver(max_step=5e-4)

#: Breakpoints closer than this (s) are one breakpoint.
BREAKPOINT_TOLERANCE_S = 1e-9


@dataclass(frozen=True)
class Scenario:
    """What to simulate: inputs, excitation, duration, output times, solver.

    Parameters
    ----------
    name : str
        Identifies the run in results, traces and error messages.
    model : str
        Key of the damper diagram (``"bw"`` or ``"mbw"``), see
        :data:`diagrams.models.MODELS`.
    inputs : mapping
        Constant value of each named diagram input, e.g. ``{"i": 1.0}``.
    amplitude, omega : float
        Excitation x = amplitude sin(omega t) (m, rad/s).
    duration : float
        Simulated time (s), from t = 0.
    samples_per_second : int
        Output times: uniform, this many per second, both ends included.
    params : mapping
        Overrides of the diagram's parameters (Table 3.1 by default).
    edges : tuple of float
        Times of input discontinuities; the integration restarts there.
    solver : Solver
    waveform : str, optional
        For a force-tracking run (Fig 3.21), the desired force's waveform;
        None for the open-loop damper (Fig 3.11 or 3.19).
    """
    name: str
    model: str = "bw"
    inputs: Mapping[str, float] = field(default_factory=lambda: {"i": 0.0})
    amplitude: float = EXCITATION["X"]
    omega: float = EXCITATION["omega"]
    duration: float = DURATION_S
    samples_per_second: int = 1000
    params: Mapping[str, float] = field(default_factory=dict)
    edges: tuple = ()
    solver: Solver = DEFAULT_SOLVER
    waveform: str | None = None

    def system_params(self):
        """Parameters handed to the diagram: overrides plus the excitation."""
        return {**self.params, "X": self.amplitude, "omega": self.omega}

    def times(self):
        """The output times."""
        count = int(round(self.duration * self.samples_per_second)) + 1
        return np.linspace(0.0, self.duration, max(count, 2))

    def breakpoints(self):
        """Velocity reversals and input edges inside (0, duration), sorted."""
        points = np.concatenate([velocity_reversals(self.omega, self.duration),
                                 np.asarray(self.edges, dtype=float)])
        points = np.sort(points[(points > 0) & (points < self.duration)])
        # A jump at a reversal (the square and sawtooth desired forces jump
        # there) appears twice, a rounding error apart: keep one.
        distinct = np.diff(points, prepend=-np.inf) > BREAKPOINT_TOLERANCE_S
        return points[distinct]


def segments(scenario):
    """The integration segments of ``scenario``, between its breakpoints.

    Yields
    ------
    start, stop : float
        The segment; no solver step crosses either end.
    t_eval : ndarray
        The times the solver reports: ``start``, the output times inside
        and ``stop`` (so the next segment starts from the state at ``stop``).
    wanted : ndarray
        The output times of :meth:`Scenario.times` that this segment gives
        (each output time belongs to one segment; the last includes its end).
    """
    times = scenario.times()
    bounds = np.concatenate([[0.0], scenario.breakpoints(), [scenario.duration]])
    for k, (start, stop) in enumerate(zip(bounds[:-1], bounds[1:])):
        last = k == len(bounds) - 2
        inside = (times >= start) & ((times <= stop) if last else (times < stop))
        t_eval = np.unique(np.concatenate([[start], times[inside], [stop]]))
        yield start, stop, t_eval, times[inside]


def simulate(system, scenario, initial_state=None, fast=True):
    """Simulate ``system`` under ``scenario``.

    The integration runs segment by segment between the scenario's
    breakpoints (velocity reversals and input edges), each segment a
    ``scipy.integrate.solve_ivp`` from the state where the previous one
    ended, so no solver step crosses a reversal or an edge.

    With ``fast`` (the default) the diagram is compiled once by
    :func:`mrdamper.fastpath.compile_system` (each block evaluated once per
    right-hand-side call, parameters resolved once) and the outputs are
    evaluated at the output times only, after the integration. With
    ``fast=False`` each segment is a plain
    ``control.input_output_response`` of the interconnect, for comparison;
    both give the same states and outputs (``tests/test_fastpath.py``).

    Parameters
    ----------
    system : control.NonlinearIOSystem
        A diagram (or block) with named inputs, as in :mod:`diagrams`.
    scenario : Scenario
    initial_state : array_like, optional
        Defaults to all zeros (the damper at rest, z = 0, u = 0).
    fast : bool
        Compile the diagram (default) or run python-control's interconnect.

    Returns
    -------
    control.TimeResponseData
        Outputs, states and inputs at ``scenario.times()``, with the
        system's signal names.

    Raises
    ------
    SimulationError
        If the solver fails or any output or state is not finite.
    """
    unknown = set(scenario.inputs) - set(system.input_labels)
    if unknown:
        raise ValueError(f"scenario {scenario.name!r}: inputs {sorted(unknown)}"
                         f" are not inputs of {system.name}")
    u = np.array([float(scenario.inputs.get(label, 0.0))
                  for label in system.input_labels])
    state = (np.zeros(system.nstates) if initial_state is None
             else np.asarray(initial_state, dtype=float))
    solver = scenario.solver
    kwargs = {"rtol": solver.rtol, "atol": solver.atol,
              "max_step": solver.max_step}
    params = scenario.system_params()
    if fast:
        bound = compile_system(system).bind(params)
        bound.set_inputs(u)

    pieces = []
    for start, stop, t_eval, wanted in segments(scenario):
        try:
            with np.errstate(over="raise", invalid="raise", divide="raise"):
                if fast:
                    segment = solve_ivp(bound.rhs, (start, stop), state,
                                        method=solver.method, t_eval=t_eval,
                                        **kwargs)
                    if segment.status != 0:
                        raise RuntimeError("solve_ivp failed: "
                                           + segment.message)
                else:
                    segment = ct.input_output_response(
                        system, [start, stop], np.tile(u[:, None], (1, 2)),
                        state, params=params, t_eval=t_eval,
                        solve_ivp_method=solver.method,
                        solve_ivp_kwargs=kwargs)
        except (RuntimeError, FloatingPointError) as err:
            raise SimulationError(
                f"scenario {scenario.name!r}: {err} in [{start:g}, {stop:g}] s"
            ) from err
        if fast:
            keep = np.isin(segment.t, wanted)
            state = segment.y[:, -1]
            pieces.append((segment.t[keep], segment.y[:, keep]))
        else:
            keep = np.isin(segment.time, wanted)
            state = segment.states[:, -1]
            pieces.append((segment.time[keep], segment.states[:, keep],
                           segment.outputs[:, keep], segment.inputs[:, keep]))

    t, x, *rest = (np.concatenate(parts, axis=-1) for parts in zip(*pieces))
    if fast:
        _check_finite(scenario, "states", t, x)
        try:
            with np.errstate(over="raise", invalid="raise", divide="raise"):
                y = bound.outputs(t, x)
        except FloatingPointError as err:
            raise SimulationError(f"scenario {scenario.name!r}: {err} while "
                                  f"evaluating the outputs") from err
        w = np.tile(u[:, None], (1, len(t)))
    else:
        y, w = rest
    for what, values in (("outputs", y), ("states", x)):
        _check_finite(scenario, what, t, values)
    return ct.TimeResponseData(
        t, y, x, w, output_labels=system.output_labels,
        state_labels=system.state_labels, input_labels=system.input_labels,
        sysname=system.name, params=params, issiso=False,
        title=f"{scenario.name}: {system.name}")


def _check_finite(scenario, what, t, values):
    """SimulationError naming the first time where ``values`` is not finite."""
    if not np.all(np.isfinite(values)):
        bad = np.argwhere(~np.isfinite(values))[0]
        raise SimulationError(
            f"scenario {scenario.name!r}: non-finite {what} at t = "
            f"{t[bad[1]]:g} s")
