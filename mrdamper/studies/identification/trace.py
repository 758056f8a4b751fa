"""The trace an identification fits: samples of x, xdot, i and F."""

from dataclasses import dataclass, field, replace

import numpy as np

from mrdamper.diagrams.recorded import (CURRENT_HOLDS, DEFAULT_CURRENT_HOLD,
                                        recorded_damper)
from mrdamper.files.recordings import (Recording, RecordingError, check_times,
                                       read_csv)
from mrdamper.engine.runs import DAMPERS
from mrdamper.engine.simulation import Scenario, Solver, simulate
from mrdamper.constants.thesis import CURRENT_MAX_A, CURRENT_MIN_A

#: Fewest samples a trace may have.
MIN_SAMPLES = 50

#: Solver of the fitting runs: LSODA at rtol = 1e-8, atol = 1e-10 and the
#: project's step bound. On a 10 s, 0-5 A multi-sine trace at 1 kHz
#: (:func:`rich_excitation`) it moves the force by at most 2e-5 N (bw) and
#: 3e-5 N (mbw) from the default solver's (rtol = atol = 1e-10), and
#: costs 0.17 s and 0.31 s a run (measured).
FIT_SOLVER = Solver("LSODA", rtol=1e-8, atol=1e-10, max_step=0.01)

#: Solver of the fitting runs on a measured record: the compiled
#: integrator's Dormand-Prince 5(4) at rtol = 1e-7, atol = 1e-9 (m, m/s,
#: V). On the 52,000 training samples of ranran_50 with Spencer et al.'s
#: parameters it moves the force by at most about 0.3 N from rtol = 1e-10
#: (against a model error of tens of N), and costs about a third of
#: :data:`FIT_SOLVER`'s run there (which the compiled backend runs at rtol
#: 1e-10): see docs/evidence.md,
#: section "Identification on a measured record".
MEASURED_SOLVER = Solver("RK45", rtol=1e-7, atol=1e-9, max_step=0.01)



#: An identification's bad trace is a bad recording.
TraceError = RecordingError

#: The currents a trace may command (A): the damper's rated range.
CURRENT_RANGE_A = (CURRENT_MIN_A, CURRENT_MAX_A)

#: How :data:`CURRENT_RANGE_A` is named in messages.
CURRENT_RANGE_TEXT = (f"the damper's rated current, {CURRENT_MIN_A:g} to "
                      f"{CURRENT_MAX_A:g} A")


@dataclass(frozen=True)
class TraceRun(Scenario):
    """A run over a trace, with output on the trace's own sample times
    (from 0 at the first sample), not on a uniform grid: a sampling jitter
    then enters nothing."""
    sample_times: np.ndarray = field(default=None, compare=False)

    def times(self):
        return self.sample_times


