"""What both backends share about a run's restarts
(:mod:`mrdamper.engine.simulation` on SciPy, :mod:`mrdamper.engine.backends` on compiled
code): the integration segments between restarts, the located crossings'
bookkeeping and the latches of switches (:class:`Watched`; the Python
backend's events, :class:`ZeroCrossings`), how a latched switch changes
state (:class:`Switching`), the chattering rule (:data:`CHATTER_RULES`),
the value of a signal on its level, and the errors a failed run raises."""

import collections
from dataclasses import dataclass
from math import isfinite
from typing import NamedTuple

import numpy as np

from mrdamper.engine.discontinuities import TIME_TOLERANCE_S


class SimulationError(RuntimeError):
    """A simulation that did not finish, or finished with non-finite values."""


class Chattering(SimulationError):
    """A located crossing that chatters (:data:`CHATTER_RULES`): a sliding
    mode, the switch driving its signal straight back across its level.
    One line, naming the crossing, the simulated time, the rate and how
    to go on (:class:`Switching`)."""

    def __init__(self, message, crossing, count, span, time):
        super().__init__(message)
        self.crossing, self.count, self.span, self.time = (crossing, count,
                                                           span, time)

    def __reduce__(self):
        return type(self), (str(self), self.crossing, self.count, self.span,
                            self.time)


#: Chattering: ``count`` located crossings of one signal through one
#: level within ``window`` seconds of simulated time, for any of these
#: (count, window) pairs. The first catches a sliding mode at its start:
#: 100 crossings within 1 ms is a mean rate of 100 kHz, ten times the
#: fastest sample rate of a controller of an MR damper (1 kHz in Dyke et
#: al. 1996, at most some 10 kHz on a real one), and a thousand times the
#: bandwidth of the project's damper (the current filter of Eq 2.4, eta =
#: 100 1/s), so no legitimate run switches so fast, and 100 crossings are
#: enough to tell a rate from a coincidence of a few (a signal that
#: touches its level twice at one instant). A hard switch that slides
#: reaches it within microseconds of simulated time and some hundred
#: restarts, well before a run could seem to hang. The second catches a
#: slower chatter that lasts: 10,000 crossings within 1 s, where a
#: legitimate run crosses at most some hundreds of times a second (the
#: quarter car of issue 13 on a rough road, with a law switching on three
#: velocities and the force: about 150 a second).
CHATTER_RULES = ((100, 1e-3), (10_000, 1.0))
#: The longest rule's count (kept for callers that name it).
MAX_ZERO_CROSSINGS = max(count for count, _ in CHATTER_RULES)
CHATTER_WINDOW_S = max(window for _, window in CHATTER_RULES)


#: What an event function gives for a signal exactly on its level (see
#: :meth:`ZeroCrossings.events`).
ON_THE_LEVEL = 1e-300


@dataclass(frozen=True)
class Switching:
    """How a latched switch (a :class:`blocks.Crossing` with a ``latch``)
    changes state, the option that goes through a sliding mode as a
    sampled or real controller does, where the exact switch chatters.

    Parameters
    ----------
    band : float
        Switching hysteresis, in the switching signal's units: the latch
        turns on where the signal rises through its level + ``band`` and
        off where it falls through level - ``band`` (0: at the level).
    dwell : float
        Minimum dwell time (s): after a switch the signal's crossings are
        not acted on for ``dwell`` (e.g. the controller's sample time); at
        its end the switch takes the side the signal is then on (0: none).

    With either, every crossing of a latched signal through its own
    level that the latch does not act on at once is located and counted
    (the run's notes: :meth:`Watched.notes`).
    """
    band: float = 0.0
    dwell: float = 0.0

    def __post_init__(self):
        for name in ("band", "dwell"):
            value = getattr(self, name)
            if not (isfinite(value) and value >= 0.0):
                raise ValueError(f"switching {name} must be a finite number "
                                 f">= 0, got {value!r}")

    @property
    def active(self):
        """Whether it holds switches at all."""
        return self.band > 0.0 or self.dwell > 0.0

    def describe(self):
        parts = ([f"hysteresis band {self.band:g}"] if self.band else []) + (
            [f"dwell {_duration(self.dwell)}"] if self.dwell else [])
        return " and ".join(parts) or "exact switching"


NO_SWITCHING = Switching()

