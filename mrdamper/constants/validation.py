"""Physical ranges of every parameter, checked before anything runs.

A bad value raises :class:`ParameterError` naming the parameter, its value
and the allowed range; the command line turns it into exit status 2 and one
line on stderr.
"""

import math

from mrdamper.constants.errors import InputError
from mrdamper.models import registry


class ParameterError(InputError):
    """A parameter outside its allowed range."""

    def __init__(self, name, value, allowed):
        self.name, self.value, self.allowed = name, value, allowed
        super().__init__(f"parameter {name} = {value!r} is outside the "
                         f"allowed range: {allowed}")

    def __reduce__(self):
        # pickled as made (a worker's error reaches its pool's caller)
        return type(self), (self.name, self.value, self.allowed)


def _at_least(low):
    return (lambda v: v >= low), f"a finite number >= {low:g}"


def _above(low):
    return (lambda v: v > low), f"a finite number > {low:g}"


_ANY = ((lambda v: True), "a finite number")

#: Allowed range of each named parameter (any other must be finite).
RANGES = {
    "eta": _above(0.0),            # filter rate, 1/s (Eq 2.4)
    "n": _at_least(1.0),           # Bouc-Wen exponent (Eq 2.2)
    "A": _above(0.0),              # Eq 2.2: z_max = (A / (beta + gamma))^(1/n)
    "beta": _ANY, "gamma": _ANY,   # with beta + gamma > 0, checked below
    "alpha_a": _at_least(0.0), "alpha_b": _at_least(0.0),
    "c0a": _at_least(0.0), "c0b": _at_least(0.0),
    "c1a": _above(0.0), "c1b": _at_least(0.0),
    "k0a": _at_least(0.0), "k0b": _at_least(0.0),
    "k0": _at_least(0.0), "k1": _at_least(0.0), "x0": _ANY,
    # every model's offset; the other models' own (mrdamper.models)
    "f0": _ANY,
    **{name: {"at_least": _at_least, "above": _above}[kind](low)
       for model in registry().values()
       for name, (kind, low) in model.ranges.items()},
    "X": _at_least(0.0), "omega": _above(0.0),
    "Fc_amplitude": _above(0.0), "Fc_period": _above(0.0), "Fc_phase": _ANY,
    "gain_b": _ANY, "gain_g": _ANY, "i_min": _ANY, "i_max": _ANY,
}


def _numbers(name, value, allowed):
    """The numbers of a parameter's value: itself, or every entry of an
    array of numbers (a gain matrix, as python-control's ``params`` take
    it)."""
    try:
        return [float(value)]
    except (TypeError, ValueError):
        pass
    import numpy as np
    try:
        entries = [float(v) for v in np.asarray(value).reshape(-1)]
    except (TypeError, ValueError):
        entries = []
    if not entries:
        raise ParameterError(name, value, f"{allowed}, or an array of them")
    return entries


def validate_params(params):
    """Check every parameter of ``params`` (a mapping) against
    :data:`RANGES` (every entry of an array parameter) and the joint
    conditions beta + gamma > 0 and i_min <= i_max; returns ``params``
    unchanged.

    Raises
    ------
    ParameterError
        For the first parameter out of range.
    """
    for name, value in params.items():
        accept, allowed = RANGES.get(name, _ANY)
        for number in _numbers(name, value, allowed):
            if not math.isfinite(number) or not accept(number):
                raise ParameterError(name, value, allowed)
    if "beta" in params and "gamma" in params:
        total = float(params["beta"]) + float(params["gamma"])
        if not total > 0:
            raise ParameterError(
                "beta + gamma", total,
                "> 0, so that z_max = (A / (beta + gamma))^(1/n) exists")
    if "i_min" in params and "i_max" in params:
        if not float(params["i_min"]) <= float(params["i_max"]):
            raise ParameterError("i_min", params["i_min"],
                                 f"<= i_max = {params['i_max']!r}")
    return params


def check_command(option, value, unit):
    """Raise :class:`InputError` naming ``option`` unless ``value`` lies in
    the damper's command range for ``unit``
    (:data:`mrdamper.constants.units.COMMAND_RANGES`: 0-5 A, or the
    driver's 0-2.25 V)."""
    from mrdamper.constants.units import COMMAND_RANGES
    low, high = COMMAND_RANGES[unit]
    if not low <= value <= high:
        raise InputError(f"{option}: {value:g} {unit} is outside the "
                         f"damper's command range, {low:g}-{high:g} {unit}")
