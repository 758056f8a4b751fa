"""Drawings of the thesis's Simulink figures 3.6-3.21, generated from the
interconnect objects that are simulated.

The subsystem figures (3.6-3.10, 3.12-3.18) open each block as Simulink
blocks, its decomposition of :mod:`mrdamper.reports.simulink_blocks` (tested
against the block's kernels); the complete models (3.11, 3.19) and the
loop (3.21) are drawn at the subsystem level, as Simulink shows them;
Fig 3.20 is the thesis's flow chart (:mod:`mrdamper.reports.flow_chart`). Every
drawing prints with its text at 8 pt or more on the report's landscape
page (:func:`print_scale`).

Each figure is one diagram (the complete model, or the force-tracking loop)
and, for a subsystem figure, the names of its blocks inside that diagram.
The drawing reads the diagram's connections through
:func:`mrdamper.engine.interconnects.wires`, so a wire drawn is a wire
simulated;
each block's builder, equation and parameters come from the block's own
description (:class:`blocks.Block`). Graphviz (``dot``) lays the graph out
as SVG.
"""

import re
from dataclasses import dataclass

import graphviz

from mrdamper.diagrams.bouc_wen import bouc_wen_damper, bouc_wen_model
from mrdamper.diagrams.force_tracking import force_tracking_loop
from mrdamper.diagrams.modified_bouc_wen import modified_bouc_wen_model
from mrdamper.engine.interconnects import is_interconnect, subsystems, wires
from mrdamper.constants.thesis import CHAPTER_3_CAPTIONS
from mrdamper.reports.drawing_text import (FONT, GREY, INK, PORT_FILL, WRAP,
                                           WRAP_DETAIL, escaped, wrapped,
                                           block_equation, block_parameters,
                                           builder_of, reaches)
from mrdamper.reports.subsystem_drawings import draw_subsystems
from mrdamper.reports.flow_chart import draw_flow_chart

@dataclass(frozen=True)
class DiagramFigure:
    """A Chapter 3 figure: the diagram it belongs to and its blocks.

    ``diagram`` is the dotted name of the diagram's builder, a key of
    :data:`DIAGRAMS`; ``blocks`` empty means the whole diagram.
    """
    number: str
    diagram: str
    blocks: tuple = ()

    @property
    def caption(self):
        return CHAPTER_3_CAPTIONS[self.number]


BW = "mrdamper.diagrams.bouc_wen.bouc_wen_model"
#: Fig 3.20 is the thesis's flow chart, no diagram: its steps are data
#: (:data:`mrdamper.reports.flow_chart.STEPS`), each naming the code that does
#: it.
FLOW_CHART = "mrdamper.reports.flow_chart.draw_flow_chart"
MBW = "mrdamper.diagrams.modified_bouc_wen.modified_bouc_wen_model"
LOOP = "mrdamper.diagrams.force_tracking.force_tracking_loop"

#: Each figure's diagram, as it is simulated: builder name -> diagram.
DIAGRAMS = {
    BW: bouc_wen_model,
    MBW: modified_bouc_wen_model,
    LOOP: lambda: force_tracking_loop(bouc_wen_damper(outputs="all"),
                                      "sine"),
}

#: Figures 3.6-3.21 (the subsystem-to-figure map of the diagrams' comments).
FIGURES = [
    DiagramFigure("3.6", BW, ("current_filter",)),
    DiagramFigure("3.7", BW, ("alpha_schedule",)),
    DiagramFigure("3.8", BW, ("k0_schedule",)),
    DiagramFigure("3.9", BW, ("c0_schedule",)),
    DiagramFigure("3.10", BW, ("hysteresis",)),
    DiagramFigure("3.11", BW),
    DiagramFigure("3.12", MBW, ("current_filter",)),
    DiagramFigure("3.13", MBW, ("c0_schedule",)),
    DiagramFigure("3.14", MBW, ("c1_schedule",)),
    DiagramFigure("3.15", MBW, ("alpha_schedule",)),
    DiagramFigure("3.16", MBW, ("relative_velocity", "hysteresis")),
    DiagramFigure("3.17", MBW, ("internal_displacement",)),
    DiagramFigure("3.18", MBW, ("force",)),
    DiagramFigure("3.19", MBW),
    DiagramFigure("3.20", FLOW_CHART),
    DiagramFigure("3.21", LOOP),
]


def _body_rows(block, detail, params, wrap, dashed):
    """The rows of a block's middle cell: name, equation and, with
    ``detail``, the builder and the parameter values."""
    colour = GREY if dashed else INK
    rows = [f'<tr><td><font color="{colour}"><b>{escaped(block.name)}</b>'
            '</font></td></tr>']
    if dashed:
        return rows
    builder = builder_of(block)
    if builder and detail:
        rows.append(f'<tr><td><font point-size="9" color="#555555">'
                    f'{escaped(builder)}</font></td></tr>')
    if builder:
        for line in block_equation(block):
            for piece in wrapped(line, WRAP_DETAIL if detail else wrap):
                rows.append(f'<tr><td align="left"><font face="DejaVu Sans '
                            f'Mono" point-size="10">{escaped(piece)}</font>'
                            '</td></tr>')
    if builder and detail:
        values = block_parameters(block, params)
        if values:
            text = ", ".join(f"{k} = {v:g}" for k, v in values.items())
            rows.append(f'<tr><td><font point-size="9" color="#7a4b00">'
                        f'{escaped(text)}</font></td></tr>')
    elif detail and is_interconnect(block):
        rows.append(f'<tr><td><font point-size="9" color="#555555">'
                    f'diagram of {len(subsystems(block))} blocks: '
                    f'{escaped(", ".join(b.name for b in subsystems(block)))}'
                    f'</font></td></tr>')
    return rows