#: How to go on from chattering, named in its message.
HOW_TO_GO_ON = ("to go through it as a sampled or real controller would, "
                "give the switch a hysteresis band or a minimum dwell time "
                "(Scenario(switching=Switching(band=..., dwell=...)); on "
                "the command line --switch-band, --switch-dwell)")


def _duration(seconds):
    """A span of simulated time in s, ms, us or ns."""
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6),
                        ("ns", 1e-9)):
        if abs(seconds) >= scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds:.3g} s"


class Watched:
    """The located crossings' bookkeeping, the same on both backends: the
    direction each is watched in, the times of its last crossings, and
    the latches (see :class:`blocks.Crossing`).

    Each crossing is watched in both directions until it first fires, then
    only in the direction opposite to its last crossing (so a restart on
    it does not find it again). A latched one is watched through the
    level its latch turns at next (the level, or level -+ the band of
    :class:`Switching`), in that direction, and not at all during a dwell
    time; :meth:`begin` (before every solve) and :meth:`switch` (after
    every located crossing) set the latch in the state.

    ``crossings`` are the :class:`mrdamper.engine.discontinuities.
    LocatedCrossing` s (their latches, and the held copies that count
    what a band or dwell holds), ``probe(t, x)`` the watched signals'
    values there.
    """

    def __init__(self, levels, names, crossings=None, switching=None,
                 probe=None):
        self.base = [float(v) for v in levels]
        self.levels = list(self.base)
        self.names = list(names)
        n = len(self.base)
        crossings = list(crossings) if crossings is not None else [None] * n
        self.latches = [getattr(c, "latch", None) for c in crossings]
        self.held = [bool(getattr(c, "held", False)) for c in crossings]
        # the switch each held copy counts for: the latched crossing of the
        # same signal and level
        self.twin = {}
        for h, c in enumerate(crossings):
            if self.held[h]:
                self.twin[h] = next(
                    j for j, d in enumerate(crossings)
                    if not self.held[j] and d.latch == c.latch
                    and d.level == c.level and d.combo == c.combo)
        self.switching = switching or NO_SWITCHING
        self.probe = probe
        self.directions = [0.0] * n
        self.count = 0
        self.times = [collections.deque(maxlen=MAX_ZERO_CROSSINGS)
                      for _ in range(n)]
        self.last, self.last_time = None, None
        self.until = [-np.inf] * n
        self.switches, self.holds = [0] * n, [0] * n
        self.started = False

    @property
    def recent(self):
        """The times of the last crossings of the one that fired last."""
        return (self.times[self.last] if self.last is not None
                else collections.deque())

    def crossed(self, j, t, before=None):
        """Crossing ``j`` fired at time ``t``. ``before`` is its signal
        minus its level at the start of the solve that found it, needed
        the first time only (the direction to watch next is its sign)."""
        if self.directions[j] == 0.0:
            self.directions[j] = float(np.sign(before or ON_THE_LEVEL))
        else:
            self.directions[j] = -self.directions[j]
        self.count += 1
        self.times[j].append(t)
        self.last, self.last_time = j, t

    def _latched(self):
        return [j for j, latch in enumerate(self.latches)
                if latch is not None and not self.held[j]]

    def begin(self, t0, state):
        """Before a solve from ``(t0, state)``: the latches set (at the
        first solve from the signals' sides; at the end of a dwell time to
        the side the signal is on, a switch), and the levels and
        directions watched. Returns ``(state, stop)``: the state with the
        latches set, and the end of a dwell time begun here, or None."""
        latched = self._latched()
        if not latched:
            return state, None
        state = np.array(state, dtype=float)
        values = None
        stop = None
        band, dwell = self.switching.band, self.switching.dwell
        for j in latched:
            latch = self.latches[j]
            dwelling = t0 < self.until[j] - TIME_TOLERANCE_S
            if not self.started or (not dwelling
                                    and self.until[j] > -np.inf):
                if values is None:
                    values = np.asarray(self.probe(t0, state), dtype=float)
                v = values[j] - self.base[j]
                on = state[latch] > 0.5
                if not self.started:
                    state[latch] = 1.0 if v > 0.0 else 0.0
                elif (v < -band) if on else (v > band):
                    # the dwell's end: the side the signal is now on
                    state[latch] = 0.0 if on else 1.0
                    self.switches[j] += 1
                    if dwell:
                        self.until[j] = t0 + dwell
                        stop = t0 + dwell
                        dwelling = True
                        self._reset_held(j, state)
                if not dwelling:
                    self.until[j] = -np.inf
            on = state[latch] > 0.5
            if dwelling:
                self.levels[j], self.directions[j] = np.inf, 0.0
            else:
                self.levels[j] = self.base[j] + (-band if on else band)
                self.directions[j] = -1.0 if on else 1.0
        for h, j in self.twin.items():
            dwelling = t0 < self.until[j] - TIME_TOLERANCE_S
            self.levels[h] = (self.base[h] if band > 0.0 or dwelling
                              else np.inf)
            if not self.started:
                self._reset_held(j, state)
        self.started = True
        return state, stop

    def _reset_held(self, j, state):
        on = state[self.latches[j]] > 0.5
        for h, twin in self.twin.items():
            if twin == j:
                self.directions[h] = -1.0 if on else 1.0

    def switch(self, t, state):
        """After the located crossing that fired last (:attr:`last`), at
        ``(t, state)``: a latched one turns its latch (and begins a dwell
        time, whose end is returned as a stop), a held one is counted.
        Returns ``(state, stop or None)``."""
        j = self.last
        if j is None:
            return state, None
        if self.held[j]:
            self.holds[self.twin[j]] += 1
            return state, None
        latch = self.latches[j]
        if latch is None:
            return state, None
        state = np.array(state, dtype=float)
        state[latch] = 0.0 if state[latch] > 0.5 else 1.0
        self.switches[j] += 1
        self._reset_held(j, state)
        if self.switching.dwell:
            self.until[j] = t + self.switching.dwell
            return state, self.until[j]
        return state, None

    def chattering(self):
        """The (count, span) of the first of :data:`CHATTER_RULES` the
        last crossing's recent times break, else None."""
        if self.last is None:
            return None
        times = self.times[self.last]
        for count, window in CHATTER_RULES:
            if len(times) >= count:
                span = times[-1] - times[-count]
                if span < window:
                    return count, span
        return None

    def chatter_error(self, scenario_name, t):
        """The :class:`Chattering` of the crossing that fired last."""
        count, span = self.chattering()
        j = self.last
        name = self.names[j]
        if self.latches[j] is None and not self.held[j]:
            hint = (f"; its block switches inside its kernel, so a band or "
                    f"dwell cannot hold it: declare the switch's latch "
                    f"(blocks.Crossing(..., latch=...)) to go through it as "
                    f"a sampled or real controller would")
        elif self.switching.active:
            hint = (f"; with {self.switching.describe()}: widen the band or "
                    f"lengthen the dwell")
        else:
            hint = "; " + HOW_TO_GO_ON
        return Chattering(
            f"scenario {scenario_name!r}: chattering: {count} crossings of "
            f"{name} in {_duration(span)}, by t = {t:.10g} s (a sliding "
            f"mode: the switch drives its signal straight back across its "
            f"level){hint}", name, count, span, t)

    def notes(self):
        """What the latches did, a line each, for the run's notes: the
        switches made and, under a band or dwell, the crossings of the
        level held (not switched on at once)."""
        lines = []
        for j in self._latched():
            line = f"{self.names[j]}: {self.switches[j]} switches"
            if self.switching.active:
                line += (f" under {self.switching.describe()}; "
                         f"{self.holds[j]} crossings of the level held "
                         f"(not switched on at once)")
            lines.append(line)
        return lines

    def stuck(self, t0):
        """Why a solve restarted at ``t0`` could not take a step, when
        ``t0`` is the last crossing's time: the switch there drives its
        signal straight back across the level (a sliding mode), else
        ""."""
        if self.last is None or self.last_time is None or abs(
                self.last_time - t0) > TIME_TOLERANCE_S:
            return ""
        return (f", just after the crossing of {self.names[self.last]} at "
                f"t = {self.last_time:.10g} s: the switch there drives the "
                f"signal straight back across its level, a sliding mode the "
                f"model cannot leave (Simulink's zero-crossing detection "
                f"stops at it too, with too many consecutive crossings); "
                + HOW_TO_GO_ON + " where its block declares a latch")


