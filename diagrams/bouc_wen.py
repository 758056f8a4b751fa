"""The Bouc-Wen MR damper model, Figure 3.11.

Reading the picture from left to right::

    Sine Wave --x, xdot----------------------------------+
                                                         v
    i --> [current filter 3.6] --u--> [alpha 3.7] --alpha--> [F = alpha z
                                 +--> [k0    3.8] --k0-----> + c0 xdot
                                 +--> [c0    3.9] --c0-----> + k0 (x - x0)] --> F
    xdot --> [hysteresis z 3.10] --z------------------------^
"""

import control as ct

from mrdamper.diagrams import (DEFAULT_OUTPUTS, damper_outputs, merge_params,
                               unread_outputs)
from mrdamper.blocks.dynamics import current_filter, hysteresis
from mrdamper.blocks.sources import sine_excitation
from mrdamper.blocks.static_maps import bouc_wen_force, scheduled_coefficient
from mrdamper.constants.thesis import BOUC_WEN, EXCITATION

#: Signals a Bouc-Wen diagram exposes, besides the excitation.
OUTPUTS = ["F", "u", "z", "alpha", "c0", "k0"]


def bouc_wen_subsystems():
    """The subsystems of Figs 3.6-3.10 and the force sum of Eq 2.1."""
    return [
        current_filter(),                                   # Fig 3.6, Eq 2.4
        scheduled_coefficient("alpha", "alpha_a", "alpha_b"),  # Fig 3.7, Eq 2.3
        scheduled_coefficient("k0", "k0a", "k0b"),          # Fig 3.8, Eq 2.3
        scheduled_coefficient("c0", "c0a", "c0b"),          # Fig 3.9, Eq 2.3
        hysteresis("xdot"),                                 # Fig 3.10, Eq 2.2
        bouc_wen_force(),                                   # Eq 2.1
    ]


def bouc_wen_damper(params=None, name="bouc_wen_damper",
                    outputs=DEFAULT_OUTPUTS):
    """The Bouc-Wen damper of Fig 3.11 without its source, for use as a
    subsystem (the force-tracking loop of Fig 3.21, a user's structure).

    Inputs ``i`` (A), ``x`` (m), ``xdot`` (m/s); output ``F`` (N), or the
    signals ``outputs`` names of :data:`OUTPUTS` (``F``, ``u``, ``z``,
    ``alpha``, ``c0``, ``k0``; ``"all"`` for every one). ``params``
    overrides Table 3.1's Bouc-Wen column.
    ``F`` resists the stroke: positive resisting extension (``x`` the
    extension, ``xdot`` its rate), so the end the piston leaves gets -F
    (docs/conventions.md, "Sign of F").
    """
    outputs = damper_outputs(outputs, OUTPUTS, "Bouc-Wen damper")
    subsystems = bouc_wen_subsystems()
    return ct.interconnect(
        subsystems, inplist=["i", "x", "xdot"],
        inputs=["i", "x", "xdot"], outlist=outputs, outputs=outputs,
        ignore_outputs=unread_outputs(subsystems, OUTPUTS, outputs),
        params=merge_params(params, BOUC_WEN), name=name)


def bouc_wen_model(params=None, name="bouc_wen"):
    """The complete Bouc-Wen Simulink model of Fig 3.11, Sine Wave included.

    Input ``i`` (commanded current, A); outputs ``F`` (N), ``x`` (m),
    ``xdot`` (m/s), ``u`` (A), ``z`` and the scheduled ``alpha``, ``c0``,
    ``k0``. Parameters: Table 3.1's Bouc-Wen column plus the excitation's
    ``X`` (m) and ``omega`` (rad/s), each overridable through ``params`` here
    or at simulation time.
    """
    outputs = ["F", "x", "xdot"] + OUTPUTS[1:]
    return ct.interconnect(
        [sine_excitation()] + bouc_wen_subsystems(), inplist=["i"],
        inputs=["i"], outlist=outputs, outputs=outputs,
        params=merge_params(params, BOUC_WEN, EXCITATION), name=name)
