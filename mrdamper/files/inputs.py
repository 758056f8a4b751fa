"""The inputs of a run as a user gives them, as data a :class:`Scenario`
carries: the excitation (the thesis's sine, a sum of sines, a triangle, a
recorded motion) and a commanded current that changes in time (steps, a
recorded profile). :func:`mrdamper.engine.runs.diagram_for` turns them into the
source blocks of :mod:`mrdamper.blocks.sources` that replace the Sine Wave of
Figs 3.11 and 3.19 or drive the current input; being data, they travel to
worker processes with the scenario.

A recorded motion or current is read by :func:`read_signals`: a CSV file
(units in the header converted to SI) or a MAT file's variables. The motion is played back by the
cubic spline through its samples; a commanded current is held between its
samples (zero-order hold, as Simulink's From Workspace without
interpolation or a DAC holds it) unless ``hold="linear"``.
"""

import math
from dataclasses import dataclass


import numpy as np

from mrdamper.blocks.sources import (sampled_signals, sine_excitation, steps,
                                     sum_of_sines_excitation,
                                     triangle_excitation)
from mrdamper.constants.errors import InputError
from mrdamper.constants.choices import CURRENT_HOLDS
from mrdamper.files.measured import is_published_record
from mrdamper.files.recordings import Recording, read_csv
from mrdamper.constants.thesis import RATED_CURRENT_A, STROKE_M
from mrdamper.engine.simulation import SAMPLES_PER_PERIOD

#: The shapes of excitation.
KINDS = ("sine", "triangle", "motion")

@dataclass(frozen=True, eq=False)
class Excitation:
    """The piston motion x(t), xdot(t).

    Parameters
    ----------
    kind : str
        ``"sine"``: x = sum_k X_k sin(omega_k t + phi_k) (one term: the
        thesis's Sine Wave); ``"triangle"``: a triangle wave of peak X and
        angular frequency omega (one term); ``"motion"``: ``recording``.
    amplitudes, omegas, phases : tuple of float
        X_k (m), omega_k (rad/s), phi_k (rad, default 0).
    recording : mrdamper.files.recordings.Recording
        For ``"motion"``: ``x`` (m) and ``xdot`` (m/s) at times ``t`` (s).
    """
    kind: str = "sine"
    amplitudes: tuple = (1.0,)
    omegas: tuple = (1.0,)
    phases: tuple = ()
    recording: Recording = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise InputError(f"excitation kind must be one of {KINDS}, got "
                             f"{self.kind!r}")
        if self.kind == "motion":
            if self.recording is None:
                raise InputError("a motion excitation needs a recording")
            return
        count = len(self.amplitudes)
        if count < 1 or len(self.omegas) != count or (
                self.phases and len(self.phases) != count):
            raise InputError("the excitation needs as many amplitudes as "
                             "angular frequencies (and phases, if given), "
                             "at least one")
        if self.kind == "triangle" and count != 1:
            raise InputError("a triangle excitation has one amplitude and "
                             "one angular frequency")

    def source(self):
        """The source block of x and xdot."""
        if self.kind == "motion":
            r = self.recording
            return sampled_signals(r.t, [r.signals["x"], r.signals["xdot"]],
                                   ["x", "xdot"], cubic=("x", "xdot"),
                                   name="motion")
        if self.kind == "triangle":
            return triangle_excitation({"X": self.amplitudes[0],
                                        "omega": self.omegas[0]})
        if len(self.amplitudes) == 1 and not any(self.phases):
            return sine_excitation({"X": self.amplitudes[0],
                                    "omega": self.omegas[0]})
        return sum_of_sines_excitation(self.amplitudes, self.omegas,
                                       self.phases or None)

    def fastest_hz(self):
        """The highest frequency the output must resolve (Hz): the fastest
        component, or for a recording its sampling rate / 200."""
        if self.kind == "motion":
            t = self.recording.t
            return (len(t) - 1) / (t[-1] - t[0]) / SAMPLES_PER_PERIOD
        return max(self.omegas) / (2 * math.pi)

    def period(self):
        """The period of the first (or only) component (s); None for a
        recording."""
        return None if self.kind == "motion" else 2 * math.pi / self.omegas[0]

    def peak_displacement(self):
        """The largest |x| (m) the excitation can reach."""
        if self.kind == "motion":
            return float(np.max(np.abs(self.recording.signals["x"])))
        return float(sum(abs(a) for a in self.amplitudes))


def read_motion(path, motion_filter="smoothing"):
    """An :class:`Excitation` from a CSV file with columns ``t`` (s), ``x``
    (m) and optionally ``xdot`` (m/s; else derived from x by
    ``motion_filter``, :func:`mrdamper.files.velocity.velocity_of`, and
    the recording's ``notes`` say how, with a warning if the velocity
    reverses more often than x turns); or the displacement and velocity of
    a measured record (:func:`mrdamper.files.measured.is_published_record`,
    read by :func:`mrdamper.files.measured.read_measured`: time rebuilt, in
    SI). Samples before t = 0 are not played: a note says so."""
    if is_published_record(path):
        from mrdamper.files.measured import read_measured
        record = read_measured(str(path))
        return Excitation("motion", recording=Recording(
            record.t, {"x": record.x, "xdot": record.xdot}, record.source,
            {"x": "m", "xdot": "m/s"}))
    recording = read_signals(
        path, required=("t", "x"), optional=("xdot",), min_samples=4,
        purpose="a motion", limits={"x": (-STROKE_M, STROKE_M, (
            f"the damper's stroke, +-{STROKE_M:g} m"))})
    signals = dict(recording.signals)
    notes = []
    if "xdot" not in signals:
        from mrdamper.files.velocity import velocity_of
        derived = velocity_of(recording.t, signals["x"], motion_filter)
        signals["xdot"] = derived.xdot
        notes.append(derived.describe(recording.source))
        if derived.warning:
            notes.append(f"warning: {recording.source}: {derived.warning}")
    before = int(np.count_nonzero(recording.t < 0))
    if before:
        notes.append(f"warning: {recording.source}: its first {before} "
                     f"samples, from t = {recording.t[0]:g} s, are before "
                     f"t = 0 and are not played")
    return Excitation("motion", recording=Recording(
        recording.t, signals, recording.source, recording.units,
        tuple(notes)))


