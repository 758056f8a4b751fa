"""The damper models beside the Bouc-Wen ones (those of the thesis's
Chapter 2 review, and the friction models labs fit), each wired as Fig 3.11 wires the Bouc-Wen
model: the command through the filter of Eq 2.4 into the force map::

    v --> [command filter 2.4: u' = -eta (u - v)] --u--> [force map] --> F
    x, xdot (, xddot) ----------------------------------^
    xdot --> [state block of a friction model] --w----------^

Wiring only: the force maps and states are the blocks each model's
description names (:mod:`mrdamper.models`: :mod:`mrdamper.blocks.force_maps`,
:mod:`mrdamper.blocks.friction`), the filter
:func:`mrdamper.blocks.dynamics.current_filter`;
the defaults are :data:`mrdamper.constants.zoo.DEFAULTS`.
"""

import control as ct

from mrdamper.blocks.dynamics import current_filter
from mrdamper.diagrams import (DEFAULT_OUTPUTS, damper_outputs, merge_params,
                               unread_outputs)
from mrdamper.constants.zoo import DEFAULTS
from mrdamper.models import builder, registry

#: Model key -> (its force map's builder, the motion signals it takes,
#: and the builders of the states its force map reads beside u), from
#: each model's description (:mod:`mrdamper.models`).
FORCE_MAPS = {key: (builder(model.block), model.motion,
                    tuple(builder(state) for state in model.states))
              for key, model in registry().items()}


#: The signals a reviewed model's damper can give.
OUTPUTS = ["F", "u"]


def reviewed_damper(model, params=None, name=None, outputs=DEFAULT_OUTPUTS):
    """The damper ``model`` (a key of :data:`FORCE_MAPS`) without its
    source.

    Inputs ``i`` (the command, the thesis's v: a current or a driver
    voltage) and the motion the force map takes (:data:`FORCE_MAPS`: of
    ``x`` (m), ``xdot`` (m/s) and ``xddot`` (m/s^2)); output ``F`` (N), or
    the signals ``outputs`` names of ``F`` and ``u`` (the filtered
    command; ``"all"`` for both). ``params`` overrides the model's
    defaults.
    ``F`` resists the stroke: positive resisting extension (``x`` the
    extension, ``xdot`` its rate), so the end the piston leaves gets -F
    (docs/conventions.md, "Sign of F").
    """
    builder, motion, states = FORCE_MAPS[model]
    inputs = ["i", *motion]
    outputs = damper_outputs(outputs, OUTPUTS, f"{model} damper")
    subsystems = [current_filter(), *(state() for state in states),
                  builder()]
    return ct.interconnect(
        subsystems, inplist=inputs, inputs=inputs,
        outlist=outputs, outputs=outputs,
        ignore_outputs=unread_outputs(subsystems, OUTPUTS, outputs),
        params=merge_params(params, DEFAULTS[model]),
        name=name or f"{model}_damper")


def damper_builder(model):
    """``params -> reviewed_damper(model, params)``, the form
    :data:`mrdamper.engine.runs.DAMPERS` holds."""
    def build(params=None, name=None, outputs=DEFAULT_OUTPUTS):
        return reviewed_damper(model, params, name, outputs)
    build.__name__ = f"{model}_damper"
    return build