class ZeroCrossings(Watched):
    """Terminal ``solve_ivp`` events where signals cross given levels.

    ``probe(t, x)`` gives the signals' values at once. After a crossing
    the integration restarts on it, where the signal is zero to rounding;
    each event then watches only the opposite direction, so the restart
    does not find the same crossing again (:class:`Watched`).
    """

    def __init__(self, probe, levels, names, crossings=None, switching=None):
        super().__init__(levels, names, crossings, switching, probe)
        self._memo = {}

    #: Times whose values :meth:`value` keeps.
    REMEMBERED = 1024

    def value(self, t, x):
        """The signals at time t, computed once for all the events that
        ``solve_ivp`` evaluates there one after the other.

        Kept by time for the last few times: ``solve_ivp`` evaluates the
        events at each step's end from the step's state, and then, to
        locate a sign change, at the step's two ends again from the dense
        output, which reproduces the state at the step's start only to
        the local error. A signal within that error of its level there
        (just after a restart on another crossing) could then take the
        other sign, and the root bracket would fail; the values are the
        ones at the accepted states. Enough times are kept that the root
        searches of the other events active in the same step (each some
        tens of evaluations) do not push out the step's two ends: a
        signal that jumps where another crosses (a skyhook force where
        the stroke rate reverses) would otherwise be taken, at the step's
        start, on the jump's other side.
        """
        found = self._memo.get(t)
        if found is None:
            found = self._memo[t] = self.probe(t, x).copy()
            if len(self._memo) > self.REMEMBERED:
                del self._memo[next(iter(self._memo))]
        return found

    def events(self, t0, x0):
        """The event functions for a solve starting at (t0, x0)."""
        self.start = (t0, x0)
        functions = []
        for j, level in enumerate(self.levels):
            # a latched switch restarted on its crossing, which solve_ivp
            # may give a rounding error short of it, starts on the side
            # its direction leaves (so a sliding mode's next crossing, at
            # once, is found)
            start = (-self.directions[j] * ON_THE_LEVEL
                     if self.latches[j] is not None and self.directions[j]
                     and isfinite(level) else None)

            def event(t, x, j=j, level=level, start=start):
                # a signal resting on its level (a car at rest before a
                # bump) or leaving it from a standstill (from t = 0) does
                # not cross it: exactly 0 counts as just above the level
                value = self.value(t, x)[j] - level or ON_THE_LEVEL
                if start is not None and t == t0 and (value > 0) != (
                        start > 0):
                    return start
                return value
            event.terminal = True
            event.direction = self.directions[j]
            functions.append(event)
        return functions or None

    def fired(self, segment):
        """(time, state) of the first event of a terminated solve; turns
        that event's direction around."""
        j = min((k for k in range(len(self.levels))
                 if len(segment.t_events[k])),
                key=lambda k: segment.t_events[k][0])
        before = (self.probe(*self.start)[j] - self.levels[j]
                  if self.directions[j] == 0.0 else None)
        self.crossed(j, segment.t_events[j][0], before)
        return segment.t_events[j][0], segment.y_events[j][0]


