"""The subsystem figures of Chapter 3 (Figs 3.6-3.10, 3.12-3.18) as
Simulink draws a subsystem opened: Gain triangles, Sums with their signs,
Products, Abs, Math Function pow, Integrators 1/s with their initial
conditions, Constants, and In and Out ports named by their signals and by
the blocks the diagram wires them to. What is drawn is each block's
decomposition of :mod:`mrdamper.reports.simulink_blocks`, the data its test
checks
against the block's kernels.
"""

import graphviz

from mrdamper.engine.interconnects import subsystems, wires
from mrdamper.reports.drawing_text import (FONT, GREY, INK, WRAP_DETAIL,
                                           escaped, wrapped, block_equation,
                                           block_parameters, builder_of,
                                           reaches)
from mrdamper.reports.simulink_blocks import decomposition

#: Font sizes (pt) the drawings set: a block's text, the small text (port
#: numbers, signs, where a signal comes from and goes to), an equation.
#: Printed at :func:`print_scale`, the smallest stays at 8 pt or more.
TEXT_PT, SMALL_PT, EQUATION_PT = 11, 9, 10


#: Unicode for a Sum's and a Product's port signs, as Simulink prints them.
SIGNS = {"+": "+", "-": "\u2212", "*": "\u00d7", "/": "\u00f7"}


def _font(text, size=TEXT_PT, colour=INK, face=None, bold=False):
    face = f' face="{face}"' if face else ""
    body = f"<b>{escaped(text)}</b>" if bold else escaped(text)
    return (f'<font point-size="{size:g}" color="{colour}"{face}>{body}'
            '</font>')


def _element_node(element, notes=()):
    """Graphviz attributes of one Simulink block: a triangle for a Gain,
    a rounded box for an In or Out port, a box with its input ports down
    its left edge for the others."""
    kind = element.kind
    if kind == "Gain":
        return {"shape": "triangle", "orientation": "270", "margin": "0.02",
                "label": element.value, "fontsize": f"{TEXT_PT}",
                "color": INK, "fontcolor": INK, "fillcolor": "#eef3f8",
                "style": "filled", "height": "0.55", "width": "0.55"}
    if kind in ("Inport", "Outport"):
        rows = [f'<tr><td>{_font(element.signal, bold=True)}</td></tr>']
        rows += [f'<tr><td>{_font(note, SMALL_PT, GREY)}</td></tr>'
                 for note in notes]
        return {"shape": "plain", "label": (
            f'<<table border="1" cellborder="0" cellspacing="0" '
            f'cellpadding="2" style="rounded" color="{INK}" '
            f'bgcolor="#ffffff">{"".join(rows)}</table>>')}
    body = {
        "Constant": element.value,
        "Sum": "\u03a3",
        "Product": "\u03a0",
        "Abs": "|u|",
        "Pow": "pow",
        "Sign": "sign",
        "Saturation": "",
        "Integrator": "1/s",
    }[kind]
    rows = [f'<tr><td>{_font(body)}</td></tr>']
    if kind == "Integrator":
        rows.append(f'<tr><td>{_font(f"{element.signal}(0) = {element.initial:g}", SMALL_PT, GREY)}</td></tr>')
    if kind == "Saturation":
        lower, upper = element.limits
        rows = [f'<tr><td>{_font(f"[{lower}, {upper}]", SMALL_PT)}</td></tr>']
    if kind == "Pow":
        rows.append(f'<tr><td>{_font("u^v", SMALL_PT, GREY)}</td></tr>')
    cells = []
    if len(element.inputs) > 1:
        marks = (element.ops if kind in ("Sum", "Product")
                 else "uv" if kind == "Pow" else "")
        ports = "".join(
            f'<tr><td port="in{k + 1}" cellpadding="1">'
            f'{_font(SIGNS.get(m, m), SMALL_PT + 1)}</td></tr>'
            for k, m in enumerate(marks))
        cells.append(f'<td><table border="0" cellborder="0" cellspacing="0"'
                     f' cellpadding="0">{ports}</table></td>')
    cells.append(f'<td><table border="0" cellborder="0" cellspacing="0" '
                 f'cellpadding="2">{"".join(rows)}</table></td>')
    return {"shape": "plain", "label": (
        f'<<table border="1" cellborder="0" cellspacing="0" cellpadding="2"'
        f' color="{INK}" bgcolor="#eef3f8"><tr>{"".join(cells)}</tr>'
        '</table>>')}


