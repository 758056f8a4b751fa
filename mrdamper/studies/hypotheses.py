"""The set-up hypotheses of the forensics study
(:mod:`mrdamper.studies.forensics`), as data: what each says the Simulink
set-up would have had to be (:class:`Setup`, :class:`Reading`), its values
and the story that sets them, and which thesis numbers chose a value.

The values here are not the thesis's: each has its story beside it (the
thesis's own numbers are imported from :mod:`mrdamper.constants.thesis`).
Nothing here runs a model.
"""

from dataclasses import dataclass, field
from math import asin, exp, pi
from typing import Mapping

import numpy as np

from mrdamper.blocks.dynamics import saturated_peak
from mrdamper.constants.thesis import (BOUC_WEN, DESIRED_FORCE_AMPLITUDE_N,
                                       DISPLACEMENT_RANGE_M, DURATION_S,
                                       EXCITATION, TRACKING)
from mrdamper.engine.simulation import Solver

#: eta = 0.25 1/s: eta 2 pi = pi / 2, so a step of I from u = 0 gives
#: u(2 pi) = (1 - exp(-pi / 2)) I = 0.792 I, the ratio of Table 4.1's 0-4 A
#: slope to the equations' (the issue's lead; no unit of Table 3.1's
#: eta = 100 1/s gives it).
ETA_QUARTER = 0.25
#: eta read as 100 per minute (1/min), in 1/s.
ETA_PER_MINUTE = BOUC_WEN["eta"] / 60.0
#: eta = 100 read as a frequency in Hz where rad/s was meant (or the
#: reverse): 100 / (2 pi) 1/s.
ETA_HERTZ = BOUC_WEN["eta"] / (2 * pi)
#: The gain on the current that makes Table 4.1's 0-4 A slope: 1 - e^(-pi/2).
CURRENT_GAIN = 1 - exp(-pi / 2)
#: A value typed in kN (or kN s/m) and simulated as if in N.
KILO = 1000.0
#: Simulink's defaults for a variable-step model (Configuration Parameters,
#: Solver pane): ode45, relative tolerance 1e-3, absolute tolerance "auto"
#: (1e-6 to start), max step size "auto" = (StopTime - StartTime) / 50,
#: refine factor 1 (the logged points are the solver's steps).
SIMULINK_ODE45 = Solver("RK45", rtol=1e-3, atol=1e-6,
                        max_step=DURATION_S / 50)
#: Simulink's fixed-step "auto" size for a model with no discrete rates:
#: (StopTime - StartTime) / 50.
SIMULINK_FIXED_STEP_S = DURATION_S / 50
#: A hand-typed fixed step.
TYPED_FIXED_STEP_S = 1e-3
#: Tolerances so loose that the step-size controller accepts every step:
#: RK45 then steps at its max step, as Simulink's fixed-step ode5
#: (Dormand-Prince) does, but for the first steps after each restart (the
#: start, each velocity reversal), which grow tenfold from the initial
#: step to it.
ACCEPT_EVERY_STEP = 1e30
#: The Sine Wave's frequency read in Hz: 1 Hz = 2 pi rad/s.
ONE_HERTZ = 2 * pi
#: Periods of the steady-state run: eta = 0.25 1/s has settled to within
#: e^(-2 pi) = 0.2 % by the last one.
STEADY_PERIODS = 5


#: Where a peak is read: the whole run, its first period of the
#: excitation, or its last.
WINDOWS = ("run", "first_period", "last_period")


@dataclass(frozen=True)
class Reading:
    """How a peak is read off a run: the largest value over ``window`` (one
    of :data:`WINDOWS`), only where x lies in ``x_range`` (m) if given, on
    the output grid or, ``at_steps``, at the solver's steps only (as
    Simulink logs them with refine factor 1)."""
    window: str = "run"
    x_range: tuple | None = None
    at_steps: bool = False

    def __post_init__(self):
        if self.window not in WINDOWS:
            raise ValueError(f"window must be one of {WINDOWS}, got "
                             f"{self.window!r}")


#: Keys a :class:`Setup`'s ``loop`` may give (the desired force and the
#: limits of Eq 3.1; ``phase`` in rad).
LOOP_KEYS = ("amplitude", "period", "phase", "i_min", "i_max")