def _port_column(labels, side, dashed):
    """A column of port cells: ``side`` ``in`` (a block's left edge) or
    ``out`` (its right edge), one cell per signal, each a graphviz port
    ``in_<signal>`` or ``out_<signal>``."""
    colour = GREY if dashed else INK
    cells = "".join(
        f'<tr><td port="{side}_{label}" bgcolor="{PORT_FILL}" '
        f'border="1" color="{colour}" cellpadding="1"><font point-size="10" '
        f'color="{colour}">{escaped(label)}</font></td></tr>'
        for label in labels)
    return (f'<td><table border="0" cellborder="0" cellspacing="1" '
            f'cellpadding="0">{cells}</table></td>')


def block_label(block, detail, params, wrap=None, dashed=False, ports=None):
    """The HTML-like graphviz label of a block drawn as Simulink draws it:
    its input ports down its left edge (``in_<signal>``), its body (name,
    equation, with ``detail`` the builder and parameters) and its output
    ports down its right edge (``out_<signal>``). ``ports``, (inputs,
    outputs), draws only those ports (a dashed neighbour's wired ones)."""
    colour = GREY if dashed else INK
    wrap = WRAP if wrap is None else wrap
    body = "".join(_body_rows(block, detail, params, wrap, dashed))
    inputs, outputs = ports or (block.input_labels, block.output_labels)
    cells = []
    if inputs:
        cells.append(_port_column(inputs, "in", dashed))
    cells.append(f'<td><table border="0" cellborder="0" cellspacing="1" '
                 f'cellpadding="2">{body}</table></td>')
    if outputs:
        cells.append(_port_column(outputs, "out", dashed))
    style = ' style="dashed"' if dashed else ""
    fill = "#ffffff" if dashed else "#eef3f8"
    return (f'<<table border="1" cellborder="0" cellspacing="0" '
            f'cellpadding="0" color="{colour}" bgcolor="{fill}"{style}>'
            f'<tr>{"".join(cells)}</tr></table>>')


def port_label(signal, side):
    """A diagram's inport (``side`` ``out``: its port on the right) or
    outport (``in``: on the left), as Simulink's In1 and Out1 blocks."""
    return (f'<<table border="1" cellborder="0" cellspacing="0" '
            f'cellpadding="4" color="{INK}" bgcolor="#ffffff" style="rounded">'
            f'<tr><td port="{side}_{signal}"><font color="{INK}">'
            f'{escaped(signal)}</font></td></tr></table>>')


#: Node names of a diagram's inports and outports.
INPORT, OUTPORT = "inport_{}", "outport_{}"


