"""What both backends share about a run's restarts
(:mod:`mrdamper.engine.simulation` on SciPy, :mod:`mrdamper.engine.backends` on compiled
code): the integration segments between restarts, the chattering rule,
the value of a signal on its level, and the error a failed run raises."""

import collections

import numpy as np

from mrdamper.engine.discontinuities import TIME_TOLERANCE_S


class SimulationError(RuntimeError):
    """A simulation that did not finish, or finished with non-finite values."""


#: More zero crossings than this within :data:`CHATTER_WINDOW_S` of
#: simulated time is chattering, an error. A legitimate run crosses at
#: most some hundreds of times a second (the quarter car of issue 13 on a
#: rough road, with a law switching on three velocities and the force:
#: about 150 a second); a chattering one, in a sliding mode that never
#: leaves its surface, thousands of times within microseconds.
MAX_ZERO_CROSSINGS = 10_000
CHATTER_WINDOW_S = 1.0


#: What an event function gives for a signal exactly on its level (see
#: :meth:`ZeroCrossings.events`).
ON_THE_LEVEL = 1e-300


class Watched:
    """The located crossings' bookkeeping, the same on both backends: the
    direction each is watched in and the times of the last crossings.

    Each crossing is watched in both directions until it first fires, then
    only in the direction opposite to its last crossing (so a restart on
    it does not find it again).
    """

    def __init__(self, levels, names):
        self.levels = list(levels)
        self.names = list(names)
        self.directions = [0.0] * len(self.levels)
        self.count = 0
        self.recent = collections.deque(maxlen=MAX_ZERO_CROSSINGS + 1)
        self.last = None

    def crossed(self, j, t, before=None):
        """Crossing ``j`` fired at time ``t``. ``before`` is its signal
        minus its level at the start of the solve that found it, needed
        the first time only (the direction to watch next is its sign)."""
        if self.directions[j] == 0.0:
            self.directions[j] = float(np.sign(before or ON_THE_LEVEL))
        else:
            self.directions[j] = -self.directions[j]
        self.count += 1
        self.recent.append(t)
        self.last = j

    def stuck(self, t0):
        """Why a solve restarted at ``t0`` could not take a step, when
        ``t0`` is the last crossing's time: the switch there drives its
        signal straight back across the level (a sliding mode), else
        ""."""
        if self.last is None or not self.recent or abs(
                self.recent[-1] - t0) > TIME_TOLERANCE_S:
            return ""
        return (f", just after the crossing of {self.names[self.last]} at "
                f"t = {self.recent[-1]:.10g} s: the switch there drives the "
                f"signal straight back across its level, a sliding mode the "
                f"model cannot leave (Simulink's zero-crossing detection "
                f"stops at it too, with too many consecutive crossings)")

    def chattering(self):
        """Whether the last :data:`MAX_ZERO_CROSSINGS` crossings fell
        within :data:`CHATTER_WINDOW_S`."""
        return (len(self.recent) == self.recent.maxlen
                and self.recent[-1] - self.recent[0] < CHATTER_WINDOW_S)


#: At most about this many output times per call of a solve that
#: restarts at the breakpoints itself (:func:`restarted`): the
#: stops of one call end at the first breakpoint past them, so that a
#: long run is handed on, and written out, as it goes.
THROUGH_OUTPUTS = 10_000


def restarted(solve, state, scenario, breakpoints, watched,
              stops_per_call=None):
    """Integrate over ``scenario``, from its first output time (0 for a
    run, a step's start for :class:`mrdamper.engine.stepper.Stepper`) to
    its ``duration``, restarting at every one of ``breakpoints`` and at
    every located crossing, the one restart policy of both backends;
    yields ``(times, states, rhs_calls, steps)`` for consecutive runs of
    output times.

    ``solve(t0, stops, times, state)`` integrates from ``(t0, state)``
    through each of ``stops`` in turn (no step crosses one; each a
    restart) to the last, or to the first crossing, reporting ``times``
    (sorted output times from t0). It returns ``(times reached, states
    there, rhs calls, event, steps, end)``: ``event`` None or the (time,
    state) of the first crossing, already recorded in ``watched``;
    ``steps`` None or the solve's sampled steps ``(start, stop, states)``
    (:mod:`mrdamper.engine.steps`), passed on as they are; ``end`` the
    (time, state) where it stopped.

    Each call is given ``stops_per_call`` stops (the Python backend's
    one), or by default (the compiled integrator, which restarts at them
    itself: :func:`mrdamper.engine.integrator.solve_through`) those that
    reach about :data:`THROUGH_OUTPUTS` output times, so that a run
    restarted at thousands of known times (a measured record's velocity
    reversals) calls it only at its crossings and as often as a long run
    is handed on and written out. A crossing within
    :data:`TIME_TOLERANCE_S` of a breakpoint restarts at the breakpoint,
    the output times between given the state at the crossing.

    Raises
    ------
    SimulationError
        When the crossings chatter (:meth:`Watched.chattering`).
    """
    times = np.asarray(scenario.times(), dtype=float)
    ends = np.append(np.asarray(breakpoints, dtype=float),
                     float(scenario.duration))
    t0, k = float(times[0]), 0
    while k < len(ends):
        first = int(np.searchsorted(times, t0, side="left"))
        if stops_per_call is None:
            reach = times[min(first + THROUGH_OUTPUTS, len(times) - 1)]
            m = max(k, min(int(np.searchsorted(ends, reach, side="left")),
                           len(ends) - 1))
        else:
            m = min(k + stops_per_call, len(ends)) - 1
        upto = (len(times) if m == len(ends) - 1
                else int(np.searchsorted(times, ends[m], side="left")))
        seg_t, seg_y, calls, event, steps, end = solve(
            t0, ends[k:m + 1], times[first:upto], state)
        if event is None:
            yield seg_t, seg_y, calls, steps
            t0, state = end
            k = m + 1
            continue
        keep = seg_t < event[0]
        yield seg_t[keep], seg_y[:, keep], calls, steps
        if watched.chattering():
            raise SimulationError(
                f"scenario {scenario.name!r}: more than "
                f"{MAX_ZERO_CROSSINGS} crossings of {watched.names} "
                f"within {CHATTER_WINDOW_S:g} s, by t = {event[0]:g} s "
                f"(chattering)")
        t0, state = event
        k = int(np.searchsorted(ends, t0, side="right"))
        if k < len(ends) and ends[k] - t0 <= TIME_TOLERANCE_S:
            # at the breakpoint within a rounding error: restart there
            last = k == len(ends) - 1
            upto = np.searchsorted(times, ends[k],
                                   side="right" if last else "left")
            at_end = times[np.searchsorted(times, t0, side="left"):upto]
            yield at_end, np.tile(state[:, None], (1, len(at_end))), 0, None
            t0, k = float(ends[k]), k + 1
