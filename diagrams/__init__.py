"""Diagrams: the thesis's Simulink models, wired by signal name with
``control.interconnect``. Wiring only; every equation lives in
:mod:`mrdamper.blocks`.
"""


#: What a damper diagram outputs unless asked for more: the force, as a
#: python-control user wires a damper into a structure or a car.
DEFAULT_OUTPUTS = ("F",)


def damper_outputs(outputs, signals, damper):
    """The outputs of a damper diagram: ``outputs`` names them, from
    ``signals`` (every signal the diagram ``damper`` can give, in its order);
    ``"all"`` gives every one, the default :data:`DEFAULT_OUTPUTS` the force
    alone. A name that is not a signal is a ``ValueError`` listing them."""
    if isinstance(outputs, str):
        outputs = list(signals) if outputs == "all" else [outputs]
    outputs = list(outputs)
    unknown = [s for s in outputs if s not in signals]
    if unknown or not outputs or len(set(outputs)) < len(outputs):
        raise ValueError(
            f"outputs: {', '.join(map(repr, unknown)) or repr(outputs)} "
            f"is not a list of distinct signals of the {damper}; it gives "
            f"{', '.join(signals)}, or 'all'")
    return outputs


def unread_outputs(subsystems, signals, outputs):
    """The ``signals`` no subsystem reads and ``outputs`` leaves out: the
    damper's ``ignore_outputs``, so a damper giving F alone does not warn
    of its own internal signals."""
    read = {s for system in subsystems for s in system.input_labels}
    return [s for s in signals if s not in outputs and s not in read]


def merge_params(params, *defaults):
    """The ``defaults`` mappings, in order, overridden by ``params``, checked
    against the physical ranges
    (:func:`mrdamper.constants.validation.validate_params`
    raises ``ParameterError`` naming the parameter)."""
    from mrdamper.constants.validation import validate_params
    merged = {}
    for mapping in defaults:
        merged.update(mapping)
    merged.update(params or {})
    return validate_params(merged)
