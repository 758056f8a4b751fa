"""Where a diagram's right-hand side jumps or kinks, gathered from the
blocks that declare it (see :mod:`mrdamper.blocks`).

A block declares crossings of its own signals (the hysteresis: its velocity
input through 0; Eq 3.1: the force through 0 and the force error through
its limits) and a source its time events (a square wave's edges). For each
crossing the gathering follows the wire back: when the signal is one
source's output and that source knows when the output crosses the level
(the sine's velocity reversals, a recorded velocity's zeros), the times are
known in advance and join the time events; otherwise (the force, a
relative velocity, a velocity that depends on the state) the crossing is
located during the integration
(:class:`mrdamper.engine.simulation.ZeroCrossings`).
A signal wired from the diagram's inputs only is constant during a run and
never crosses.
"""

from dataclasses import dataclass

import numpy as np

from mrdamper.blocks import block_of

#: Times closer than this (s) are one restart.
TIME_TOLERANCE_S = 1e-9


@dataclass(frozen=True)
class LocatedCrossing:
    """A crossing to locate during the integration.

    Attributes
    ----------
    path : str
        The declaring block, e.g. ``"controller"``.
    signal : str
        Its input or output label.
    level : float
    combo : dict
        The signal as {signal index: gain} of the compiled diagram.
    latch : int or None
        The index in the diagram's state vector of the block's latch (see
        :class:`blocks.Crossing`), None for a switch the block makes
        inside its kernels.
    held : bool
        A copy of a latched crossing at its own level, located only to
        count the crossings a switching hysteresis or dwell time holds
        (:class:`mrdamper.engine.restarts.Watched`).
    """
    path: str
    signal: str
    level: float
    combo: dict
    latch: int | None = None
    held: bool = False

    def describe(self):
        return f"{self.path}.{self.signal} through {self.level:g}"


@dataclass(frozen=True)
class Discontinuities:
    """The restarts of one run: ``times`` known in advance (sorted,
    distinct, inside (0, duration)) and ``crossings`` to locate."""
    times: np.ndarray
    crossings: tuple


def distinct_times(points, duration):
    """``points`` inside (0, duration), sorted, those closer than
    :data:`TIME_TOLERANCE_S` to the previous one dropped (a square wave's
    jump at a velocity reversal appears twice, a rounding error apart)."""
    points = np.asarray(points, dtype=float)
    points = np.sort(points[(points > 0) & (points < duration)])
    keep = np.diff(points, prepend=-np.inf) > TIME_TOLERANCE_S
    return points[keep]


def _known_times(compiled, params, combo, level, duration):
    """The times a signal crosses ``level``, if one source's output is the
    signal and the source knows them; else None."""
    if len(combo) != 1:
        return None
    (index, gain), = combo.items()
    found = compiled.producer(index) if gain == 1.0 else None
    if found is None:
        return None
    k, label = found
    block = block_of(compiled.leaves[k].system)
    if block is None or block.crossing_times is None:
        return None
    times = block.crossing_times(label, level, params[k], duration)
    return None if times is None else np.asarray(times, dtype=float)


def _latch_index(leaf, crossing):
    """The diagram's state index of ``crossing``'s latch, or None."""
    latch = getattr(crossing, "latch", None)
    if latch is None:
        return None
    labels = list(leaf.system.state_labels)
    if latch not in labels:
        raise ValueError(f"{leaf.path}: the latch {latch!r} of its crossing "
                         f"of {crossing.signal} is not one of its states "
                         f"{labels}")
    return leaf.states.start + labels.index(latch)


def gather(compiled, params, duration, extra=()):
    """The :class:`Discontinuities` of a compiled diagram over
    (0, ``duration``).

    Parameters
    ----------
    compiled : mrdamper.engine.fastpath.FlatSystem
    params : list of dict
        Each leaf's parameters (:meth:`FlatSystem.resolve_params`).
    duration : float
    extra : sequence of float
        Further restart times.
    """
    times, located = [np.asarray(extra, dtype=float)], []
    seen = set()
    for k, leaf in enumerate(compiled.leaves):
        block = block_of(leaf.system)
        if block is None:
            continue
        if block.time_events is not None:
            times.append(np.asarray(block.time_events(params[k], duration),
                                    dtype=float))
        for crossing in (block.crossings(params[k]) if block.crossings
                         else ()):
            combo = compiled.signal(k, crossing.signal)
            if all(index < compiled.ninputs for index in combo):
                continue                        # constant during a run
            known = _known_times(compiled, params, combo, crossing.level,
                                 duration)
            if known is not None:
                times.append(known)
            elif (key := (tuple(sorted(combo.items())),
                          float(crossing.level),
                          getattr(crossing, "latch", None))) not in seen:
                # one signal watched by two blocks (the quarter car's
                # stroke rate, by the hysteresis and a controller) is
                # located once
                seen.add(key)
                located.append(LocatedCrossing(
                    leaf.path, crossing.signal, float(crossing.level), combo,
                    _latch_index(leaf, crossing)))
    return Discontinuities(distinct_times(np.concatenate(times), duration),
                           tuple(located))