@dataclass(frozen=True, eq=False)
class Trace:
    """A recorded (or simulated) trace to identify from.

    Attributes
    ----------
    t : ndarray
        Sample times (s), uniformly spaced and increasing.
    x, xdot : ndarray
        Piston displacement (m) and velocity (m/s).
    i : ndarray
        Commanded current (A), inside :data:`CURRENT_RANGE_A`.
    F : ndarray
        Measured force (N).
    source : str
        Where it came from, for messages.
    current_hold : str
        How the current is played back between samples
        (:data:`mrdamper.diagrams.recorded.CURRENT_HOLDS`): held (``"zoh"``,
        the
        default) or joined linearly.
    valid : ndarray of bool, optional
        The samples a fit may use (a measured record's saturated force and
        a window's run-in left out); None: all.
    command_unit : str
        The command's unit: ``"A"`` (a commanded current, the thesis's
        i) or ``"V"`` (a driver voltage, Spencer et al. 1997's v; the
        models then take u as the filtered voltage).
    """
    t: np.ndarray
    x: np.ndarray
    xdot: np.ndarray
    i: np.ndarray
    F: np.ndarray
    source: str = "trace"
    current_hold: str = DEFAULT_CURRENT_HOLD
    valid: np.ndarray = None
    command_unit: str = "A"

    @classmethod
    def from_measured(cls, record, current_hold=DEFAULT_CURRENT_HOLD):
        """The trace of a :class:`mrdamper.files.measured.Measured` record
        (or window of one): its x, xdot, command and force, the fit on its
        ``valid`` samples only."""
        trace = cls.from_arrays(record.t, record.x, record.command, record.F,
                                record.xdot, record.source, current_hold)
        return replace(trace, valid=np.asarray(record.valid, dtype=bool),
                       command_unit=record.command_unit)

    def head(self, seconds):
        """The trace's first ``seconds`` (the whole trace if shorter): what
        the global stages of a long trace rank their starts on
        (:data:`mrdamper.studies.identification.search.SEED_DURATION_S`)."""
        count = int(np.searchsorted(self.t, self.t[0] + seconds, "right"))
        if count >= len(self.t) or count < MIN_SAMPLES:
            return self
        cut = slice(0, count)
        return replace(self, t=self.t[cut], x=self.x[cut],
                       xdot=self.xdot[cut], i=self.i[cut], F=self.F[cut],
                       valid=None if self.valid is None else self.valid[cut])

    def scored(self):
        """Index of the samples a fit uses (:attr:`valid`)."""
        if self.valid is None:
            return slice(None)
        return np.flatnonzero(self.valid)

    @property
    def fitted_F(self):
        """The measured force on the samples a fit uses."""
        return self.F[self.scored()]
    @classmethod
    def from_arrays(cls, t, x, i, F, xdot=None, source="trace",
                    current_hold=DEFAULT_CURRENT_HOLD):
        """A checked trace; ``xdot`` is derived from ``x``
        (``numpy.gradient``, second order) when not given; ``i`` may be a
        number (a constant current).

        Raises
        ------
        TraceError
            Naming the sample and signal at fault.
        """
        if current_hold not in CURRENT_HOLDS:
            raise ValueError(f"current_hold must be one of {CURRENT_HOLDS}, "
                             f"got {current_hold!r}")
        if np.ndim(i) == 0:
            i = np.full(np.shape(t), float(i))
        columns = {"t": t, "x": x, "i": i, "F": F}
        if xdot is not None:
            columns["xdot"] = xdot
        arrays = {k: np.asarray(v, dtype=float).reshape(-1)
                  for k, v in columns.items()}
        count = len(arrays["t"])
        for name, values in arrays.items():
            if len(values) != count:
                raise TraceError(f"{source}: column {name!r} has "
                                 f"{len(values)} samples, 't' has {count}")
            bad = np.flatnonzero(~np.isfinite(values))
            if len(bad):
                raise TraceError(f"{source}: sample {bad[0]}, column "
                                 f"{name!r}: {values[bad[0]]!r} is not a "
                                 f"finite number")
        low, high = CURRENT_RANGE_A
        bad = np.flatnonzero((arrays["i"] < low) | (arrays["i"] > high))
        if len(bad):
            raise TraceError(f"{source}: sample {bad[0]}, column 'i': "
                             f"{arrays['i'][bad[0]]:g} A is outside "
                             f"{CURRENT_RANGE_TEXT}")
        check_times(arrays["t"], source, lambda k: f"sample {k}", MIN_SAMPLES,
                    uniform=True, purpose="identification")
        if "xdot" not in arrays:
            arrays["xdot"] = np.gradient(arrays["x"], arrays["t"],
                                         edge_order=2)
        return cls(arrays["t"], arrays["x"], arrays["xdot"], arrays["i"],
                   arrays["F"], source, current_hold)

    @property
    def duration(self):
        return float(self.t[-1] - self.t[0])

    def signals(self):
        """The recorded inputs of the damper, by signal name; the
        acceleration ``xddot`` is the velocity's derivative
        (``numpy.gradient``, second order), for the models that switch on
        its sign (:mod:`mrdamper.diagrams.reviewed`)."""
        return {"i": self.i, "x": self.x, "xdot": self.xdot,
                "xddot": np.gradient(self.xdot, self.t, edge_order=2)}

    def scenario(self, solver=FIT_SOLVER, name=None):
        """The :class:`TraceRun` over this trace: output times on the
        trace's samples (from 0 at the first sample). The playback declares
        its own restarts (the velocity's sign changes, every jump of the
        current)."""
        count = len(self.t)
        return TraceRun(name or f"identify/{self.source}",
                        duration=self.duration,
                        samples_per_second=(count - 1) / self.duration,
                        solver=solver, sample_times=self.t - self.t[0])

    def diagram(self, model, params=None):
        """The damper ``model`` driven by this trace's x, xdot and i (the
        current played back as :attr:`current_hold` says)."""
        return self.driving(DAMPERS[model](params))

    def driving(self, damper):
        """Any ``damper`` diagram (inputs i, x, xdot, and xddot where it
        takes it) driven by this trace's signals."""
        return recorded_damper(damper, Recording(
            self.t - self.t[0], self.signals(), self.source),
            current_hold=self.current_hold)

    def currents(self):
        """(lowest, highest) command of the trace (in
        :attr:`command_unit`)."""
        return float(np.min(self.i)), float(np.max(self.i))

    def constant_current(self):
        """The current's value if it never changes, else None."""
        low, high = float(np.min(self.i)), float(np.max(self.i))
        return low if high - low <= 1e-9 * max(1.0, abs(high)) else None

    def parts(self):
        """The traces run one by one, each from rest: this one."""
        return (self,)


