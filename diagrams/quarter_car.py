"""The damper in a vehicle: a semi-active quarter-car suspension.

Reading the picture::

    [road] --zr--> [quarter car] --zs, zs_dot, zu, zu_dot--> [stroke] --x, xdot--+
                     ^    ^                                                      |
                     |    +------------------------- F --------------- [damper] <+
                     |                                                   ^ i
                     +-- zr, F --> [ride outputs] --> zs_ddot, tyre_load |
                                                                         |
    [outer controller] --Fc--> [controller, Eq 3.1] --i-----------------+   (skyhook,
    groundhook, hybrid), or --i--> directly (on-off skyhook, clipped-optimal),
    or a constant i, a diagram input (passive)

The damper is one subsystem, given by the caller: the Bouc-Wen damper of
Fig 3.11 or the modified one of Fig 3.19 without their sources, a damper
identified from a trace, or the linear viscous damper
(:func:`mrdamper.blocks.static_maps.viscous_damper`). So are the road
(:meth:`mrdamper.studies.roads.Road.source`) and the controller's blocks.
"""

import control as ct

from mrdamper.blocks.dynamics import quarter_car
from mrdamper.blocks.static_maps import ride_outputs, suspension_stroke
from mrdamper.diagrams import merge_params
from mrdamper.constants.vehicle import QUARTER_CAR

#: The signals every quarter-car diagram exposes (the ``ride`` CSV columns
#: after ``t``), followed by those of the damper and controller it has
#: (:data:`OPTIONAL_OUTPUTS`).
OUTPUTS = ["zr", "zr_dot", "zs", "zs_dot", "zu", "zu_dot", "x", "xdot",
           "zs_ddot", "tyre_load", "F"]
OPTIONAL_OUTPUTS = ["Fc", "i", "u", "z", "y", "force_error"]


def quarter_car_subsystems():
    """The vehicle: the two masses with the spring and the tyre, the
    damper's stroke between them, and the ride outputs."""
    return [quarter_car(), suspension_stroke(), ride_outputs()]


def quarter_car_diagram(damper, road, controller=(), params=None,
                        name="quarter_car_ride"):
    """The quarter car on ``road`` with ``damper`` between body and wheel,
    commanded by ``controller``.

    Parameters
    ----------
    damper : control.InputOutputSystem
        Inputs ``x``, ``xdot`` and, for an MR damper, ``i``; output ``F``
        (and possibly ``u``, ``z``, ``y``).
    road : control.NonlinearIOSystem
        A source with outputs ``zr``, ``zr_dot``.
    controller : sequence of control.InputOutputSystem
        The blocks that make the current ``i`` from the car's signals (an
        outer law and the Eq 3.1 loop, or one current law); none for a
        passive damper, whose ``i`` is then the diagram's input.
    params : mapping, optional
        Overrides of the vehicle's ``ms``, ``mu``, ``ks``, ``kt``
        (:data:`mrdamper.constants.vehicle.QUARTER_CAR` by default), the
        damper's
        and the controller's parameters.

    Returns
    -------
    control.InterconnectedSystem
        Input ``i`` for a passive MR damper, else none; outputs
        :data:`OUTPUTS` and those of :data:`OPTIONAL_OUTPUTS` the damper
        and controller give.
    """
    systems = [road] + quarter_car_subsystems() + list(controller) + [damper]
    produced = {s for system in systems for s in system.output_labels}
    inputs = [s for s in damper.input_labels if s not in produced]
    outputs = OUTPUTS + [s for s in OPTIONAL_OUTPUTS if s in produced]
    unused = [f"{system.name}.{s}" for system in systems
              for s in system.output_labels if s not in outputs]
    defaults = [dict(system.params) for system in systems]
    return ct.interconnect(
        systems, inplist=inputs, inputs=inputs, outlist=outputs,
        outputs=outputs, ignore_outputs=unused,
        params=merge_params(params, *defaults, QUARTER_CAR), name=name)
