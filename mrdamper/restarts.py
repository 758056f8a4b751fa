"""What both backends share about a run's restarts
(:mod:`mrdamper.simulation` on SciPy, :mod:`mrdamper.backends` on compiled
code): the integration segments between restarts, the chattering rule,
the value of a signal on its level, and the error a failed run raises."""

import numpy as np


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
