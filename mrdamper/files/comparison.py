"""Comparing a run with a reference as Simulink Data Inspector (SDI) does.

The rules, SDI's (see the README, "Against Simulink"):

- The reference is the baseline. Both signals are aligned on the union of
  their time vectors, over the time both cover, by linear interpolation.
- The tolerance at each aligned point is max(abs_tol, rel_tol |ref(t)|).
  With a time tolerance tau the band at t is the envelope of the
  reference's band over [t - tau, t + tau]: from the lowest ref - tol to
  the highest ref + tol there.
- A signal is within tolerance when every aligned point lies in the band.

Defaults: rel_tol 1e-3, abs_tol 1e-3 times the reference's largest |value|
for that signal, time_tol 0.

Before that, and beyond SDI:

- each reference signal is converted to the run's unit of it
  (:data:`mrdamper.constants.units.UNIT_CONVERSIONS`: kN, mm, mA, ...),
  and a unit of another quantity is refused;
- times of the two grids within :data:`TIME_ULPS` units in the last place
  of each other are one time (the reference's), so that k/1000 and
  k * 0.001 do not double the aligned points;
- a reference that covers less than ``min_coverage`` of the run's time is
  out, with that reason, whatever its differences.
"""

from dataclasses import asdict, dataclass
from typing import Mapping

import numpy as np

from mrdamper.constants.errors import InputError
from mrdamper.constants.units import SIGNALS, UNIT_CONVERSIONS, unit_key

#: Default relative tolerance, and the absolute tolerance as a fraction of
#: the reference's peak |value|.
REL_TOL = 1e-3
ABS_TOL_OF_PEAK = 1e-3

#: The share of the run's time a reference must cover to be judged.
MIN_COVERAGE = 0.9

#: Times of the two grids this many units in the last place apart are one.
TIME_ULPS = 4


@dataclass(frozen=True, eq=False)
class Signal:
    """One sampled signal: ``values`` at non-decreasing times ``t`` (s).

    ``unit`` is its unit as given (``""`` if none), ``source`` where it
    came from, for messages (file and variable)."""
    name: str
    t: np.ndarray
    values: np.ndarray
    unit: str = ""
    source: str = ""


@dataclass(frozen=True)
class Tolerances:
    """The tolerances of a comparison.

    ``abs_tol`` is one number for every signal, a mapping from our
    signal's name to its own (each in the signal's unit), or None; a
    signal it does not name gets the default, 1e-3 of its reference's peak
    |value|. ``min_coverage`` is the share of the run's time a reference
    must cover (:data:`MIN_COVERAGE`)."""
    abs_tol: float | Mapping | None = None
    rel_tol: float = REL_TOL
    time_tol: float = 0.0
    min_coverage: float = MIN_COVERAGE

    def absolute(self, reference, name=None):
        """The absolute tolerance for ``reference`` (a :class:`Signal`)
        compared with our signal ``name`` (the reference's name if
        None)."""
        given = self.abs_tol
        if isinstance(given, Mapping):
            given = given.get(reference.name if name is None else name)
        if given is not None:
            return float(given)
        return ABS_TOL_OF_PEAK * float(np.max(np.abs(reference.values)))

    def given(self):
        """The absolute tolerance in a few words: ``1e-3 of each peak``,
        ``3``, ``F=3,x=0.0001``."""
        if self.abs_tol is None:
            return f"{ABS_TOL_OF_PEAK:g} of each peak"
        if isinstance(self.abs_tol, Mapping):
            return ",".join(f"{k}={v:g}" for k, v in self.abs_tol.items())
        return f"{self.abs_tol:g}"

    def rule(self):
        """How the absolute tolerance was set, for ``compare.json``."""
        if self.abs_tol is None:
            return (f"{ABS_TOL_OF_PEAK:g} times the reference's peak "
                    f"|value|, per signal")
        if isinstance(self.abs_tol, Mapping):
            return (", ".join(f"{k} {v:g}" for k, v in self.abs_tol.items())
                    + f" as given; any other signal {ABS_TOL_OF_PEAK:g} "
                      f"times its reference's peak |value|")
        return "as given"


def in_unit(reference, unit):
    """``reference`` (a :class:`Signal`) with its values in ``unit`` (the
    run's unit of the signal, :data:`mrdamper.constants.units.SIGNALS`);
    a reference with no unit is taken to be in it, and one of a signal
    whose unit we do not know (``unit`` empty) is left as it is.

    Raises
    ------
    InputError
        A unit :data:`mrdamper.constants.units.UNIT_CONVERSIONS` does not
        know, or one of another quantity.
    """
    factor = unit_factor(reference.unit, unit,
                         reference.source or reference.name)
    if factor is None:
        return reference
    return Signal(reference.name, reference.t, reference.values * factor,
                  unit, f"{reference.source} (converted from {reference.unit})"
                  if reference.source else reference.source)