#: At most about this many output times per call of a solve that
#: restarts at the breakpoints itself (:func:`restarted`): the
#: stops of one call end at the first breakpoint past them, so that a
#: long run is handed on, and written out, as it goes.
THROUGH_OUTPUTS = 10_000


class Piece(NamedTuple):
    """What a backend's ``solve(t0, stops, times, state)`` returns to
    :func:`restarted`, the contract both backends keep.

    Attributes
    ----------
    times, states : numpy.ndarray
        The output times reached and the states there (one column each).
    rhs_calls : int
    crossing : tuple or None
        The (time, state) of the first located crossing, already recorded
        in the run's :class:`Watched`; None where none fired.
    steps : tuple or None
        The solve's sampled steps ``(start, stop, states)``
        (:mod:`mrdamper.engine.steps`), passed on as they are.
    end : tuple or None
        The (time, state) where it stopped (the crossing's, or the last
        stop's).
    """
    times: np.ndarray
    states: np.ndarray
    rhs_calls: int
    crossing: tuple | None
    steps: tuple | None
    end: tuple | None


def restarted(solve, state, scenario, breakpoints, watched,
              stops_per_call=None, progress=None):
    """Integrate over ``scenario``, from its first output time (0 for a
    run) to
    its ``duration``, restarting at every one of ``breakpoints`` and at
    every located crossing, the one restart policy of both backends;
    yields ``(times, states, rhs_calls, steps)`` for consecutive runs of
    output times.

    ``solve(t0, stops, times, state)`` integrates from ``(t0, state)``
    through each of ``stops`` in turn (no step crosses one; each a
    restart) to the last, or to the first crossing, reporting ``times``
    (sorted output times from t0). It returns a :class:`Piece`.

    Each call is given ``stops_per_call`` stops (the Python backend's
    one), or by default (the compiled integrator, which restarts at them
    itself: :func:`mrdamper.engine.integrator.solve_segment`) those that
    reach about :data:`THROUGH_OUTPUTS` output times, so that a run
    restarted at thousands of known times (a measured record's velocity
    reversals) calls it only at its crossings and as often as a long run
    is handed on and written out. A crossing within
    :data:`TIME_TOLERANCE_S` of a breakpoint restarts at the breakpoint,
    the output times between given the state at the crossing.

    Latched switches (:class:`Watched`): before every solve the latches
    are set (:meth:`Watched.begin`), after every located crossing turned
    (:meth:`Watched.switch`), the state changed there; the end of a dwell
    time is a restart of its own, where a call of ``solve`` ends.

    ``progress``, if given, is called with the simulated time reached
    after every call of ``solve`` (each located crossing, each restart of
    the Python backend, every :data:`THROUGH_OUTPUTS` output times of the
    compiled one), so a run that slows down keeps reporting.

    Raises
    ------
    Chattering
        When a crossing chatters (:meth:`Watched.chattering`).
    """
    times = np.asarray(scenario.times(), dtype=float)
    ends = np.append(np.asarray(breakpoints, dtype=float),
                     float(scenario.duration))
    pending = []                      # dwell ends, each one of ``ends``

    def add_stop(stop):
        nonlocal ends
        if stop is None or stop >= ends[-1] - TIME_TOLERANCE_S:
            return
        at = int(np.searchsorted(ends, stop))
        near = [i for i in (at - 1, at) if 0 <= i < len(ends)
                and abs(ends[i] - stop) <= TIME_TOLERANCE_S]
        if not near:
            ends = np.insert(ends, at, stop)
        pending.append(float(ends[near[0]]) if near else float(stop))
        pending.sort()

    t0, k = float(times[0]), 0
    while k < len(ends):
        state, stop = watched.begin(t0, state)
        add_stop(stop)
        first = int(np.searchsorted(times, t0, side="left"))
        if stops_per_call is None:
            reach = times[min(first + THROUGH_OUTPUTS, len(times) - 1)]
            m = max(k, min(int(np.searchsorted(ends, reach, side="left")),
                           len(ends) - 1))
        else:
            m = min(k + stops_per_call, len(ends)) - 1
        while pending and pending[0] <= t0 + TIME_TOLERANCE_S:
            pending.pop(0)
        if pending:
            # a dwell's end: the latch is set there, in Python
            m = max(k, min(m, int(np.searchsorted(ends, pending[0],
                                                  side="left"))))
        upto = (len(times) if m == len(ends) - 1
                else int(np.searchsorted(times, ends[m], side="left")))
        seg_t, seg_y, calls, event, steps, end = solve(
            t0, ends[k:m + 1], times[first:upto], state)
        if event is None:
            yield seg_t, seg_y, calls, steps
            t0, state = end
            k = m + 1
            if progress is not None:
                progress(t0)
            continue
        keep = seg_t < event[0]
        yield seg_t[keep], seg_y[:, keep], calls, steps
        if watched.chattering():
            raise watched.chatter_error(scenario.name, event[0])
        t0, state = event
        state, stop = watched.switch(t0, state)
        add_stop(stop)
        if progress is not None:
            progress(t0)
        k = int(np.searchsorted(ends, t0, side="right"))
        if k < len(ends) and ends[k] - t0 <= TIME_TOLERANCE_S:
            # at the breakpoint within a rounding error: restart there
            last = k == len(ends) - 1
            upto = np.searchsorted(times, ends[k],
                                   side="right" if last else "left")
            at_end = times[np.searchsorted(times, t0, side="left"):upto]
            yield at_end, np.tile(state[:, None], (1, len(at_end))), 0, None
            t0, k = float(ends[k]), k + 1
