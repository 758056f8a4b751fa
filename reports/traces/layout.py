"""The layout of the project's Rerun recordings
(:mod:`mrdamper.reports.traces`): what a run to log is (:class:`Run`), a view of runs (:class:`View`), what
was logged where (:class:`Traces`), the entity paths of a run's series and
2D curves, and the scale and margins of a 2D view, which the writer
(:mod:`.writer`) and the blueprint (:mod:`.blueprint`) share."""

from dataclasses import dataclass, field

import numpy as np
import rerun as rr

from mrdamper.constants.units import SIGNALS as SIGNAL_UNITS
from mrdamper.engine.simulation import signal_values
from mrdamper.reports.styles import PALETTE


#: Name of the time index (a duration, seconds from the start of a run).
TIMELINE = "time"

#: Signals logged when a run has them: name -> (description, unit).
SIGNALS = SIGNAL_UNITS


#: Colour of the desired force, the reference every actual force is read
#: against.
DESIRED_COLOUR = (160, 160, 160)

#: Height of a force-velocity or force-displacement view relative to its
#: width.
XY_ASPECT = 0.6


@dataclass(frozen=True)
class Run:
    """A simulated run to log.

    Parameters
    ----------
    name : str
        The scenario's name, e.g. ``table_4_1/current_3A``; the run's entity
        paths start with it.
    label : str
        Short name in legends, e.g. ``3 A`` or ``BW``.
    response : control.TimeResponseData
        The simulation result.
    colour : tuple of int
        RGB of the run's series.
    extent : dict, optional
        Signal -> its largest magnitude, where ``response`` does not hold
        the whole run (a streamed one).
    colours : dict, optional
        Signal -> RGB, for the signals drawn in another colour than the
        run's (a ride's road and wheel beside its body).
    ranges : dict, optional
        Signal -> (lowest, highest) value, where ``response`` does not hold
        the whole run.
    """
    name: str
    label: str
    response: object
    colour: tuple = PALETTE[0]
    extent: dict = None
    colours: dict = None
    ranges: dict = None
    study: str = ""
    signals: dict = None

    def table(self):
        """The run's signals: name -> (description, unit); the project's
        (:data:`SIGNALS`) unless the run names its own."""
        return SIGNALS if self.signals is None else self.signals

    def end(self):
        """The run's last time (s); None if not known."""
        if self.extent is not None:
            end = self.extent.get("end")
            return None if end is None else float(end)
        return float(self.response.time[-1])

    def has(self, signal):
        """Whether the run has ``signal``."""
        if self.extent is not None:
            return signal in self.extent
        return signal_values(self.response, signal) is not None

    def peak(self, signal):
        """The largest |value| of ``signal`` over the run."""
        if self.extent is not None:
            return self.extent[signal]
        return float(np.max(np.abs(signal_values(self.response, signal))))

    def bounds(self, signal):
        """The lowest and highest value of ``signal`` over the run."""
        if self.ranges is not None:
            return self.ranges[signal]
        values = signal_values(self.response, signal)
        return float(np.min(values)), float(np.max(values))


@dataclass(frozen=True)
class View:
    """One view of the blueprint, usually one thesis figure.

    ``abscissa`` is ``"t"`` (a time-series view of ``ordinates``) or a
    signal name, ``"xdot"`` or ``"x"`` (the force against it, as 2D
    curves). ``runs`` are the runs' names.
    """
    title: str
    abscissa: str
    runs: tuple
    ordinates: tuple = ("F",)
    group: str = ""


@dataclass
class Traces:
    """What :func:`write_traces` logged: entity path -> signal arrays, for
    callers and tests that want to know where a signal went; ``lost``, why
    the viewers did not receive it all (None when they did, or there were
    none)."""
    series: dict = field(default_factory=dict)
    curves: dict = field(default_factory=dict)
    lost: str = None


def entity_path(run_name, leaf):
    """``/<run name>/<leaf>``, each part escaped as Rerun needs."""
    parts = [p for p in run_name.split("/") if p] + [leaf]
    return "/" + "/".join(rr.escape_entity_path_part(p) for p in parts)


def curve_path(run_name, abscissa, ordinate="F"):
    """Entity of the 2D curve ``ordinate`` against ``abscissa``."""
    return entity_path(run_name, f"{ordinate}_vs_{abscissa}")


def axes_path(run_name, abscissa):
    """Entity of the axes of the 2D view whose first run is ``run_name``:
    beside its curves, not under them (a reader of a curve's parts reads
    only the curve)."""
    return entity_path(run_name, f"axes_F_vs_{abscissa}")


def series_name(run, signal):
    """Legend entry of a series, e.g. ``3 A: F (N)``."""
    unit = run.table()[signal][1]
    return f"{run.label}: {signal}" + ("" if unit == "-" else f" ({unit})")


def xy_extent(runs, view):
    """Largest |abscissa| and |F| of a 2D view's runs."""
    span = max(r.peak(view.abscissa) for r in runs)
    force = max(r.peak("F") for r in runs)
    return float(span) or 1.0, float(force) or 1.0


def xy_scale(runs, view):
    """Force-axis scale of a 2D view: the largest force maps to
    XY_ASPECT times the largest abscissa magnitude."""
    span, force = xy_extent(runs, view)
    return XY_ASPECT * span / force


#: The view's bounds beyond the frame, as a share of the frame's half
#: width and height: room for the tick labels left of and below it.
FRAME_MARGIN = {"left": 0.34, "right": 0.06, "bottom": 0.26, "top": 0.08}


def signal_table(runs):
    """Every signal of ``runs``' tables, in order: name -> (description,
    unit)."""
    table = {}
    for run in runs:
        for name, entry in run.table().items():
            table.setdefault(name, entry)
    return table