def draw(diagram, focus=(), loose=()):
    """A graphviz ``Digraph`` of ``diagram``, laid out as Simulink draws one.

    Signals flow left to right: the diagram's inports and the source blocks
    (the drawn blocks that no drawn wire enters) in the first rank, its
    outports in the last.
    Each block has its input ports down its left edge and its output ports
    down its right edge, and each wire leaves an output port on its east
    side and enters an input port on its west side, the two ports named by
    the wire's signal (a wire with a gain is labelled with it, clear of
    the ports). With ``focus`` (block names), those blocks are drawn in full
    with their builders, equations and parameters, and only the blocks
    wired to them appear, dashed, with their ports; without it, every block
    is drawn with its equation. The wires in ``loose`` (:class:`Wire` s)
    do not order the blocks' ranks: where a loop closes, that is the wire
    drawn from right to left, as a feedback wire in Simulink.
    """
    names = [b.name for b in subsystems(diagram)]
    unknown = set(focus) - set(names)
    if unknown:
        raise ValueError(f"{diagram.name} has no blocks {sorted(unknown)}")
    whole = not focus
    focus = set(focus) or set(names)
    all_wires = wires(diagram)
    internal = {w.signal for w in all_wires if w.source and w.target}
    shown = [w for w in all_wires if w.source in focus or w.target in focus]
    if whole:
        # In a complete diagram, an exposed output that is also a wire
        # between blocks is listed in the caption, not drawn twice.
        shown = [w for w in shown if w.target or w.signal not in internal]
    neighbours = {n for w in shown for n in (w.source, w.target)} - focus - {""}

    g = graphviz.Digraph(name=diagram.name, format="svg")
    g.attr(rankdir="LR", fontname=FONT, nodesep="0.2", ranksep="0.2",
           bgcolor="white", pad="0.1", newrank="true", forcelabels="true")
    g.attr("node", fontname=FONT, fontsize="11", shape="plain")
    g.attr("edge", fontname=FONT, fontsize="10", color=INK, fontcolor=INK,
           arrowsize="0.7")
    sources, sinks = [], []
    for block in subsystems(diagram):
        if block.name in focus:
            g.node(block.name, block_label(block, not whole, diagram.params))
        elif block.name in neighbours:
            wired = ([s for s in block.input_labels if any(
                          w.target == block.name and w.signal == s
                          for w in shown)],
                     [s for s in block.output_labels if any(
                          w.source == block.name and w.signal == s
                          for w in shown)])
            g.node(block.name, block_label(block, False, diagram.params,
                                           dashed=True, ports=wired))
        else:
            continue
        if not any(w.target == block.name for w in shown):
            sources.append(block.name)
    def end(block, signal, side):
        """The wire's end on ``block``'s port (``out`` on its east edge,
        ``in`` on its west); the diagram's own inport or outport where
        ``block`` is "" (drawn once, ranked with the sources or sinks)."""
        if block == "":
            block, ranked = ((INPORT, sources) if side == "out"
                             else (OUTPORT, sinks))
            block = block.format(signal)
            if block not in ranked:
                g.node(block, port_label(signal, side))
                ranked.append(block)
        return f"{block}:{side}_{signal}:{'e' if side == 'out' else 'w'}"

    for w in shown:
        # the ports at both ends name the signal; a wire is labelled only
        # with a gain, in the space dot keeps for it between the blocks
        attrs = {} if w.gain == 1.0 else {"label": f"× {w.gain:g}"}
        tail = end(w.source, w.signal, "out")
        head = end(w.target, w.signal, "in")
        if w in loose:
            attrs["constraint"] = "false"
        g.edge(tail, head, **attrs)
    with g.subgraph(name="sources") as s:
        s.attr(rank="min")
        for node in sources:
            s.node(node)
    if sinks:
        with g.subgraph(name="sinks") as s:
            s.attr(rank="max")
            for node in sinks:
                s.node(node)
    return g


def loop_wires(diagram):
    """The wires between blocks that close a loop (the wire's target reaches
    its source again)."""
    between = [w for w in wires(diagram) if w.source and w.target]
    after = {}
    for w in between:
        after.setdefault(w.source, set()).add(w.target)

    return [w for w in between if reaches(after, w.target, w.source)]


def svg_width_pt(svg):
    """The width (pt) an SVG document declares."""
    match = re.search(r'<svg[^>]*\bwidth="([\d.]+)pt"', svg)
    return float(match.group(1)) if match else 0.0


def _svg(diagram, focus, loose=()):
    svg = draw(diagram, focus, loose).pipe(format="svg").decode("utf-8")
    return svg[svg.index("<svg"):]


def figure_svg(figure):
    """SVG text of one figure's drawing (no XML prolog), and the dotted name
    of what builds the drawn part.

    A subsystem figure is drawn as Simulink blocks
    (:func:`mrdamper.reports.subsystem_drawings.draw_subsystems`); Fig 3.20 is
    the flow chart
    (:func:`mrdamper.reports.flow_chart.draw_flow_chart`). A complete diagram
    with
    loops is laid out once with each loop wire in turn drawn as the
    feedback wire, and the narrowest drawing is kept, so that it prints at
    the largest scale on a landscape page."""
    if figure.diagram == FLOW_CHART:
        svg = draw_flow_chart().pipe(format="svg").decode("utf-8")
        return svg[svg.index("<svg"):], FLOW_CHART
    diagram = DIAGRAMS[figure.diagram]()
    if figure.blocks:
        svg = draw_subsystems(diagram, figure.blocks).pipe(
            format="svg").decode("utf-8")
        svg = svg[svg.index("<svg"):]
        blocks = {b.name: b for b in subsystems(diagram)}
        builders = [builder_of(blocks[n]) or n for n in figure.blocks]
        built_by = ", ".join(builders) + f" (in {figure.diagram})"
        return svg, built_by
    svg = _svg(diagram, figure.blocks)
    for wire in loop_wires(diagram):
        candidate = _svg(diagram, (), (wire,))
        if svg_width_pt(candidate) < svg_width_pt(svg):
            svg = candidate
    return svg, figure.diagram


#: The landscape page's text block (A4 less the template's 10 mm margins;
#: its height less room for the caption), the most a drawing may fill at
#: scale 1, and the least printed size of
#: any text in a drawing.
PAGE_WIDTH_PT, PAGE_HEIGHT_PT = 277 / 25.4 * 72, 170 / 25.4 * 72
LEAST_PRINTED_PT = 8.0


def svg_height_pt(svg):
    """The height (pt) an SVG document declares."""
    match = re.search(r'<svg[^>]*\bheight="([\d.]+)pt"', svg)
    return float(match.group(1)) if match else 0.0


def print_scale(svg):
    """The scale a drawing prints at on the report's landscape page: its
    width fitted to the page's text block where it is wider (the
    template's ``max-width: 100%``)."""
    return min(1.0, PAGE_WIDTH_PT / svg_width_pt(svg))