def _note_rows(text, width=70):
    return "".join(f'<tr><td align="left">{_font(piece, SMALL_PT, "#7a4b00")}'
                   '</td></tr>' for piece in wrapped(text, width))


def subsystem_title(blocks, params, notes):
    """The HTML label of a subsystem's frame: for each of ``blocks`` its
    name, builder, equation and parameter values and, where the block
    departs from the thesis's printed equation, its note (of ``notes``)
    naming the printed form and the erratum."""
    rows = []
    for block, note in zip(blocks, notes):
        rows.append(f'<tr><td align="left">{_font(block.name, bold=True)}'
                    '</td></tr>')
        rows.append(f'<tr><td align="left">'
                    f'{_font(builder_of(block), SMALL_PT, "#555555")}'
                    '</td></tr>')
        for line in block_equation(block):
            for piece in wrapped(line, WRAP_DETAIL + 20):
                rows.append(f'<tr><td align="left">'
                            f'{_font(piece, EQUATION_PT, face="DejaVu Sans Mono")}'
                            '</td></tr>')
        values = block_parameters(block, params)
        if values:
            text = ", ".join(f"{k} = {v:g}" for k, v in values.items())
            rows.append(f'<tr><td align="left">'
                        f'{_font(text, SMALL_PT, "#7a4b00")}</td></tr>')
        if note:
            rows.append(_note_rows("\u26a0 " + note))
    return (f'<<table border="0" cellborder="0" cellspacing="0" '
            f'cellpadding="1">{"".join(rows)}</table>>')


def _node_id(block, element):
    return f"{block}__{element}"


def draw_subsystems(diagram, focus):
    """A graphviz ``Digraph`` of the blocks ``focus`` of ``diagram`` opened
    as Simulink subsystems: each block's Simulink-level decomposition
    (:mod:`mrdamper.reports.simulink_blocks`) in a frame titled with the
    block's
    equation, its In and Out ports named by their signals and by the
    blocks the diagram wires them to. A wire between two of the ``focus``
    blocks runs from one's Out port to the other's In port.

    Signals flow left to right, each wire from its block's east side to
    its target's west side (an input port ``in<k>`` of a block with more
    than one); an Integrator's output wire that feeds back runs right to
    left without ordering the blocks. The wires leaving an In port or an
    Integrator carry the signal's name as a label that dot lays out in
    the space between the blocks, clear of every port's text.
    """
    blocks = {b.name: b for b in subsystems(diagram)}
    unknown = set(focus) - set(blocks)
    if unknown:
        raise ValueError(f"{diagram.name} has no blocks {sorted(unknown)}")
    all_wires = wires(diagram)

    g = graphviz.Digraph(name=diagram.name, format="svg")
    g.attr(rankdir="LR", fontname=FONT, nodesep="0.18", ranksep="0.3",
           bgcolor="white", pad="0.1", newrank="true")
    g.attr("node", fontname=FONT, fontsize=f"{TEXT_PT}")
    g.attr("edge", fontname=FONT, fontsize=f"{SMALL_PT + 1}", color=INK,
           fontcolor=INK, arrowsize="0.6")
    # a wire between two focus blocks joins their elements directly (the
    # Out port of one and the In port of the other are not drawn)
    joined = [w for w in all_wires if w.source in focus and w.target in focus]
    dropped = ({(w.source, "out_" + w.signal) for w in joined}
               | {(w.target, "in_" + w.signal) for w in joined})
    decomps = {}
    for name in focus:
        decomps[name] = decomposition(blocks[name])
        if decomps[name] is None:
            raise ValueError(f"{name} ({builder_of(blocks[name])}) has no "
                             "Simulink-level decomposition")
    inports, outports = [], []
    with g.subgraph(name="cluster_subsystem") as c:
        c.attr(label=subsystem_title([blocks[n] for n in focus],
                                     diagram.params,
                                     [decomps[n].note for n in focus]),
               labeljust="l", labelloc="t", color=GREY, style="dashed",
               margin="8")
        for name in focus:
            block = blocks[name]
            for e in decomps[name].elements:
                if (name, e.id) in dropped:
                    continue
                notes = (_port_notes(e, block, all_wires)
                         if e.kind in ("Inport", "Outport") else ())
                c.node(_node_id(name, e.id), **_element_node(e, notes))
                if e.kind == "Inport":
                    inports.append(_node_id(name, e.id))
                if e.kind == "Outport":
                    outports.append(_node_id(name, e.id))
    for name in focus:
        _element_wires(g, name, decomps[name], joined, decomps, inports,
                       dropped)
    with g.subgraph(name="sources") as s:
        s.attr(rank="min")
        for node in inports:
            s.node(node)
    with g.subgraph(name="sinks") as s:
        s.attr(rank="max")
        for node in outports:
            s.node(node)
    return g


