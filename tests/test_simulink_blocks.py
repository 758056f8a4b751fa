"""The Simulink-level decompositions the Chapter 3 drawings show
(:mod:`mrdamper.reports.simulink_blocks`), checked against the blocks' own
equations: the decomposed block graph, evaluated by the module's
interpreter at random inputs, states and parameters, gives the outputs and
state derivatives of the block's ``outfcn`` and ``updfcn``; and a
decomposition with one sign, operation or value changed does not."""

from dataclasses import replace

import numpy as np
import pytest

from mrdamper.blocks import block_of
from mrdamper.engine.interconnects import subsystems
from mrdamper.reports.block_diagrams import DIAGRAMS, FIGURES
from mrdamper.reports.simulink_blocks import (DECOMPOSITIONS, Decomposition,
                                              Element, decomposition, evaluate,
                                              mismatch)

POINTS = 40


def leaf_blocks():
    """Every leaf block of the drawn diagrams with a decomposition, once
    per (diagram, block), with the diagram's parameters."""
    found = []
    for name, build in DIAGRAMS.items():
        diagram = build()
        for block in subsystems(diagram):
            if decomposition(block) is not None:
                found.append(pytest.param(block, dict(diagram.params),
                                          id=f"{name.split('.')[-1]}."
                                          f"{block.name}"))
    return found


def random_points(system, params, rng, count=POINTS):
    """``count`` (inputs, states, params) at random: each parameter the
    diagram's scaled by 0.5-2 (a zero one drawn afresh, so that x0 counts),
    n in 1.2-3.5, inputs and states in +-2 (the damping inputs c0, c1 of
    Eq 2.7 positive, as every valid set has them)."""
    points = []
    for _ in range(count):
        p = {k: (v * rng.uniform(0.5, 2.0) if v else rng.uniform(-1, 1))
             for k, v in params.items() if isinstance(v, (int, float))}
        if "n" in p:
            p["n"] = rng.uniform(1.2, 3.5)
        inputs = {s: (rng.uniform(0.1, 2.0) if s in ("c0", "c1")
                      else rng.uniform(-2.0, 2.0))
                  for s in system.input_labels}
        states = {s: rng.uniform(-2.0, 2.0) for s in system.state_labels}
        points.append((inputs, states, p))
    return points


def worst(system, decomp, points):
    return max(mismatch(system, decomp, i, x, p) for i, x, p in points)


@pytest.mark.parametrize("system, params", leaf_blocks())
def test_decomposition_is_the_blocks_equation(system, params):
    """Outputs and state derivatives of the Simulink blocks agree with the
    block's kernels to rounding at 40 random points."""
    decomp = decomposition(system)
    rng = np.random.default_rng(abs(hash(system.name)) % 2**32)
    points = random_points(system, params, rng)
    assert worst(system, decomp, points) < 1e-9
    # the decomposition has the block's ports and states, no more
    assert {e.signal for e in decomp.of_kind("Inport")} == set(
        system.input_labels)
    assert {e.signal for e in decomp.of_kind("Outport")} == set(
        system.output_labels)
    assert {e.signal for e in decomp.of_kind("Integrator")} == set(
        system.state_labels)


def mutants(decomp):
    """The decomposition with one thing changed each: a Sum's sign or a
    Product's operation flipped (but for a factor sign(.), whose division
    is its product), a Gain's or Constant's value changed, a Pow's inputs
    swapped."""
    flip = {"+": "-", "-": "+", "*": "/", "/": "*"}
    for k, e in enumerate(decomp.elements):
        changed = []
        if e.kind in ("Sum", "Product"):
            for j in range(len(e.ops)):
                if decomp.by_id[e.inputs[j]].kind == "Sign":
                    continue
                ops = e.ops[:j] + flip[e.ops[j]] + e.ops[j + 1:]
                changed.append((f"{e.id} ops {ops}", replace(e, ops=ops)))
        if e.kind in ("Gain", "Constant"):
            changed.append((f"{e.id} value", replace(
                e, value=f"1.5*({e.value})+0.25")))
        if e.kind == "Pow":
            changed.append((f"{e.id} swapped", replace(
                e, inputs=e.inputs[::-1])))
        for what, mutant in changed:
            elements = list(decomp.elements)
            elements[k] = mutant
            yield what, Decomposition(tuple(elements), decomp.note)


@pytest.mark.parametrize("system, params", leaf_blocks())
def test_every_sign_and_value_of_a_decomposition_counts(system, params):
    """The check above can fail: each mutant of the decomposition misses
    the block's equation at some of the random points."""
    decomp = decomposition(system)
    rng = np.random.default_rng(1)
    points = random_points(system, params, rng)
    missed = [what for what, mutant in mutants(decomp)
              if worst(system, mutant, points) < 1e-6]
    assert not missed, missed
    assert list(mutants(decomp)), "nothing to mutate"


def test_every_subsystem_figure_has_its_blocks_decomposed():
    """Figs 3.6-3.10 and 3.12-3.18 are drawn from decompositions: each of
    their blocks has one."""
    numbered = {f.number: f for f in FIGURES}
    subsystem_figures = [f"3.{k}" for k in range(6, 19) if k != 11]
    for number in subsystem_figures:
        figure = numbered[number]
        assert figure.blocks, number
        blocks = {b.name: b for b in subsystems(DIAGRAMS[figure.diagram]())}
        for name in figure.blocks:
            assert decomposition(blocks[name]) is not None, (number, name)
    builders = {block_of(b).builder for f in FIGURES if f.blocks
                for b in subsystems(DIAGRAMS[f.diagram]())
                if b.name in f.blocks and block_of(b)}
    assert builders <= set(DECOMPOSITIONS)


def test_the_interpreter_computes_each_kind():
    """The interpreter's own arithmetic, by hand."""
    decomp = Decomposition((
        Element("in_a", "Inport", signal="a"),
        Element("in_b", "Inport", signal="b"),
        Element("k", "Constant", value="n-1"),
        Element("g", "Gain", ("in_a",), value="2*n"),
        Element("s", "Sum", ("g", "in_b", "k"), ops="+-+"),
        Element("p", "Product", ("s", "in_b"), ops="*/"),
        Element("abs", "Abs", ("in_b",)),
        Element("pow", "Pow", ("abs", "k")),
        Element("sign", "Sign", ("in_b",)),
        Element("sat", "Saturation", ("p",), limits=("lo", "hi")),
        Element("x", "Integrator", ("pow",), signal="x"),
        Element("out_p", "Outport", ("p",), signal="p"),
        Element("out_sat", "Outport", ("sat",), signal="sat"),
        Element("out_sign", "Outport", ("sign",), signal="sign"),
        Element("out_x", "Outport", ("x",), signal="x"),
    ))
    outputs, rates = evaluate(decomp, {"a": 1.0, "b": -2.0}, {"x": 7.0},
                              {"n": 3.0, "lo": 0.0, "hi": 1.0})
    assert outputs["p"] == pytest.approx((6.0 + 2.0 + 2.0) / -2.0)
    assert outputs["sat"] == 0.0 and outputs["sign"] == -1.0
    assert outputs["x"] == 7.0 and rates["x"] == pytest.approx(4.0)
    with pytest.raises(ValueError):
        Element("s", "Sum", ("a", "b"), ops="+")
    with pytest.raises(ValueError):
        Decomposition((Element("g", "Gain", ("missing",), value="1"),))