def unit_factor(theirs, unit, where):
    """The factor from a signal in ``theirs`` (a file's or an FMU's unit)
    to the run's ``unit`` of it, or None when there is nothing to convert
    (no unit given, the same one, a signal whose unit we do not know).

    Raises
    ------
    InputError
        A unit :data:`mrdamper.constants.units.UNIT_CONVERSIONS` does not
        know, or one of another quantity, named with ``where``.
    """
    given, ours = unit_key(theirs), unit_key(unit)
    if (given == "-" or given == ours or not str(unit).strip()
            or ours not in UNIT_CONVERSIONS):
        return None
    same = sorted(k for k, (base, _) in UNIT_CONVERSIONS.items()
                  if base == UNIT_CONVERSIONS[ours][0])
    if given not in UNIT_CONVERSIONS:
        raise InputError(
            f"{where}: unit {theirs!r} is not one compare converts; "
            f"the run's signal is in {unit} (accepted: {', '.join(same)})")
    base, factor = UNIT_CONVERSIONS[given]
    base_ours, factor_ours = UNIT_CONVERSIONS[ours]
    if base != base_ours:
        raise InputError(
            f"{where}: unit {theirs!r} is not a unit of the run's "
            f"signal, which is in {unit} (accepted: {', '.join(same)})")
    return factor / factor_ours


def aligned_times(reference_t, our_t):
    """The union of two time grids, a time of ``our_t`` within
    :data:`TIME_ULPS` units in the last place of one of ``reference_t``
    dropped for it."""
    if len(reference_t) == 0 or len(our_t) == 0:
        return np.union1d(reference_t, our_t)
    k = np.searchsorted(reference_t, our_t)
    below = reference_t[np.clip(k - 1, 0, len(reference_t) - 1)]
    above = reference_t[np.clip(k, 0, len(reference_t) - 1)]
    nearest = np.minimum(np.abs(our_t - below), np.abs(our_t - above))
    same = nearest <= TIME_ULPS * np.spacing(np.abs(our_t))
    return np.union1d(reference_t, our_t[~same])


@dataclass(frozen=True)
class SignalComparison:
    """The verdict on one signal and where it stands.

    ``window`` is the time both cover, ``points`` the aligned points in
    it; ``max_abs_difference`` at ``time_of_max``; ``first_violation_time``
    None when within; ``fraction_out`` of the points outside the band;
    ``rms_difference`` over the aligned points; ``covers`` the share of
    our run's time the window covers; ``reason`` why it is out although
    every point is in the band (a reference that covers too little of the
    run), else None."""
    name: str
    reference_name: str
    status: str
    max_abs_difference: float
    time_of_max: float
    first_violation_time: float | None
    fraction_out: float
    rms_difference: float
    window: tuple
    points: int
    abs_tol: float
    covers: float
    reason: str | None = None

    def as_dict(self):
        return asdict(self)


@dataclass(frozen=True, eq=False)
class Aligned:
    """Both signals on the aligned times, and the band."""
    t: np.ndarray
    reference: np.ndarray
    ours: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    @property
    def inside(self):
        return (self.ours >= self.lower) & (self.ours <= self.upper)


def _range_extreme(values, lo, hi, reduce):
    """``reduce`` (np.maximum or np.minimum) of ``values[lo[k]:hi[k]]`` for
    every k, by a sparse table (each range non-empty)."""
    table = [values]
    span = 1
    while 2 * span <= len(values):
        previous = table[-1]
        table.append(reduce(previous[:-span], previous[span:]))
        span *= 2
    length = hi - lo
    level = np.floor(np.log2(np.maximum(length, 1))).astype(int)
    out = np.empty(len(lo))
    for k in np.unique(level):
        rows = level == k
        width = 1 << k
        out[rows] = reduce(table[k][lo[rows]], table[k][hi[rows] - width])
    return out


def common_window(reference, start, stop):
    """The time (start, stop) that ``reference`` shares with a run from
    ``start`` to ``stop``.

    Raises
    ------
    InputError
        If they share none.
    """
    low, high = max(reference.t[0], start), min(reference.t[-1], stop)
    if not high > low:
        raise InputError(
            f"{reference.source or reference.name}: no time in common with "
            f"the run (reference {reference.t[0]:g} to {reference.t[-1]:g} s,"
            f" run {start:g} to {stop:g} s)")
    return low, high


