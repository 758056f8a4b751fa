"""What both backends share about a run's restarts
(:mod:`mrdamper.engine.simulation` on SciPy, :mod:`mrdamper.engine.backends` on compiled
code): the integration segments between restarts, the chattering rule,
the value of a signal on its level, and the error a failed run raises."""

import collections

import numpy as np

from mrdamper.engine.discontinuities import TIME_TOLERANCE_S


class SimulationError(RuntimeError):
    """A simulation that did not finish, or finished with non-finite values."""


def segments(times, breakpoints, duration):
    """The integration segments between ``breakpoints``.

    Yields
    ------
    start, stop : float
        The segment; no solver step crosses either end.
    t_eval : ndarray
        The times the solver reports: ``start``, the output ``times``
        inside and ``stop`` (so the next segment starts from the state at
        ``stop``).
    wanted : ndarray
        The output times this segment gives (each output time belongs to
        one segment; the last includes its end).
    """
    times = np.asarray(times, dtype=float)
    bounds = np.concatenate([[0.0], breakpoints, [duration]])
    # each output time in [start, stop), the last segment's in [start, stop]
    cuts = np.searchsorted(times, bounds, side="left")
    cuts[-1] = np.searchsorted(times, duration, side="right")
    for k, (start, stop) in enumerate(zip(bounds[:-1], bounds[1:])):
        inside = times[cuts[k]:cuts[k + 1]]
        t_eval = np.unique(np.concatenate([[start], inside, [stop]]))
        yield start, stop, t_eval, inside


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

    def chattering(self):
        """Whether the last :data:`MAX_ZERO_CROSSINGS` crossings fell
        within :data:`CHATTER_WINDOW_S`."""
        return (len(self.recent) == self.recent.maxlen
                and self.recent[-1] - self.recent[0] < CHATTER_WINDOW_S)


def restarted(solve, state, scenario, breakpoints, watched):
    """Integrate over ``scenario`` segment by segment between
    ``breakpoints``, restarting at each located crossing; yields ``(times,
    states, rhs_calls, steps)`` for consecutive runs of output times.

    ``solve(t0, stop, times, state)`` integrates from ``(t0, state)``
    towards ``stop`` reporting ``times`` and returns ``(times reached,
    states there, rhs calls, event, steps)``, ``event`` None or the (time,
    state) of the first crossing, already recorded in ``watched``, and
    ``steps`` None or the solve's sampled steps ``(start, stop, states)``
    (:mod:`mrdamper.engine.steps`), passed on as they are.

    Raises
    ------
    SimulationError
        When the crossings chatter (:meth:`Watched.chattering`).
    """
    for start, stop, t_eval, wanted in segments(
            scenario.times(), breakpoints, scenario.duration):
        t0 = start
        # which of t_eval are output times, found once per segment (a
        # road's segment holds every output time and thousands of restarts)
        is_wanted = np.isin(t_eval, wanted)
        while stop - t0 > TIME_TOLERANCE_S:
            first = np.searchsorted(t_eval, t0, side="left")
            seg_t, seg_y, calls, event, steps = solve(
                t0, stop, t_eval[first:], state)
            # the times solved are t_eval[first:], as far as the solve went
            keep = is_wanted[first:first + len(seg_t)].copy()
            if event is not None:
                keep &= seg_t < event[0]
            yield seg_t[keep], seg_y[:, keep], calls, steps
            if event is None:
                state = seg_y[:, -1]
                break
            if watched.chattering():
                raise SimulationError(
                    f"scenario {scenario.name!r}: more than "
                    f"{MAX_ZERO_CROSSINGS} crossings of {watched.names} "
                    f"within {CHATTER_WINDOW_S:g} s, by t = {event[0]:g} s "
                    f"(chattering)")
            t0, state = event
        else:
            # an event within a rounding error of the segment's end: the
            # output time there, if any, is the state at the event
            at_end = wanted[wanted >= t0]
            yield at_end, np.tile(state[:, None], (1, len(at_end))), 0, None


#: At most about this many output times per call of a solve that
#: restarts at the breakpoints itself (:func:`restarted_through`): the
#: stops of one call end at the first breakpoint past them, so that a
#: long run is handed on, and written out, as it goes.
THROUGH_OUTPUTS = 10_000


def restarted_through(solve, state, scenario, breakpoints, watched):
    """:func:`restarted` for a solve that restarts at the breakpoints
    itself (the compiled integrator's
    :func:`mrdamper.engine.integrator.solve_through`): the same restarts,
    at every breakpoint and every located crossing, with the calls into
    it only at the crossings and every :data:`THROUGH_OUTPUTS` output
    times. Yields ``(times, states, rhs_calls, steps)`` as
    :func:`restarted` does.

    ``solve(t0, stops, times, state)`` integrates from ``(t0, state)``
    through each of ``stops`` (restarting at each) to the last, reporting
    ``times``; returns ``(times reached, states there, rhs calls, event,
    steps, end)``: ``event`` as :func:`restarted`'s solve's, ``end`` the
    (time, state) where it stopped. As in :func:`restarted`, a crossing
    within :data:`TIME_TOLERANCE_S` of a breakpoint restarts at the
    breakpoint, the output times between given the state at the
    crossing.
    """
    times = np.asarray(scenario.times(), dtype=float)
    ends = np.append(np.asarray(breakpoints, dtype=float),
                     float(scenario.duration))
    t0, k = 0.0, 0
    while k < len(ends):
        first = int(np.searchsorted(times, t0, side="left"))
        reach = times[min(first + THROUGH_OUTPUTS, len(times) - 1)]
        m = max(k, min(int(np.searchsorted(ends, reach, side="left")),
                       len(ends) - 1))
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
