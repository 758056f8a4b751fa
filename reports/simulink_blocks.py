"""The Chapter 3 subsystems as Simulink draws them: Gain, Sum, Product,
Abs, Math Function (pow), Integrator, Constant, In and Out blocks.

Each leaf block of the thesis's figures has its Simulink-level
decomposition here, as data: a :class:`Decomposition` of
:class:`Element` s, keyed by the block's builder (:data:`DECOMPOSITIONS`).
:func:`evaluate` is a small interpreter of that data (the values at each
block's output for given inputs, states and parameters, and the inputs of
the integrators, the state derivatives), so the decomposition can be
checked against the block's own kernels (``tests/test_simulink_blocks.py``
does, at random inputs, states and parameters): what
:mod:`mrdamper.reports.block_diagrams` draws for Figs 3.6-3.10 and 3.12-3.18 is
that checked data, not a second copy of the equations.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from mrdamper.blocks import block_of
from mrdamper.studies.errata import MISPRINTS

#: The Simulink library block each kind stands for, and what it computes.
KINDS = {
    "Inport": "In1: a signal entering the subsystem",
    "Outport": "Out1: a signal leaving the subsystem",
    "Constant": "Constant: value (a parameter, or an expression of them)",
    "Gain": "Gain: value x in1",
    "Sum": "Sum: in1, in2, ... added with the signs of its list",
    "Product": "Product: in1, in2, ... multiplied ('*') or divided ('/')",
    "Abs": "Abs: |in1|",
    "Pow": "Math Function pow: in1 ^ in2",
    "Sign": "Sign: sign(in1) (0 at 0)",
    "Saturation": "Saturation: in1 clipped to [lower, upper]",
    "Integrator": "Integrator 1/s: output the state, input its derivative",
}


@dataclass(frozen=True)
class Element:
    """One Simulink block of a decomposition.

    ``id`` names it within its decomposition; ``inputs`` are the ids of the
    elements feeding its input ports, in port order. ``value`` is a Gain's
    or a Constant's value (a parameter name or an expression of parameter
    names and numbers, as a Simulink dialog takes it); ``ops`` a Sum's
    signs (``"+-"``) or a Product's operations (``"*/"``); ``signal`` the
    signal of an Inport or Outport, or the state of an Integrator;
    ``initial`` an Integrator's initial condition; ``limits`` a
    Saturation's (lower, upper) parameter names.
    """
    id: str
    kind: str
    inputs: tuple = ()
    value: str = ""
    ops: str = ""
    signal: str = ""
    initial: float = 0.0
    limits: tuple = ()

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"unknown Simulink block kind {self.kind!r}")
        if self.kind in ("Sum", "Product") and len(self.ops) != len(
                self.inputs):
            raise ValueError(f"{self.id}: {len(self.inputs)} inputs, "
                             f"signs {self.ops!r}")


@dataclass(frozen=True)
class Decomposition:
    """A leaf block as Simulink blocks: its elements, and a note the
    drawing prints beside them (where the block departs from the
    thesis's printed equation)."""
    elements: tuple
    note: str = ""
    by_id: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        ids = [e.id for e in self.elements]
        if len(set(ids)) != len(ids):
            raise ValueError(f"repeated element ids in {ids}")
        object.__setattr__(self, "by_id", {e.id: e for e in self.elements})
        for e in self.elements:
            for source in e.inputs:
                if source not in self.by_id:
                    raise ValueError(f"{e.id} is fed by unknown {source!r}")

    def of_kind(self, kind):
        return [e for e in self.elements if e.kind == kind]


# -- the interpreter ----------------------------------------------------------

#: What a Constant's or a Gain's value may hold besides parameter names.
_ARITHMETIC = {"__builtins__": {}}


def value_of(expression, params):
    """A Gain's or Constant's value: a number, a parameter name or an
    arithmetic expression of them (``n-1``)."""
    return float(eval(compile(expression, "<value>", "eval"), _ARITHMETIC,
                      dict(params)))


def _compute(element, args, params):
    kind = element.kind
    if kind == "Constant":
        return value_of(element.value, params)
    if kind == "Gain":
        return value_of(element.value, params) * args[0]
    if kind == "Sum":
        return sum(a if op == "+" else -a for op, a in zip(element.ops, args))
    if kind == "Product":
        result = 1.0
        for op, a in zip(element.ops, args):
            result = result * a if op == "*" else result / a
        return result
    if kind == "Abs":
        return abs(args[0])
    if kind == "Pow":
        return args[0] ** args[1]
    if kind == "Sign":
        return float((args[0] > 0) - (args[0] < 0))
    if kind == "Saturation":
        lower, upper = (value_of(v, params) for v in element.limits)
        return min(max(args[0], lower), upper)
    if kind == "Outport":
        return args[0]
    raise ValueError(f"{element.id}: {kind} has no value of its inputs")


def evaluate(decomposition, inputs, states, params):
    """The decomposition evaluated once.

    Parameters
    ----------
    inputs : mapping
        Each Inport's signal -> its value.
    states : mapping
        Each Integrator's state -> its value (the Integrator's output).
    params : mapping
        Parameter values, by name.

    Returns
    -------
    outputs, derivatives : dict
        Each Outport's signal -> its value; each Integrator's state -> its
        input (the state's derivative).
    """
    values = {}

    def value(ident, path=()):
        if ident in values:
            return values[ident]
        if ident in path:
            raise ValueError(f"algebraic loop through {ident}")
        element = decomposition.by_id[ident]
        if element.kind == "Inport":
            result = float(inputs[element.signal])
        elif element.kind == "Integrator":
            result = float(states[element.signal])
        else:
            args = [value(s, path + (ident,)) for s in element.inputs]
            result = _compute(element, args, params)
        values[ident] = result
        return result

    outputs = {e.signal: value(e.id) for e in decomposition.of_kind("Outport")}
    derivatives = {e.signal: value(e.inputs[0])
                   for e in decomposition.of_kind("Integrator")}
    return outputs, derivatives


# -- the decompositions, by builder -------------------------------------------

def E(id, kind, *inputs, **attrs):
    """An :class:`Element`, its inputs given in port order."""
    return Element(id, kind, tuple(inputs), **attrs)


def _inport(signal):
    return E(f"in_{signal}", "Inport", signal=signal)


def _outport(signal, source):
    return E(f"out_{signal}", "Outport", source, signal=signal)


def current_filter(system):
    """Eq 2.4, du/dt = -eta (u - i): i - u, times eta, integrated."""
    return Decomposition((
        _inport("i"),
        E("error", "Sum", "in_i", "u", ops="+-"),
        E("rate", "Gain", "error", value="eta"),
        E("u", "Integrator", "rate", signal="u"),
        _outport("u", "u"),
    ))


def scheduled_coefficient(system):
    """Eq 2.3 / 2.8, coefficient = offset + slope u."""
    offset, slope = block_of(system).params
    (coefficient,) = system.output_labels
    return Decomposition((
        _inport("u"),
        E("slope", "Gain", "in_u", value=slope),
        E("offset", "Constant", value=offset),
        E("sum", "Sum", "offset", "slope", ops="++"),
        _outport(coefficient, "sum"),
    ))


def hysteresis(system):
    """Eq 2.2 / 2.6, dz/dt = -gamma |v| z |z|^(n-1) - beta v |z|^n + A v."""
    (v,) = system.input_labels
    return Decomposition((
        _inport(v),
        E("abs_v", "Abs", f"in_{v}"),
        E("abs_z", "Abs", "z"),
        E("n_1", "Constant", value="n-1"),
        E("n", "Constant", value="n"),
        E("pow_n_1", "Pow", "abs_z", "n_1"),
        E("pow_n", "Pow", "abs_z", "n"),
        E("gamma_term", "Product", "abs_v", "z", "pow_n_1", ops="***"),
        E("beta_term", "Product", f"in_{v}", "pow_n", ops="**"),
        E("gamma", "Gain", "gamma_term", value="gamma"),
        E("beta", "Gain", "beta_term", value="beta"),
        E("A", "Gain", f"in_{v}", value="A"),
        E("rate", "Sum", "gamma", "beta", "A", ops="--+"),
        E("z", "Integrator", "rate", signal="z"),
        _outport("z", "z"),
    ))


def relative_velocity(system):
    """xdot_rel = xdot - ydot (Eq 2.6's argument)."""
    return Decomposition((
        _inport("xdot"), _inport("ydot"),
        E("sum", "Sum", "in_xdot", "in_ydot", ops="+-"),
        _outport("xdot_rel", "sum"),
    ))


def internal_displacement(system):
    """Eq 2.7, dy/dt = (alpha z + c0 xdot + k0 (x - y)) / (c0 + c1)."""
    return Decomposition((
        *(_inport(s) for s in ("z", "x", "xdot", "alpha", "c0", "c1")),
        E("alpha_z", "Product", "in_alpha", "in_z", ops="**"),
        E("c0_xdot", "Product", "in_c0", "in_xdot", ops="**"),
        E("stretch", "Sum", "in_x", "y", ops="+-"),
        E("k0", "Gain", "stretch", value="k0"),
        E("numerator", "Sum", "alpha_z", "c0_xdot", "k0", ops="+++"),
        E("damping", "Sum", "in_c0", "in_c1", ops="++"),
        E("ydot", "Product", "numerator", "damping", ops="*/"),
        E("y", "Integrator", "ydot", signal="y"),
        _outport("y", "y"),
        _outport("ydot", "ydot"),
    ))


def _printed_eq_2_5():
    """The errata's entry on Eq 2.5
    (:data:`mrdamper.studies.errata.MISPRINTS`)."""
    return next(m for m in MISPRINTS if m.startswith("Eq 2.5 prints"))


def spencer_force(system):
    """Eq 2.5 as built, Spencer's F = c1 ydot + k1 (x - x0), with the
    printed form and the erratum as the drawing's note."""
    return Decomposition((
        _inport("c1"), _inport("ydot"), _inport("x"),
        E("c1_ydot", "Product", "in_c1", "in_ydot", ops="**"),
        E("x0", "Constant", value="x0"),
        E("stretch", "Sum", "in_x", "x0", ops="+-"),
        E("k1", "Gain", "stretch", value="k1"),
        E("sum", "Sum", "c1_ydot", "k1", ops="++"),
        _outport("F", "sum"),
    ), note="Not the printed Eq 2.5. Erratum: " + _printed_eq_2_5())


def bouc_wen_force(system):
    """Eq 2.1, F = alpha z + c0 xdot + k0 (x - x0)."""
    return Decomposition((
        *(_inport(s) for s in ("alpha", "c0", "k0", "z", "x", "xdot")),
        E("alpha_z", "Product", "in_alpha", "in_z", ops="**"),
        E("c0_xdot", "Product", "in_c0", "in_xdot", ops="**"),
        E("x0", "Constant", value="x0"),
        E("stretch", "Sum", "in_x", "x0", ops="+-"),
        E("k0_term", "Product", "in_k0", "stretch", ops="**"),
        E("sum", "Sum", "alpha_z", "c0_xdot", "k0_term", ops="+++"),
        _outport("F", "sum"),
    ))


def force_tracking_controller(system):
    """Eq 3.1, i = sat(B (Fc - G Fd) sign(Fd), Imin, Imax), and the force
    error Fc - G Fd."""
    return Decomposition((
        _inport("Fc"), _inport("F"),
        E("G", "Gain", "in_F", value="gain_g"),
        E("error", "Sum", "in_Fc", "G", ops="+-"),
        E("B", "Gain", "error", value="gain_b"),
        E("sign", "Sign", "in_F"),
        E("command", "Product", "B", "sign", ops="**"),
        E("limit", "Saturation", "command", limits=("i_min", "i_max")),
        _outport("i", "limit"),
        _outport("force_error", "error"),
    ))


#: Builder of a leaf block -> its decomposition (a function of the built
#: system, whose signal and parameter names it takes).
DECOMPOSITIONS = {
    "mrdamper.blocks.dynamics.current_filter": current_filter,
    "mrdamper.blocks.static_maps.scheduled_coefficient": scheduled_coefficient,
    "mrdamper.blocks.dynamics.hysteresis": hysteresis,
    "mrdamper.blocks.static_maps.relative_velocity": relative_velocity,
    "mrdamper.blocks.dynamics.internal_displacement": internal_displacement,
    "mrdamper.blocks.static_maps.spencer_force": spencer_force,
    "mrdamper.blocks.static_maps.bouc_wen_force": bouc_wen_force,
    "mrdamper.blocks.control.force_tracking_controller":
        force_tracking_controller,
}


def decomposition(system):
    """The Simulink-level :class:`Decomposition` of a leaf block, or None
    where the table has none (a diagram, a source)."""
    block = block_of(system)
    if block is None or block.builder not in DECOMPOSITIONS:
        return None
    return DECOMPOSITIONS[block.builder](system)


def block_functions(system, params):
    """The block's own functions at a point, for checking a decomposition:
    ``(outputs, derivatives)`` of ``(inputs, states)`` dicts, from the
    system's ``outfcn`` and ``updfcn`` (python-control's ``f(t, x, u,
    params)`` around the block's kernels) at time 0; without an output
    function the outputs are the states."""
    def functions(inputs, states):
        u = [inputs[s] for s in system.input_labels]
        x = [states[s] for s in system.state_labels]
        u, x = np.array(u, dtype=float), np.array(x, dtype=float)
        out = (system.outfcn(0.0, x, u, params)
               if system.outfcn is not None else x)
        rates = system.updfcn(0.0, x, u, params) if system.nstates else []
        return (dict(zip(system.output_labels, map(float, out))),
                dict(zip(system.state_labels, map(float, rates))))
    return functions


def mismatch(system, decomposition, inputs, states, params):
    """The largest relative difference between the decomposition and the
    block's own functions at one point (inputs and states by signal)."""
    mine = evaluate(decomposition, inputs, states, params)
    theirs = block_functions(system, params)(inputs, states)
    worst = 0.0
    for got, want in zip(mine, theirs):
        if set(got) != set(want):
            return math.inf
        for key, value in want.items():
            worst = max(worst, abs(got[key] - value) / max(1.0, abs(value)))
    return worst
