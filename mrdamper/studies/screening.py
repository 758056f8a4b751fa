"""Which steps of a run carried with its integrals as states are looked
into: :func:`screen_step`, the compiled integrator's ``screen``
(:func:`mrdamper.engine.integrator.solve_observed_segment`).

When a run's integrals ride the integration as states
(:mod:`mrdamper.engine.quadrature`), what is left to the step observer
(:func:`mrdamper.studies.stepkernel.observe_step`) are the extremes,
located inside their steps, and the time below a level. Each step's
signals at its two ends come free from its first and last stages (the
*watched* entries of the state); :func:`screen_step` asks for the step's
samples (five output evaluations on its dense output, as every step has
without integrals) only where the step could matter:

- where its ends, widened by the most a smooth signal can rise between
  them, reach the largest (or smallest) value so far of the part of the
  run the step is in. That widening is ``SAFETY`` times the excess of a
  parabola of the signal's curvature, h^2 |f''| / 8, the curvature
  estimated from the step's and the previous step's secant slopes,
  2 |m_k - m_(k-1)| / (h_k + h_(k-1));
- where the signal of the time below its level may cross it (its widened
  ends on both sides), while a step wholly below adds its length here;
- on a solve's first step (no previous slope: a restart, a switch), and
  on the step the window starts in.

It also keeps the longest step, which the integrals' filter modes,
integrated outside the error control, are checked against
(:class:`mrdamper.studies.runstatistics.RunStatistics`).
"""

import numba

from mrdamper.engine.integrator import KERNEL
from mrdamper.engine.kernelcache import compiled_alone
from mrdamper.studies.stepkernel import ACC_HEAD, ACC_PART, ACC_SIGNAL

#: The widening of a step's ends, in excesses of the parabola through the
#: step's curvature estimate (see the module docstring).
SAFETY = 4.0
#: The slot of the accumulator's head counting the steps sampled.
SAMPLED = 7


def screen_room(n_signals):
    """The screen's own slots at the end of the accumulator: a slope per
    signal, the longest step and the previous step's length."""
    return n_signals + 2


@numba.njit(cache=True, error_model="numpy")
def _end_extremes(acc, at, top, t_top, low, t_low, in_window):
    """A monotone step's extremes, its ends, into the part at ``at`` (and
    the run's, for a step in the window)."""
    parts = (at, at + ACC_PART) if in_window else (at, at)
    for base in parts:
        if top > acc[base + 2]:
            acc[base + 2], acc[base + 3] = top, t_top
        if -low > acc[base + 4]:
            acc[base + 4], acc[base + 5] = -low, t_low


@numba.njit(cache=True, error_model="numpy")
def screen_step(t_a, ends, config, acc):
    """The screen of the step [t_a, ends[0]]: ``ends`` = [t_b, fresh, h,
    the signals at t_a, at t_b] (the signals in the observer's order);
    sets ends[1] to 1.0 where the step is to be sampled, else adds the
    step to ``acc`` (its end, its count, its time below) itself."""
    t_b, fresh, h = ends[0], ends[1] != 0.0, ends[2]
    n = int(config[1])
    window, below, level = config[0], int(config[3]), config[4]
    room = acc.size - n - 2                 # screen_room(n)
    longest, previous = room + n, room + n + 1
    if acc[2] == 0.0:
        acc[0] = t_a
    if h > acc[longest]:
        acc[longest] = h
    sample = fresh or (t_a < window < t_b)
    in_window = t_a >= window
    base_part = 0 if in_window else ACC_PART
    wholly_below = False
    for k in range(n):
        fa, fb = ends[3 + k], ends[3 + n + k]
        rise = fb - fa
        slope = rise / h
        bend = 0.0                        # |f''| h^2: the curvature in s
        if not fresh:
            bend = (2.0 * abs(slope - acc[room + k]) / (h + acc[previous])
                    * h * h)
        acc[room + k] = slope
        if sample:
            continue
        at = ACC_HEAD + k * ACC_SIGNAL + base_part
        if abs(rise) >= SAFETY * bend / 2.0:
            # monotone: the parabola's vertex, at |rise| < |bend| / 2, is
            # outside the step even with SAFETY; its extremes are its ends
            top, t_top, low, t_low = ((fb, t_b, fa, t_a) if rise > 0.0
                                      else (fa, t_a, fb, t_b))
            _end_extremes(acc, at, top, t_top, low, t_low, in_window)
            hi, lo = top, low
        else:
            excess = SAFETY * bend / 8.0
            hi, lo = max(fa, fb) + excess, min(fa, fb) - excess
            if not (hi < acc[at + 2] and -lo < acc[at + 4]):
                sample = True
                continue
        if k == below:
            if hi < level:
                wholly_below = True
            elif lo < level:
                sample = True
    acc[previous] = h
    ends[1] = 1.0 if sample else 0.0
    if sample:
        acc[SAMPLED] += 1.0
    else:
        if wholly_below:
            acc[4] += h
        acc[1] = t_b
        acc[2] += 1.0


# compiled now, once however many processes import this at once
screen_step = compiled_alone(screen_step, KERNEL)