def align(reference, ours, tolerances):
    """:class:`Aligned` of two :class:`Signal`: the union of their times
    inside the time both cover, the band of ``tolerances`` around the
    reference.

    Raises
    ------
    InputError
        If the signals share no time.
    """
    start, stop = common_window(reference, ours.t[0], ours.t[-1])
    times = aligned_times(reference.t, ours.t)
    t = np.unique(np.concatenate(
        [[start], times[(times > start) & (times < stop)], [stop]]))
    ref = np.interp(t, reference.t, reference.values)
    mine = np.interp(t, ours.t, ours.values)
    abs_tol = tolerances.absolute(reference, ours.name)
    tol = np.maximum(abs_tol, tolerances.rel_tol * np.abs(ref))
    upper, lower = ref + tol, ref - tol
    tau = tolerances.time_tol
    if tau > 0:
        # the band of the reference over [t - tau, t + tau]: its samples
        # inside, and its (interpolated) values at both ends
        grid = np.union1d(reference.t, t)
        ref_grid = np.interp(grid, reference.t, reference.values)
        tol_grid = np.maximum(abs_tol, tolerances.rel_tol * np.abs(ref_grid))
        up, low = ref_grid + tol_grid, ref_grid - tol_grid
        lo = np.searchsorted(grid, t - tau, side="left")
        hi = np.searchsorted(grid, t + tau, side="right")
        ends = np.concatenate([t - tau, t + tau])
        end_up = np.interp(ends, grid, up).reshape(2, -1)
        end_low = np.interp(ends, grid, low).reshape(2, -1)
        inside = hi > lo
        upper = np.max(end_up, axis=0)
        lower = np.min(end_low, axis=0)
        upper[inside] = np.maximum(
            upper[inside], _range_extreme(up, lo[inside], hi[inside],
                                          np.maximum))
        lower[inside] = np.minimum(
            lower[inside], _range_extreme(low, lo[inside], hi[inside],
                                          np.minimum))
    return Aligned(t, ref, mine, lower, upper)


def compare_signal(reference, ours, tolerances=Tolerances(), aligned=None):
    """Compare ``ours`` (a :class:`Signal` of the run) with ``reference``
    by SDI's rules (on ``aligned``, their :func:`align`, if given); a
    :class:`SignalComparison`. A reference covering less than
    ``tolerances.min_coverage`` of the run is out, with the reason."""
    if aligned is None:
        aligned = align(reference, ours, tolerances)
    difference = aligned.ours - aligned.reference
    worst = int(np.argmax(np.abs(difference)))
    inside = aligned.inside
    out = np.flatnonzero(~inside)
    span = ours.t[-1] - ours.t[0]
    covers = (float((aligned.t[-1] - aligned.t[0]) / span) if span > 0
              else 1.0)
    reason = None
    if covers < tolerances.min_coverage:
        reason = (f"the reference covers {100 * covers:.3g} % of the run's "
                  f"time, less than --min-coverage "
                  f"{100 * tolerances.min_coverage:g} %")
    return SignalComparison(
        name=ours.name, reference_name=reference.name,
        status="within" if inside.all() and reason is None else "out",
        max_abs_difference=float(abs(difference[worst])),
        time_of_max=float(aligned.t[worst]),
        first_violation_time=float(aligned.t[out[0]]) if len(out) else None,
        fraction_out=float(len(out) / len(aligned.t)),
        rms_difference=float(np.sqrt(np.mean(difference ** 2))),
        window=(float(aligned.t[0]), float(aligned.t[-1])),
        points=len(aligned.t),
        abs_tol=float(tolerances.absolute(reference, ours.name)),
        covers=covers, reason=reason)


def match(ours, references, mapping=None):
    """Pairs (our name, reference :class:`Signal`) to compare: by
    ``mapping`` (our name -> the reference's name) where given, else by
    name, case-insensitively. Reference signals with no counterpart are
    left out.

    Raises
    ------
    InputError
        If a mapped name is missing on either side, or nothing matches.
    """
    mapping = dict(mapping or {})
    by_name = {}
    for signal in references:
        by_name.setdefault(signal.name.lower(), signal)
    ours_lower = {name.lower(): name for name in ours}
    pairs = []
    for mine, theirs in mapping.items():
        if mine not in ours:
            raise InputError(f"argument --map: {mine!r} is not a signal of "
                             f"the run (it has {', '.join(ours)})")
        if theirs.lower() not in by_name:
            raise InputError(
                f"argument --map: {theirs!r} is not a signal of the "
                f"reference (it has {', '.join(s.name for s in references)})")
        pairs.append((mine, by_name[theirs.lower()]))
    mapped = {theirs.lower() for theirs in mapping.values()}
    for key, signal in by_name.items():
        if key in mapped or key not in ours_lower:
            continue
        if ours_lower[key] in mapping:
            continue
        pairs.append((ours_lower[key], signal))
    if not pairs:
        unnamed = all(s.name.startswith("col") for s in references)
        raise InputError(
            f"no signal of the reference ({', '.join(s.name for s in references)})"
            f" matches one of the run ({', '.join(ours)}); name them with "
            f"--map OURS=THEIRS"
            + (", or an Array export's columns with --columns t,x,F"
               if unnamed else ""))
    order = {name: k for k, name in enumerate(ours)}
    return sorted(pairs, key=lambda pair: order[pair[0]])


