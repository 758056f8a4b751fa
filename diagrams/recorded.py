"""A damper diagram driven by recorded signals (for identification).

The Sine Wave of Figs 3.11 and 3.19 is replaced by a playback of measured
samples::

    [recording: i, x, xdot] --i, x, xdot--> [damper of Fig 3.11 or 3.19] --> F, u, z, ...

Wiring only: the playback is :func:`blocks.sources.sampled_signals`, the
damper is :data:`diagrams.models.DAMPERS`'s diagram, unchanged.
"""

import control as ct

from blocks.sources import sampled_signals
from diagrams.models import DAMPERS

#: The signals a recording must supply, in the damper's input order.
RECORDED = ["i", "x", "xdot"]

#: The recorded signals played back by the cubic spline (the motion; the
#: commanded current, often stepped, is played back linearly).
SMOOTH = ("x", "xdot")


def recorded_damper(model, times, signals, params=None, name=None):
    """The damper ``model`` (``"bw"`` or ``"mbw"``) driven by recorded
    ``signals``.

    Parameters
    ----------
    model : str
        Key of :data:`diagrams.models.DAMPERS`.
    times : array_like, shape (N,)
        Strictly increasing sample times (s).
    signals : mapping
        ``i`` (A), ``x`` (m) and ``xdot`` (m/s), each N samples.
    params : mapping, optional
        Overrides of the damper's Table 3.1 column.
    name : str, optional

    Returns
    -------
    control.InterconnectedSystem
        No inputs; outputs the damper's outputs followed by the recorded
        ``i``, ``x``, ``xdot``.
    """
    damper = DAMPERS[model](params)
    source = sampled_signals(times, [signals[s] for s in RECORDED],
                             RECORDED, cubic=SMOOTH)
    outputs = list(damper.output_labels) + RECORDED
    return ct.interconnect([source, damper], inplist=[], inputs=[],
                           outlist=outputs, outputs=outputs,
                           params=dict(damper.params),
                           name=name or f"recorded_{damper.name}")
