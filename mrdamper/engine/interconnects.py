"""python-control's internals, read in one place.

The compiled path (:mod:`mrdamper.engine.fastpath`), the gathering of
discontinuities and the report's drawings
(:mod:`mrdamper.reports.block_diagrams`)
need to know how an ``InterconnectedSystem`` is wired, which python-control
keeps in attributes it does not document as public: ``syslist``,
``syslist_index``, ``input_offset``, ``state_offset``, ``connect_map``,
``input_map`` and ``output_map``, and the parameter rule of
``_update_params``. Everything else uses the public ``dynamics`` and
``output`` methods. This module is the only one that reads them; it checks
their layout when it reads them and raises :class:`LayoutError`, naming
what changed and the version the project is tested with, instead of letting
a newer python-control give wrong wiring silently. ``pyproject.toml``
caps python-control at the tested minor version.
"""

from dataclasses import dataclass

import numpy as np
import control as ct

#: The python-control minor version the project is tested with.
TESTED_VERSION = "0.10"


class LayoutError(RuntimeError):
    """python-control keeps an interconnect's wiring in another form than
    the one this project reads."""

    def __init__(self, what):
        self.what = what
        super().__init__(
            f"python-control {ct.__version__}: {what}; mrdamper reads "
            f"InterconnectedSystem's wiring as python-control "
            f"{TESTED_VERSION}.x keeps it (mrdamper/engine/interconnects.py), so "
            f"install control {TESTED_VERSION}.x or update that module")

    def __reduce__(self):
        return type(self), (self.what,)


def is_interconnect(system):
    return isinstance(system, ct.InterconnectedSystem)


@dataclass(frozen=True)
class Layout:
    """The wiring of one interconnect level.

    Attributes
    ----------
    subsystems : list of (str, system)
        The stacked subsystems with their names inside the interconnect.
    input_offset, state_offset : list of int
        Where each subsystem's inputs and states start in the stacked
        vectors.
    connect_map : ndarray, shape (subsystem inputs, subsystem outputs)
        Subsystem inputs from subsystem outputs.
    input_map : ndarray, shape (subsystem inputs, inputs)
        Subsystem inputs from the interconnect's inputs.
    output_map : ndarray, shape (outputs, subsystem outputs + inputs)
        The interconnect's outputs from the subsystem outputs and inputs.
    """
    subsystems: list
    input_offset: list
    state_offset: list
    connect_map: np.ndarray
    input_map: np.ndarray
    output_map: np.ndarray


def _attribute(system, name):
    if not hasattr(system, name):
        raise LayoutError(f"an InterconnectedSystem has no attribute {name!r}")
    return getattr(system, name)


def layout(system):
    """The :class:`Layout` of an interconnect, checked.

    Raises
    ------
    LayoutError
        If an attribute is missing or its shape does not match the
        subsystems' signal counts.
    """
    syslist = list(_attribute(system, "syslist"))
    index = dict(_attribute(system, "syslist_index"))
    names = {position: name for name, position in index.items()}
    if sorted(names) != list(range(len(syslist))):
        raise LayoutError("syslist_index does not number every subsystem")
    n_in = sum(s.ninputs for s in syslist)
    n_out = sum(s.noutputs for s in syslist)
    maps = {"connect_map": (n_in, n_out), "input_map": (n_in, system.ninputs),
            "output_map": (system.noutputs, n_out + n_in)}
    arrays = {}
    for name, shape in maps.items():
        value = np.asarray(_attribute(system, name))
        if value.shape != shape:
            raise LayoutError(f"{name} has shape {value.shape}, expected "
                              f"{shape} from the subsystems' signals")
        arrays[name] = value
    offsets = {}
    for name, count in (("input_offset", "ninputs"),
                        ("state_offset", "nstates")):
        value = list(_attribute(system, name))
        expected = list(np.cumsum([0] + [getattr(s, count)
                                         for s in syslist[:-1]]))
        if value != expected:
            raise LayoutError(f"{name} is {value}, expected the running sum "
                              f"of the subsystems' {count}, {expected}")
        offsets[name] = value
    return Layout([(names[k], s) for k, s in enumerate(syslist)],
                  offsets["input_offset"], offsets["state_offset"],
                  arrays["connect_map"], arrays["input_map"],
                  arrays["output_map"])


def subsystems(system):
    """The stacked subsystems of one interconnect level."""
    return [sub for _, sub in layout(system).subsystems]


def leaf_functions(leaf):
    """A leaf's update and output functions, ``f(t, x, u, params)`` (None
    where it has none)."""
    return _attribute(leaf, "updfcn"), _attribute(leaf, "outfcn")


def resolve_params(system, passed, out=None):
    """Each leaf's parameter dict, as python-control passes it
    (``InterconnectedSystem._update_params``): a leaf's own parameters
    updated with what its interconnect passes down, and an interconnect
    passes each subsystem ``sub.params | self.params | passed``.

    Returns
    -------
    list of dict
        One per leaf, depth first in stacking order.
    """
    out = [] if out is None else out
    if is_interconnect(system):
        for _, sub in layout(system).subsystems:
            local = dict(sub.params)
            local.update(system.params)
            local.update(passed)
            resolve_params(sub, local, out)
    else:
        local = dict(system.params)
        local.update(passed)
        out.append(local)
    return out


def plain_functions(system, params, u):
    """python-control's own right-hand side and output of ``system`` at
    the fixed input vector ``u``, with ``params`` applied, as
    ``control.input_output_response`` calls them: ``rhs(t, x)`` and
    ``output(t, x)``."""
    system._update_params(params)

    def rhs(t, x):
        return system._rhs(t, x, u)

    def output(t, x):
        return system._out(t, x, u)
    return rhs, output


@dataclass(frozen=True)
class Wire:
    """One connection of an interconnect level: block to block, diagram
    input to block (``source`` empty) or block to diagram output
    (``target`` empty)."""
    source: str
    target: str
    signal: str
    gain: float = 1.0


def wires(diagram):
    """Every connection of one interconnect level, as :class:`Wire` s."""
    wiring = layout(diagram)
    blocks = [s for _, s in wiring.subsystems]
    names = [n for n, _ in wiring.subsystems]
    in_owner = [(n, label) for n, b in zip(names, blocks)
                for label in b.input_labels]
    out_owner = [(n, label) for n, b in zip(names, blocks)
                 for label in b.output_labels]
    found = []
    for i, j in zip(*np.nonzero(wiring.connect_map)):
        found.append(Wire(out_owner[j][0], in_owner[i][0], out_owner[j][1],
                          float(wiring.connect_map[i, j])))
    for i, k in zip(*np.nonzero(wiring.input_map)):
        found.append(Wire("", in_owner[i][0], diagram.input_labels[k],
                          float(wiring.input_map[i, k])))
    for m, j in zip(*np.nonzero(wiring.output_map)):
        if j < len(out_owner):
            found.append(Wire(out_owner[j][0], "", diagram.output_labels[m],
                              float(wiring.output_map[m, j])))
    return found