@dataclass(frozen=True, eq=False)
class Current:
    """A commanded current i(t) that changes in time.

    Parameters
    ----------
    times, values : tuple of float
        Samples (s, A): with ``hold="zoh"`` i(t) = values[k] from times[k]
        until the next time (a step at each sample where the value
        changes); with ``"linear"``, interpolated between samples. Before
        the first time and after the last, the nearest sample's value.
    hold : str
        ``"zoh"``, ``"linear"`` or ``"cubic"`` (the cubic spline, for a
        command measured as an analog signal).
    recorded : bool
        A recorded profile (a file), which must cover the run, rather than
        steps typed as ``--current``.
    """
    times: tuple
    values: tuple
    hold: str = "zoh"
    recorded: bool = False

    def __post_init__(self):
        if self.hold not in CURRENT_HOLDS:
            raise InputError(f"current hold must be one of {CURRENT_HOLDS}, got "
                             f"{self.hold!r}")

    @classmethod
    def from_steps(cls, pairs):
        """From ``((time, value), ...)``, as ``--current 0@0,2@1.5`` gives."""
        return cls(tuple(t for t, _ in pairs), tuple(v for _, v in pairs))

    def source(self):
        """The source block of ``i``."""
        if self.hold == "zoh" or len(self.times) < 4:
            return steps(self.times, self.values, signal="i", name="current")
        return sampled_signals(self.times, [self.values], ["i"],
                               cubic=("i",) if self.hold == "cubic" else (),
                               name="current")


def read_current(path, hold="zoh"):
    """A :class:`Current` from a CSV file with columns ``t`` (s) and ``i``
    (A), or ``t`` and ``v`` (V, a driver's command voltage, for parameters
    fitted to one: :func:`command_unit_of`); or the command of a measured
    record
    (:func:`mrdamper.files.measured.is_published_record`:
    clipped to the driver's range, played back by the cubic spline as
    :data:`mrdamper.constants.choices.MEASURED_COMMAND_HOLD` says; its
    unit is :func:`command_unit_of`'s)."""
    if is_published_record(path):
        from mrdamper.constants.choices import MEASURED_COMMAND_HOLD
        from mrdamper.files.measured import read_measured
        record = read_measured(str(path))
        return Current(tuple(record.t.tolist()),
                       tuple(record.command.tolist()), MEASURED_COMMAND_HOLD,
                       recorded=True)
    from mrdamper.constants.units import COMMAND_RANGES
    signal = "v" if command_unit_of(path) == "V" else "i"
    low, high = COMMAND_RANGES["V" if signal == "v" else "A"]
    what = ("the driver's command voltage" if signal == "v"
            else "the damper's rated current")
    recording = read_signals(
        path, required=("t", signal), min_samples=1,
        purpose="a current profile",
        limits={signal: (low, high, f"{what}, {low:g}-{high:g} "
                                    f"{'V' if signal == 'v' else 'A'}")})
    return Current(tuple(recording.t.tolist()),
                   tuple(recording.signals[signal].tolist()), hold,
                   recorded=True)


def read_signals(path, required, optional=(), **checks):
    """The signals of a motion or a current profile, from a CSV file with
    units in its header (:func:`mrdamper.files.recordings.read_csv`) or a
    MAT file's variables named as the signals
    (:func:`mrdamper.files.sources.read_mat_recording`), told apart by
    the file's first bytes; ``checks`` are read_csv's."""
    from mrdamper.files.readers.mat import is_mat_file
    if is_mat_file(path):
        from mrdamper.files.sources import read_mat_recording
        return read_mat_recording(path, required, optional, **checks)
    return read_csv(path, required, optional, **checks)


def command_unit_of(path):
    """The unit of a current profile's command: a published record's (its
    ``Y`` column, a driver voltage, :data:`mrdamper.constants.records.
    DYKE_COLUMNS`); V for a CSV whose header names a command voltage ``v``
    and no current ``i``; else A."""
    if is_published_record(path):
        from mrdamper.constants.records import COMMAND_UNIT
        return COMMAND_UNIT
    from mrdamper.files.measured import header_names
    names = header_names(path)
    return "V" if "v" in names and "i" not in names else "A"


def check_stroke(excitation, stroke=STROKE_M):
    """A message if ``excitation`` goes beyond the damper's stroke, else
    None."""
    peak = excitation.peak_displacement()
    if peak > stroke:
        return (f"the excitation reaches |x| = {peak:g} m, beyond the "
                f"damper's stroke of +-{stroke:g} m")
    return None
