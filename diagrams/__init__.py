"""Diagrams: the thesis's Simulink models, wired by signal name with
``control.interconnect``. Wiring only; every equation lives in
:mod:`mrdamper.blocks`.
"""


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