@dataclass(frozen=True)
class Setup:
    """What a hypothesis changes in every run.

    ``damper``: overrides of Table 3.1's Bouc-Wen column and of the
    excitation's ``X`` (m) and ``omega`` (rad/s); ``loop``: the desired
    force's ``amplitude`` (N), ``period`` (s), ``phase`` (rad) and Eq 3.1's
    ``i_min``, ``i_max`` (A) (by default
    :func:`mrdamper.diagrams.force_tracking.loop_params`'); ``duration``: the
    stop
    time (s); ``solver`` (None: the scenario's); ``backend``;
    ``u_start``: the filter starts at the commanded current (Table 4.1: I;
    the loop: Imax) rather than at 0; ``reading``: how a peak is read."""
    damper: Mapping = field(default_factory=dict)
    loop: Mapping = field(default_factory=dict)
    duration: float = DURATION_S
    solver: Solver | None = None
    backend: str | None = None
    u_start: bool = False
    reading: Reading = Reading()

    def __post_init__(self):
        unknown = set(self.loop) - set(LOOP_KEYS)
        if unknown:
            raise ValueError(f"loop keys {sorted(unknown)} unknown; "
                             f"allowed: {', '.join(LOOP_KEYS)}")
        if not np.isfinite(self.duration) or not self.duration > 0:
            raise ValueError(f"duration must be a finite number > 0 s, got "
                             f"{self.duration!r}")

    def run_key(self):
        """What decides the runs (not the reading): runs with equal keys
        are made once."""
        return (tuple(sorted(self.damper.items())),
                tuple(sorted(self.loop.items())), self.duration,
                self.solver, self.backend, self.u_start,
                self.reading.at_steps)


@dataclass(frozen=True)
class Hypothesis:
    """A named set-up story: ``family`` (filter, window, excitation,
    units, solver, tracking), the ``story`` of what the Simulink set-up
    would have been, its values in words (``parameters``), the keys of
    the :func:`thesis_numbers` that chose a value (``chosen_from``; empty
    when the story sets them), and its :class:`Setup`."""
    key: str
    family: str
    story: str
    parameters: str
    setup: Setup
    chosen_from: tuple = ()


SLOPE_ROWS = tuple(f"table_4_1/{c}A" for c in (1, 2, 3, 4))


def imax_for_peak(force_N, params=BOUC_WEN, velocity=1.0):
    """The constant current whose converged peak force (Eqs 2.1-2.3, on
    the saturated branch at peak ``velocity``) is ``force_N``: the peak is
    affine in the current."""
    low = saturated_peak(params, 0.0, velocity)
    return (force_N - low) / (saturated_peak(params, 1.0, velocity) - low)


def _time_to_reach(x, X=EXCITATION["X"], omega=EXCITATION["omega"]):
    """When x = X sin(omega t) first reaches ``x`` (s)."""
    return asin(x / X) / omega


STOP_AT_RANGE_S = _time_to_reach(DISPLACEMENT_RANGE_M[1])


