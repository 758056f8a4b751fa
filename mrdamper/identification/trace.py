"""The trace an identification fits: samples of x, xdot, i and F."""

from dataclasses import dataclass

import numpy as np

from diagrams.recorded import recorded_damper
from mrdamper.recordings import (Recording, RecordingError, check_times,
                                 read_csv)
from mrdamper.runs import DAMPERS
from mrdamper.simulation import Scenario, Solver, simulate

#: Fewest samples a trace may have.
MIN_SAMPLES = 50

#: Solver of the fitting runs: LSODA at rtol = 1e-8, atol = 1e-10 and the
#: project's step bound. On a 10 s, 0-5 A multi-sine trace at 1 kHz
#: (:func:`rich_excitation`) it moves the force by at most 2e-5 N (bw) and
#: 3e-5 N (mbw) from the default solver's (rtol = atol = 1e-10), and
#: costs 0.17 s and 0.31 s a run (measured).
FIT_SOLVER = Solver("LSODA", rtol=1e-8, atol=1e-10, max_step=0.01)



#: An identification's bad trace is a bad recording.
TraceError = RecordingError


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
        Commanded current (A).
    F : ndarray
        Measured force (N).
    source : str
        Where it came from, for messages.
    """
    t: np.ndarray
    x: np.ndarray
    xdot: np.ndarray
    i: np.ndarray
    F: np.ndarray
    source: str = "trace"

    @classmethod
    def from_arrays(cls, t, x, i, F, xdot=None, source="trace"):
        """A checked trace; ``xdot`` is derived from ``x``
        (``numpy.gradient``, second order) when not given.

        Raises
        ------
        TraceError
            Naming the sample and signal at fault.
        """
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
        check_times(arrays["t"], source, lambda k: f"sample {k}", MIN_SAMPLES,
                    uniform=True, purpose="identification")
        if "xdot" not in arrays:
            arrays["xdot"] = np.gradient(arrays["x"], arrays["t"],
                                         edge_order=2)
        return cls(arrays["t"], arrays["x"], arrays["xdot"], arrays["i"],
                   arrays["F"], source)

    @property
    def duration(self):
        return float(self.t[-1] - self.t[0])

    def signals(self):
        """The recorded inputs of the damper, by signal name."""
        return {"i": self.i, "x": self.x, "xdot": self.xdot}

    def scenario(self, solver=FIT_SOLVER, name=None):
        """The :class:`mrdamper.simulation.Scenario` of a run over this
        trace: output times on the trace's samples (from 0 at the first
        sample). The playback declares its own restarts (the velocity's
        sign changes, the ends of every jump of the current)."""
        count = len(self.t)
        return Scenario(name or f"identify/{self.source}",
                        duration=self.duration,
                        samples_per_second=(count - 1) / self.duration,
                        solver=solver)

    def diagram(self, model, params=None):
        """The damper ``model`` driven by this trace's x, xdot and i."""
        return recorded_damper(DAMPERS[model](params), Recording(
            self.t - self.t[0], self.signals(), self.source))

    def constant_current(self):
        """The current's value if it never changes, else None."""
        low, high = float(np.min(self.i)), float(np.max(self.i))
        return low if high - low <= 1e-9 * max(1.0, abs(high)) else None




#: Columns a CSV trace must have; ``xdot`` is optional.
CSV_COLUMNS = ("t", "x", "i", "F")


def read_trace(path):
    """Read a CSV trace (:func:`mrdamper.recordings.read_csv`): a header
    row naming at least the columns ``t, x, i, F`` (optionally ``xdot``;
    others are ignored), then one uniformly sampled row per sample.

    Raises
    ------
    TraceError
        One line naming the file and the row (data rows counted from 1,
        with the file's line number) or the column at fault.
    """
    recording = read_csv(path, CSV_COLUMNS, optional=("xdot",),
                         min_samples=MIN_SAMPLES, uniform=True,
                         purpose="identification")
    columns = recording.signals
    return Trace.from_arrays(recording.t, columns["x"], columns["i"],
                             columns["F"], columns.get("xdot"),
                             recording.source)


def simulated_trace(model, signals, params=None, noise_N=0.0, seed=0,
                    solver=None, source=None):
    """A trace made by the project's own model: ``signals`` (``t``, ``x``,
    ``xdot``, ``i``) drive the damper diagram with ``params`` (Table 3.1's
    column by default), plus white Gaussian force noise of ``noise_N`` N
    RMS.

    Returns
    -------
    Trace
    """
    name = source or f"simulated {model}"
    t = np.asarray(signals["t"], dtype=float)
    clean = Trace.from_arrays(t, signals["x"], signals["i"],
                              np.zeros_like(t), signals["xdot"], name)
    scenario = clean.scenario(solver or Solver(), name=name)
    response = simulate(clean.diagram(model, params), scenario)
    force = response.outputs["F"]
    if noise_N:
        force = force + np.random.default_rng(seed).normal(0.0, noise_N,
                                                           len(force))
    return Trace(clean.t, clean.x, clean.xdot, clean.i, force, name)


