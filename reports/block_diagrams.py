"""Drawings of the thesis's Simulink figures 3.6-3.21, generated from the
interconnect objects that are simulated.

Each figure is one diagram (the complete model, or the force-tracking loop)
and, for a subsystem figure, the names of its blocks inside that diagram.
The drawing reads the diagram's connections through
:func:`mrdamper.interconnects.wires`, so a wire drawn is a wire simulated;
each block's builder, equation and parameters come from the block's own
description (:class:`blocks.Block`). Graphviz (``dot``) lays the graph out
as SVG.
"""

from dataclasses import dataclass

import graphviz

from blocks import block_of
from diagrams.bouc_wen import bouc_wen_damper, bouc_wen_model
from diagrams.force_tracking import force_tracking_loop
from diagrams.modified_bouc_wen import modified_bouc_wen_model
from mrdamper.interconnects import is_interconnect, subsystems, wires
from mrdamper.thesis import CHAPTER_3_CAPTIONS

FONT = "DejaVu Sans"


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


BW = "diagrams.bouc_wen.bouc_wen_model"
MBW = "diagrams.modified_bouc_wen.modified_bouc_wen_model"
LOOP = "diagrams.force_tracking.force_tracking_loop"

#: Each figure's diagram, as it is simulated: builder name -> diagram.
DIAGRAMS = {
    BW: bouc_wen_model,
    MBW: modified_bouc_wen_model,
    LOOP: lambda: force_tracking_loop(bouc_wen_damper(), "sine"),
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
    DiagramFigure("3.20", LOOP, ("desired_force",)),
    DiagramFigure("3.21", LOOP),
]


def builder_of(system):
    """Dotted name of the function that built a leaf block; ``None`` for a
    diagram."""
    block = block_of(system)
    return block.builder if block is not None else None


def block_equation(system):
    """The block's equation lines, with its own signal and parameter
    names (empty for a diagram)."""
    block = block_of(system)
    return list(block.equation) if block is not None else []


def block_parameters(system, params):
    """The parameters the block's equation takes, with their values in
    ``params`` (Table 3.1, the excitation, the gains)."""
    block = block_of(system)
    names = block.params if block is not None else ()
    return {k: params[k] for k in names if k in params}


def _esc(text):
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _block_label(block, detail, params):
    """An HTML-like graphviz label: name, equation and, with ``detail``, the
    builder and the parameter values."""
    rows = [f'<tr><td><b>{_esc(block.name)}</b></td></tr>']
    builder = builder_of(block)
    if builder and not detail:
        for line in block_equation(block):
            rows.append(f'<tr><td><font face="DejaVu Sans Mono" '
                        f'point-size="9">{_esc(line)}</font></td></tr>')
    if detail:
        if builder:
            rows.append(f'<tr><td><font point-size="9" color="#555555">'
                        f'{_esc(builder)}</font></td></tr>')
            for line in block_equation(block):
                rows.append(f'<tr><td><font face="DejaVu Sans Mono" '
                            f'point-size="9">{_esc(line)}</font></td></tr>')
            values = block_parameters(block, params)
            if values:
                text = ", ".join(f"{k} = {v:g}" for k, v in values.items())
                rows.append(f'<tr><td><font point-size="9" color="#7a4b00">'
                            f'{_esc(text)}</font></td></tr>')
        elif is_interconnect(block):
            rows.append(f'<tr><td><font point-size="9" color="#555555">'
                        f'diagram of {len(subsystems(block))} blocks: '
                        f'{_esc(", ".join(b.name for b in subsystems(block)))}'
                        f'</font></td></tr>')
    return "<<table border='0' cellborder='0' cellspacing='1'>" + \
        "".join(rows) + "</table>>"


def draw(diagram, focus=()):
    """A graphviz ``Digraph`` of ``diagram``.

    With ``focus`` (block names), those blocks are drawn in full with their
    equations, and only the blocks wired to them appear, dashed, by name;
    without it, every block is drawn in full.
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
    # A complete diagram runs top to bottom, so it fits a page's width.
    g.attr(rankdir="TB" if whole else "LR", fontname=FONT, nodesep="0.25", ranksep="0.45",
           bgcolor="white", pad="0.1")
    g.attr("node", fontname=FONT, fontsize="11", shape="box",
           style="rounded", color="#1f3b5b")
    g.attr("edge", fontname=FONT, fontsize="10", color="#1f3b5b",
           arrowsize="0.7")
    for block in subsystems(diagram):
        if block.name in focus:
            g.node(block.name, _block_label(block, not whole, diagram.params),
                   penwidth="1.6", style="rounded,filled",
                   fillcolor="#eef3f8")
        elif block.name in neighbours:
            g.node(block.name, block.name, style="rounded,dashed",
                   color="#888888", fontcolor="#555555")
    ports = {}
    for w in shown:
        label = w.signal if w.gain == 1.0 else f"{w.signal} × {w.gain:g}"
        if w.source == "":
            port = ports.setdefault(("in", w.signal), f"in_{w.signal}")
            g.node(port, w.signal, shape="plaintext", style="",
                   fontcolor="#1f3b5b")
            g.edge(port, w.target)
        elif w.target == "":
            port = ports.setdefault(("out", w.signal), f"out_{w.signal}")
            g.node(port, w.signal, shape="plaintext", style="",
                   fontcolor="#1f3b5b")
            g.edge(w.source, port)
        else:
            g.edge(w.source, w.target, label=label)
    return g


def figure_svg(figure):
    """SVG text of one figure's drawing (no XML prolog), and the dotted name
    of what builds the drawn part."""
    diagram = DIAGRAMS[figure.diagram]()
    svg = draw(diagram, figure.blocks).pipe(format="svg").decode("utf-8")
    svg = svg[svg.index("<svg"):]
    if figure.blocks:
        blocks = {b.name: b for b in subsystems(diagram)}
        builders = [builder_of(blocks[n]) or n for n in figure.blocks]
        built_by = ", ".join(builders) + f" (in {figure.diagram})"
    else:
        built_by = figure.diagram
    return svg, built_by