def _port_notes(element, block, all_wires):
    """``In<k>`` or ``Out<k>`` (``k`` the signal's place among the block's
    inputs or outputs) and, a line each, the blocks of the diagram the
    port is wired to (the diagram's own input or output where a wire has
    none)."""
    if element.kind == "Inport":
        number = block.input_labels.index(element.signal) + 1
        ends = [w.source or "diagram input" for w in all_wires
                if w.target == block.name and w.signal == element.signal]
        return [f"In{number}"] + [f"\u2190 {end}" for end in ends]
    number = block.output_labels.index(element.signal) + 1
    ends = [w.target or "diagram output" for w in all_wires
            if w.source == block.name and w.signal == element.signal]
    return [f"Out{number}"] + [f"\u2192 {end}" for end in ends]


def _element_wires(g, block, decomp, joined, decomps, inports, dropped):
    """The wires inside one decomposition: each element's inputs, from
    their elements' east sides to its west side (port ``in<k>`` where it
    has several inputs). An input from an In port that a ``joined`` wire
    feeds comes from the element behind the other block's Out port,
    labelled with the signal; an Integrator's first wire carries its
    state's name. An element fed by feedback wires only is ranked after
    the In ports (an invisible wire), as Simulink authors place it."""
    feeds_back = _feedback_wires(decomp)
    labelled = set()
    for e in decomp.elements:
        if e.kind == "Inport" or (block, e.id) in dropped:
            continue
        ordered = False
        for k, source in enumerate(e.inputs):
            head = (f"{_node_id(block, e.id)}:in{k + 1}:w"
                    if len(e.inputs) > 1 else f"{_node_id(block, e.id)}:w")
            origin = decomp.by_id[source]
            attrs = {}
            feeder = next((w for w in joined if w.target == block and
                           origin.kind == "Inport" and
                           w.signal == origin.signal), None)
            if feeder is not None:
                upstream = decomps[feeder.source].by_id[
                    "out_" + feeder.signal].inputs[0]
                tail = f"{_node_id(feeder.source, upstream)}:e"
                if (block, source) not in labelled:
                    attrs["label"] = feeder.signal
                    labelled.add((block, source))
            else:
                tail = f"{_node_id(block, source)}:e"
                if origin.kind == "Integrator" and source not in labelled \
                        and e.kind != "Outport":
                    attrs["label"] = origin.signal
                    labelled.add(source)
            if (source, e.id) in feeds_back:
                attrs["constraint"] = "false"
            else:
                ordered = True
            g.edge(tail, head, **attrs)
        if e.inputs and not ordered and inports:
            g.edge(inports[0], _node_id(block, e.id), style="invis")


def _feedback_wires(decomp):
    """The wires (source id, target id) out of an Integrator whose target
    leads back to that Integrator: Simulink's feedback lines."""
    after = {}
    for e in decomp.elements:
        for source in e.inputs:
            after.setdefault(source, set()).add(e.id)

    return {(s, e.id) for e in decomp.elements for s in e.inputs
            if decomp.by_id[s].kind == "Integrator"
            and reaches(after, e.id, s)}