@dataclass(frozen=True, eq=False)
class Traces(Trace):
    """Several records fitted with one parameter set (``identify --csv A
    --csv B``): each is run from rest on its own (:meth:`parts`) and their
    scored samples are fitted together, in order. As a :class:`Trace` it
    holds the records' samples end to end, for what a fit reads of them
    all (the force, the stroke, the commands); it is never run as one."""
    members: tuple = ()

    @classmethod
    def of(cls, traces):
        """The :class:`Traces` of ``traces`` (at least two, one command
        unit and one playback of the command)."""
        traces = tuple(traces)
        for name in ("command_unit", "current_hold"):
            values = {getattr(t, name) for t in traces}
            if len(values) > 1:
                raise TraceError(f"the records differ in {name} ("
                                 f"{', '.join(sorted(values))}): fit "
                                 f"records of one damper and command")
        def joined(name):
            return np.concatenate([getattr(t, name) for t in traces])
        valid = np.concatenate([np.ones(len(t.t), bool) if t.valid is None
                                else t.valid for t in traces])
        return cls(joined("t"), joined("x"), joined("xdot"), joined("i"),
                   joined("F"), " + ".join(t.source for t in traces),
                   traces[0].current_hold, valid, traces[0].command_unit,
                   traces)

    def parts(self):
        return self.members

    @property
    def duration(self):
        return float(sum(t.duration for t in self.members))

    def head(self, seconds):
        """The first record's first ``seconds``: what a global stage ranks
        its starts on."""
        return self.members[0].head(seconds)

    def scenario(self, solver=FIT_SOLVER, name=None):
        raise TypeError("several records run one by one: see parts()")

    def diagram(self, model, params=None):
        raise TypeError("several records run one by one: see parts()")




#: Columns a CSV trace must have; ``xdot`` is optional.
CSV_COLUMNS = ("t", "x", "i", "F")


def _current_hint(names):
    """What to say when a trace has no column ``i``."""
    if {"u", "z"} <= set(names):
        return ("this looks like simulate's output, whose u is the filtered "
                "current, not the commanded one: give the commanded current "
                "with --current A (the --current of that run), or name the "
                "column to use with --current-column NAME (e.g. "
                "--current-column u)")
    return ("name the column of the commanded current with --current-column "
            "NAME, or give a constant current with --current A")


def read_trace(path, current_column=None, current=None,
               current_hold=DEFAULT_CURRENT_HOLD):
    """Read a CSV trace (:func:`mrdamper.files.recordings.read_csv`): a header
    row naming at least the columns ``t, x, i, F`` (optionally ``xdot``;
    others are ignored; units in the headers, ``t [s]``, ``F (N)``), then
    one uniformly sampled row per sample (a jitter of the sample times
    passes, :data:`mrdamper.files.recordings.UNIFORM_STEP_TOLERANCE`, and the
    fit runs on the recorded times). A UTF-8 byte-order mark, ``;`` or tab
    separators (with a decimal comma) are read.

    Parameters
    ----------
    path : path-like
    current_column : str, optional
        The header name of the commanded current's column, where it is not
        ``i``.
    current : float, optional
        A constant commanded current (A), for a trace without one.
    current_hold : str
        :attr:`Trace.current_hold`.

    Raises
    ------
    TraceError
        One line naming the file and the row (data rows counted from 1,
        with the file's line number) or the column at fault; a current
        outside :data:`CURRENT_RANGE_A` is one.
    """
    if current_column is not None and current is not None:
        raise ValueError("give current_column or current, not both")
    required = CSV_COLUMNS if current is None else ("t", "x", "F")
    columns = {"i": current_column} if current_column is not None else {}
    recording = read_csv(path, required, optional=("xdot",), columns=columns,
                         min_samples=MIN_SAMPLES, uniform=True,
                         purpose="identification",
                         limits={"i": (*CURRENT_RANGE_A, CURRENT_RANGE_TEXT)},
                         hints={"i": _current_hint})
    columns = recording.signals
    i = columns["i"] if current is None else float(current)
    return Trace.from_arrays(recording.t, columns["x"], i, columns["F"],
                             columns.get("xdot"), recording.source,
                             current_hold)


def simulated_trace(model, signals, params=None, noise_N=0.0, seed=0,
                    solver=None, source=None,
                    current_hold=DEFAULT_CURRENT_HOLD, backend=None):
    """A trace made by the project's own model: ``signals`` (``t``, ``x``,
    ``xdot``, ``i``) drive the damper diagram with ``params`` (Table 3.1's
    column by default), plus white Gaussian force noise of ``noise_N`` N
    RMS; the current played back as ``current_hold`` says
    (:attr:`Trace.current_hold`); run on ``backend``
    (:class:`mrdamper.engine.simulation.Scenario`).

    Returns
    -------
    Trace
    """
    name = source or f"simulated {model}"
    t = np.asarray(signals["t"], dtype=float)
    clean = Trace.from_arrays(t, signals["x"], signals["i"],
                              np.zeros_like(t), signals["xdot"], name,
                              current_hold)
    scenario = replace(clean.scenario(solver or Solver(), name=name),
                       backend=backend)
    response = simulate(clean.diagram(model, params), scenario)
    force = np.array(response.outputs["F"], dtype=float)
    if noise_N:
        force = force + np.random.default_rng(seed).normal(0.0, noise_N,
                                                           len(force))
    return Trace(clean.t, clean.x, clean.xdot, clean.i, force, name,
                 current_hold)


