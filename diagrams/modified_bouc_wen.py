"""The modified Bouc-Wen (Spencer) MR damper model, Figure 3.19.

Reading the picture::

    Sine Wave --x, xdot--------------------------------------------+
    i --> [current filter 3.12] --u--> [c0 3.13] [c1 3.14] [alpha 3.15]
                                            |        |          |
    xdot - ydot --> [hysteresis z 3.16] --z-+--> [y, ydot 3.17] <+
                          ^                          |   ydot
                          +---- [xdot - ydot] <------+---------> [F = c1 ydot
                                                                  + k1 (x - x0) 3.18] --> F
"""

import control as ct

from mrdamper.blocks.dynamics import (current_filter, hysteresis,
                                      internal_displacement)
from mrdamper.blocks.sources import sine_excitation
from mrdamper.blocks.static_maps import (relative_velocity,
                                         scheduled_coefficient, spencer_force)
from mrdamper.diagrams import (DEFAULT_OUTPUTS, damper_outputs, merge_params,
                               unread_outputs)
from mrdamper.constants.thesis import EXCITATION, MODIFIED_BOUC_WEN

#: Signals a modified Bouc-Wen diagram exposes, besides the excitation.
OUTPUTS = ["F", "u", "z", "y", "ydot", "alpha", "c0", "c1"]


def modified_bouc_wen_subsystems():
    """The subsystems of Figs 3.12-3.18."""
    return [
        current_filter(),                                   # Fig 3.12, Eq 2.4
        scheduled_coefficient("c0", "c0a", "c0b"),          # Fig 3.13, Eq 2.8
        scheduled_coefficient("c1", "c1a", "c1b"),          # Fig 3.14, Eq 2.8
        scheduled_coefficient("alpha", "alpha_a", "alpha_b"),  # Fig 3.15, Eq 2.8
        relative_velocity(),                                # xdot - ydot
        hysteresis("xdot_rel"),                             # Fig 3.16, Eq 2.6
        internal_displacement(),                            # Fig 3.17, Eq 2.7
        spencer_force(),                                    # Fig 3.18, Eq 2.5
    ]


def modified_bouc_wen_damper(params=None, name="modified_bouc_wen_damper",
                             outputs=DEFAULT_OUTPUTS):
    """The modified Bouc-Wen damper of Fig 3.19 without its source.

    Inputs ``i`` (A), ``x`` (m), ``xdot`` (m/s); output ``F`` (N), or the
    signals ``outputs`` names of :data:`OUTPUTS` (``F``, ``u``, ``z``,
    ``y``, ``ydot``, ``alpha``, ``c0``, ``c1``; ``"all"`` for every one).
    ``params`` overrides Table 3.1's modified Bouc-Wen column.
    ``F`` resists the stroke: positive resisting extension (``x`` the
    extension, ``xdot`` its rate), so the end the piston leaves gets -F
    (docs/conventions.md, "Sign of F").
    """
    outputs = damper_outputs(outputs, OUTPUTS, "modified Bouc-Wen damper")
    subsystems = modified_bouc_wen_subsystems()
    return ct.interconnect(
        subsystems, inplist=["i", "x", "xdot"],
        inputs=["i", "x", "xdot"], outlist=outputs, outputs=outputs,
        ignore_outputs=unread_outputs(subsystems, OUTPUTS, outputs),
        params=merge_params(params, MODIFIED_BOUC_WEN), name=name)


def modified_bouc_wen_model(params=None, name="modified_bouc_wen"):
    """The complete modified Bouc-Wen Simulink model of Fig 3.19.

    Input ``i`` (commanded current, A); outputs ``F`` (N), ``x`` (m),
    ``xdot`` (m/s), ``u`` (A), ``z``, ``y`` (m), ``ydot`` (m/s) and the
    scheduled ``alpha``, ``c0``, ``c1``.
    """
    outputs = ["F", "x", "xdot"] + OUTPUTS[1:]
    return ct.interconnect(
        [sine_excitation()] + modified_bouc_wen_subsystems(), inplist=["i"],
        inputs=["i"], outlist=outputs, outputs=outputs,
        params=merge_params(params, MODIFIED_BOUC_WEN, EXCITATION), name=name)
