"""A damper diagram driven by recorded signals (for identification).

The Sine Wave of Figs 3.11 and 3.19 is replaced by a playback of measured
samples::

    [recording: i, x, xdot] --i, x, xdot--> [damper of Fig 3.11 or 3.19] --> F, u, z, ...

Wiring only: the playback is :func:`mrdamper.blocks.sources.sampled_signals`,
the
damper is the caller's, unchanged.
"""

import control as ct

from mrdamper.constants.choices import CURRENT_HOLDS

from mrdamper.blocks.sources import sampled_signals

#: The signals a recording must supply, in the damper's input order.
RECORDED = ["i", "x", "xdot"]

#: The recorded signals played back by the cubic spline (the motion).
SMOOTH = ("x", "xdot")

#: A recorded acceleration, played back (by the cubic spline) to the
#: models that take it (:mod:`mrdamper.diagrams.reviewed`).
ACCELERATION = ("xddot",)

#: The default of :data:`mrdamper.constants.choices.CURRENT_HOLDS` (how the
#: commanded current is played back between its samples): held from each
#: sample to the next, as Simulink's From Workspace without interpolation
#: or a DAC holds a command.
DEFAULT_CURRENT_HOLD = CURRENT_HOLDS[0]


def recorded_damper(damper, recording, name=None,
                    current_hold=DEFAULT_CURRENT_HOLD):
    """``damper`` driven by a recording.

    Parameters
    ----------
    damper : control.InterconnectedSystem
        Inputs ``i``, ``x``, ``xdot``, e.g.
        :func:`mrdamper.diagrams.bouc_wen.bouc_wen_damper`.
    recording : mrdamper.files.recordings.Recording
        Strictly increasing sample times ``t`` (s, the run's time from 0)
        and ``signals`` ``i`` (A), ``x`` (m) and ``xdot`` (m/s), one
        sample per time (as :func:`mrdamper.files.recordings.read_csv` reads
        them).
    name : str, optional
    current_hold : str
        One of :data:`CURRENT_HOLDS`: the current held between samples
        (``"zoh"``, the default: each step starts at its sample, a jump
        the integration restarts at), joined linearly (``"linear"``:
        each step becomes a ramp over the sample interval before it), or
        by the cubic spline through the samples (``"cubic"``: a command
        measured as an analog signal; no restart at its samples).
        A recording with an acceleration ``xddot`` plays it back (cubic)
        to a damper that takes it.

    Returns
    -------
    control.InterconnectedSystem
        No inputs; outputs the damper's outputs followed by the recorded
        ``i``, ``x``, ``xdot``.
    """
    if current_hold not in CURRENT_HOLDS:
        raise ValueError(f"current_hold must be one of {CURRENT_HOLDS}, got "
                         f"{current_hold!r}")
    held = ("i",) if current_hold == "zoh" else ()
    smooth = SMOOTH + (("i",) if current_hold == "cubic" else ())
    names = RECORDED + [s for s in ACCELERATION if s in recording.signals
                        and s in damper.input_labels]
    source = sampled_signals(recording.t,
                             [recording.signals[s] for s in names],
                             names, cubic=smooth + ACCELERATION, held=held)
    return driven_damper(damper, source,
                         name=name or f"recorded_{damper.name}")


def driven_damper(damper, *sources, name=None):
    """``damper`` with its inputs supplied by ``sources`` (any excitation,
    current profile or playback of :mod:`mrdamper.blocks.sources`): the Sine
    Wave of
    Figs 3.11 and 3.19 replaced.

    Returns
    -------
    control.InterconnectedSystem
        The damper's inputs no source supplies stay inputs; outputs the
        damper's outputs followed by the sources'.
    """
    supplied = [s for source in sources for s in source.output_labels]
    inputs = [s for s in damper.input_labels if s not in supplied]
    outputs = list(damper.output_labels) + [
        s for s in supplied if s not in damper.output_labels]
    return ct.interconnect(list(sources) + [damper], inplist=inputs,
                           inputs=inputs, outlist=outputs, outputs=outputs,
                           params=dict(damper.params),
                           name=name or f"driven_{damper.name}")