@dataclass(frozen=True, eq=False)
class Compared:
    """One matched signal: its verdict, the aligned values and band, and
    both signals as read."""
    result: SignalComparison
    aligned: Aligned
    reference: Signal
    ours: Signal


@dataclass(frozen=True, eq=False)
class Comparison:
    """A run against a reference file: every matched signal."""
    reference: str
    run: str
    tolerances: Tolerances
    signals: tuple

    @property
    def status(self):
        """``"within"`` when every matched signal is, else ``"out"``."""
        return ("within" if all(c.result.status == "within"
                                for c in self.signals) else "out")

    def as_json(self):
        """``compare.json``'s content."""
        return {"status": self.status, "reference": self.reference,
                "run": self.run,
                "tolerances": {
                    "abs_tol": (dict(self.tolerances.abs_tol)
                                if isinstance(self.tolerances.abs_tol,
                                              Mapping)
                                else self.tolerances.abs_tol),
                    "abs_tol_rule": self.tolerances.rule(),
                    "rel_tol": self.tolerances.rel_tol,
                    "time_tol": self.tolerances.time_tol,
                    "min_coverage": self.tolerances.min_coverage},
                "signals": [c.result.as_dict() for c in self.signals]}


def check_abs_tol(abs_tol, names):
    """Refuse an absolute tolerance that names a signal not compared, or
    one number for several signals (each has its own unit).

    Raises
    ------
    InputError
        Naming ``--abs-tol``.
    """
    if isinstance(abs_tol, Mapping):
        unknown = [k for k in abs_tol if k not in names]
        if unknown:
            raise InputError(
                f"argument --abs-tol: {unknown[0]!r} is not a signal "
                f"compared (they are {', '.join(names)})")
    elif abs_tol is not None and len(names) > 1:
        raise InputError(
            f"argument --abs-tol: one number for {len(names)} signals in "
            f"their own units ({', '.join(names)}); give one per signal, "
            f"e.g. --abs-tol {names[0]}={abs_tol:g},{names[1]}=...")


def planned(names, references, tolerances=Tolerances(), mapping=None,
            span=None):
    """The pairs (our name, reference :class:`Signal` in our unit) a run
    with signals ``names`` over the time ``span`` (start, stop) s
    compares (:func:`match`, :func:`in_unit`), after checking the
    tolerances against them; known before the run, so that a bad request
    is refused before any work.

    Raises
    ------
    InputError
        As :func:`match`, :func:`in_unit` and :func:`check_abs_tol`; a
        reference with no time in ``span``.
    """
    pairs = match(list(names), references, mapping)
    check_abs_tol(tolerances.abs_tol, [name for name, _ in pairs])
    for _, theirs in pairs if span is not None else ():
        common_window(theirs, *span)
    return [(name, in_unit(theirs, SIGNALS.get(name, ("", ""))[1]))
            for name, theirs in pairs]


def compare(run_signals, references, tolerances=Tolerances(), mapping=None,
            reference="reference", run="run"):
    """Compare the run's signals (name -> :class:`Signal`) with the
    ``references`` (a list of :class:`Signal`) they match, in our units
    (:func:`planned`); a :class:`Comparison`."""
    signals = []
    for name, theirs in planned(list(run_signals), references, tolerances,
                                mapping):
        ours = run_signals[name]
        aligned = align(theirs, ours, tolerances)
        signals.append(Compared(
            compare_signal(theirs, ours, tolerances, aligned), aligned,
            theirs, ours))
    return Comparison(reference, run, tolerances, tuple(signals))


def run_signals(response):
    """Every signal of a run (a ``control.TimeResponseData``), as
    :class:`Signal`, to compare with references."""
    from mrdamper.engine.simulation import signal_values
    outputs = list(response.output_labels or ())
    names = outputs + [s for s in (response.input_labels or ())
                       if s not in outputs]
    return {name: Signal(name, response.time, signal_values(response, name),
                         SIGNALS.get(name, ("", ""))[1], "the run")
            for name in names}