def hypotheses():
    """Every hypothesis the study tests, the equations as written first."""
    eta_q = {"eta": ETA_QUARTER}
    steady = STEADY_PERIODS * 2 * pi / EXCITATION["omega"]
    x_range = DISPLACEMENT_RANGE_M[1]
    found = [
        Hypothesis("equations", "baseline",
                   "The equations as written, Table 3.1 in N, m, s, "
                   "x = sin t m, Simulink's default 10 s stop time, the "
                   "largest force of the run (the units and excitation "
                   "set by the 0 A row).",
                   "eta = 100 1/s", Setup(), ("table_4_1/0A",)),
        Hypothesis("eta_quarter", "filter",
                   "The filter rate typed as 0.25 1/s: within the 10 s run "
                   "the last velocity peak is at 2 pi, where u = 0.792 I.",
                   "eta = 0.25 1/s", Setup(damper=eta_q), SLOPE_ROWS),
        Hypothesis("eta_quarter_first_period", "window",
                   "eta = 0.25 1/s and the peak read over the first "
                   "period, t in [0, 2 pi] (the issue's reading).",
                   "eta = 0.25 1/s; window [0, 2 pi] s",
                   Setup(damper=eta_q, reading=Reading("first_period")),
                   SLOPE_ROWS),
        Hypothesis("eta_quarter_steady", "window",
                   "eta = 0.25 1/s, the peak read in steady state (the "
                   "last of five periods).",
                   "eta = 0.25 1/s; window [8 pi, 10 pi] s",
                   Setup(damper=eta_q, duration=steady,
                         reading=Reading("last_period")), SLOPE_ROWS),
        Hypothesis("eta_quarter_u_start", "filter",
                   "eta = 0.25 1/s with the filter's integrator starting at "
                   "the commanded current (Table 4.1: I; the loop, run 'for "
                   "maximum current only': Imax).",
                   "eta = 0.25 1/s; u(0) = I",
                   Setup(damper=eta_q, u_start=True), SLOPE_ROWS),
        Hypothesis("eta_per_minute", "filter",
                   "eta = 100 read per minute.",
                   f"eta = {ETA_PER_MINUTE:.4g} 1/s",
                   Setup(damper={"eta": ETA_PER_MINUTE})),
        Hypothesis("eta_hertz", "filter",
                   "eta = 100 read in Hz where rad/s was meant.",
                   f"eta = 100 / (2 pi) = {ETA_HERTZ:.4g} 1/s",
                   Setup(damper={"eta": ETA_HERTZ})),
        Hypothesis("current_gain", "units",
                   "A gain of 0.792 between the applied current and the "
                   "model's current (any story that scales the current: "
                   "alpha_b, c0b, k0b times 1 - e^(-pi/2)).",
                   "gain 1 - e^(-pi/2) = 0.7921",
                   Setup(damper={k: CURRENT_GAIN * BOUC_WEN[k]
                                 for k in ("alpha_b", "c0b", "k0b")}),
                   SLOPE_ROWS),
        Hypothesis("stop_at_range", "window",
                   "The run stopped where x = sin t reaches Section 4.2's "
                   "0.314 m, t = asin(0.314) s.",
                   f"stop time {STOP_AT_RANGE_S:.4g} s",
                   Setup(duration=STOP_AT_RANGE_S)),
        Hypothesis("stop_at_range_slow_filter", "window",
                   "The run stopped at x = 0.314 m with a filter slow "
                   "enough that u = 0.792 I there (eta T = pi / 2).",
                   f"stop time {STOP_AT_RANGE_S:.4g} s; eta = "
                   f"{pi / 2 / STOP_AT_RANGE_S:.4g} 1/s",
                   Setup(damper={"eta": pi / 2 / STOP_AT_RANGE_S},
                         duration=STOP_AT_RANGE_S), SLOPE_ROWS),
        Hypothesis("figure_x_range", "window",
                   "The peak read off Fig 4.4 within its displacement "
                   "range, 0 to 0.314 m.",
                   "x in [0, 0.314] m",
                   Setup(reading=Reading(x_range=(0.0, x_range)))),
        Hypothesis("amplitude_range", "excitation",
                   "Section 4.2's 0.314 m (pi / 10) is the amplitude: "
                   "x = 0.314 sin t m.",
                   "X = 0.314 m, omega = 1 rad/s",
                   Setup(damper={"X": x_range})),
        Hypothesis("amplitude_range_unit_velocity", "excitation",
                   "Amplitude 0.314 m with the frequency that keeps the "
                   "0 A row's peak velocity of 1 m/s.",
                   f"X = 0.314 m, omega = {1 / x_range:.4g} rad/s",
                   Setup(damper={"X": x_range, "omega": 1 / x_range}),
                   ("table_4_1/0A",)),
        Hypothesis("sine_in_hertz", "excitation",
                   "The Sine Wave's frequency 1 read in Hz.",
                   "X = 1 m, omega = 2 pi rad/s",
                   Setup(damper={"omega": ONE_HERTZ})),
    ]
    for key in ("alpha_a", "alpha_b", "c0a", "c0b", "k0a", "k0b"):
        found.append(Hypothesis(
            f"kilo_{key}", "units",
            f"{key} typed in kN units (Table 3.1's column) and simulated as "
            f"N: {key} 1000 times Table 3.1's.",
            f"{key} = {KILO * BOUC_WEN[key]:g}",
            Setup(damper={key: KILO * BOUC_WEN[key]})))
    found += [
        Hypothesis("simulink_ode45", "solver",
                   "Simulink's defaults: ode45, rtol 1e-3, atol 1e-6, max "
                   "step (t_end - t0) / 50, peaks read at the solver's "
                   "steps (refine factor 1).",
                   "RK45 1e-3 / 1e-6, max step 0.2 s, at steps",
                   Setup(solver=SIMULINK_ODE45,
                         reading=Reading(at_steps=True))),
        Hypothesis("ode5_auto_step", "solver",
                   "Fixed-step ode5 (Dormand-Prince) at Simulink's auto "
                   "step (t_end - t0) / 50.",
                   f"h = {SIMULINK_FIXED_STEP_S:g} s",
                   Setup(solver=Solver("RK45", rtol=ACCEPT_EVERY_STEP,
                                       atol=ACCEPT_EVERY_STEP,
                                       max_step=SIMULINK_FIXED_STEP_S))),
        Hypothesis("ode5_typed_step", "solver",
                   "Fixed-step ode5 (Dormand-Prince) at a typed 1 ms.",
                   f"h = {TYPED_FIXED_STEP_S:g} s",
                   Setup(solver=Solver("RK45", rtol=ACCEPT_EVERY_STEP,
                                       atol=ACCEPT_EVERY_STEP,
                                       max_step=TYPED_FIXED_STEP_S))),
        Hypothesis("desired_phase_zero", "tracking",
                   "The desired force's source at Simulink's default "
                   "phase 0, not sign-matched to the velocity.",
                   "phase 0", Setup(loop={"phase": 0.0})),
        Hypothesis("desired_in_hertz", "tracking",
                   "The desired force's frequency 1 read in Hz: period 1 s.",
                   "period 1 s", Setup(loop={"period": 1.0})),
        Hypothesis("imax_950", "tracking",
                   "Imax the current whose converged peak is Section 4.3's "
                   "'approximately 950N' for maximum current.",
                   f"Imax = {imax_for_peak(DESIRED_FORCE_AMPLITUDE_N):.4g} A",
                   Setup(loop={"i_max": imax_for_peak(
                       DESIRED_FORCE_AMPLITUDE_N)})),
        Hypothesis("desired_amplitude_948", "tracking",
                   "The desired force's amplitude 948 N, the square "
                   "wave's printed peak.",
                   f"amplitude {TRACKING['square']['desired_peak_N']:g} N",
                   Setup(loop={"amplitude":
                               TRACKING["square"]["desired_peak_N"]}),
                   ("tracking/square/desired",)),
    ]
    return found
