"""The signals of any ``control.TimeResponseData``, with their
descriptions and units, as the figures (:mod:`mrdamper.reports.figures`) and
the
Rerun traces (:mod:`mrdamper.reports.traces`) of a user's own diagram
name them."""

from mrdamper.constants.units import SIGNALS


def response_signals(response, units=None):
    """The signal table of any ``control.TimeResponseData``: every output,
    input and state label, in that order, each once; described and in the
    unit the project gives it where it is one of :data:`SIGNALS` (unless
    ``units`` says otherwise), else in the unit ``units`` gives (``"-"``
    where none is given)."""
    units = dict(units or {})
    names = []
    for labels in (response.output_labels, response.input_labels,
                   getattr(response, "state_labels", None)):
        names += [n for n in (labels or ()) if n not in names]
    unknown = sorted(set(units) - set(names))
    if unknown:
        raise ValueError(f"units: no signal {', '.join(map(repr, unknown))} "
                         f"in the response (its signals: {', '.join(names)})")
    table = {}
    for name in names:
        what, unit = SIGNALS.get(name, (name, "-"))
        table[name] = (what, units.get(name, unit))
    return table
