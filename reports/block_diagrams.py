"""Drawings of the thesis's Simulink figures 3.6-3.21, generated from the
interconnect objects that are simulated.

Each figure is one diagram of :mod:`diagrams` (the complete model, or the
force-tracking loop) and, for a subsystem figure, the names of its blocks
inside that diagram. The drawing reads the diagram's ``syslist`` and its
connection maps, so a wire drawn is a wire simulated; the function that
builds each block is found from the block's own update or output function,
and its equation from that function's docstring. Graphviz (``dot``) lays the
graph out as SVG.
"""

import importlib
import importlib.util
import inspect
import re
from dataclasses import dataclass

import control as ct
import graphviz
import numpy as np

from mrdamper.thesis import CHAPTER_3_CAPTIONS

FONT = "DejaVu Sans"


@dataclass(frozen=True)
class DiagramFigure:
    """A Chapter 3 figure: the diagram it belongs to and its blocks.

    ``blocks`` empty means the whole diagram.
    """
    number: str
    diagram: str          # dotted path of the diagram's builder
    blocks: tuple = ()

    @property
    def caption(self):
        return CHAPTER_3_CAPTIONS[self.number]


BW = "diagrams.bouc_wen.bouc_wen_model"
MBW = "diagrams.modified_bouc_wen.modified_bouc_wen_model"
LOOP = "diagrams.force_tracking.force_tracking_loop"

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


def available_figures():
    """The figures whose diagram module exists (Figs 3.20-3.21 need
    :mod:`diagrams.force_tracking`)."""
    present = []
    for figure in FIGURES:
        module = figure.diagram.rsplit(".", 1)[0]
        if importlib.util.find_spec(module) is not None:
            present.append(figure)
    return present


def resolve(dotted):
    """The object at ``package.module.name``."""
    module, name = dotted.rsplit(".", 1)
    return getattr(importlib.import_module(module), name)


def builder_of(system):
    """Dotted name of the function that built a leaf block, found from its
    update or output function (``current_filter.<locals>.update`` in
    ``blocks.dynamics`` -> ``blocks.dynamics.current_filter``); ``None`` for
    a diagram."""
    if isinstance(system, ct.InterconnectedSystem):
        return None
    for function in (system.updfcn, system.outfcn):
        qualname = getattr(function, "__qualname__", "")
        module = getattr(function, "__module__", "") or ""
        if "<locals>" in qualname and not module.startswith("control"):
            return f"{module}.{qualname.split('.<locals>')[0]}"
    return None


def equation_of(dotted):
    """The ``Equation`` section of a builder's docstring, one string per
    line, spaces collapsed; empty if it has none."""
    doc = inspect.getdoc(resolve(dotted)) or ""
    lines = doc.splitlines()
    for k, line in enumerate(lines):
        if not line.startswith("Equation"):
            continue
        # The heading may run over a few lines before its underline.
        under = next((m for m in range(k + 1, min(k + 4, len(lines)))
                      if lines[m].strip() and set(lines[m].strip()) == {"-"}),
                     None)
        if under is None:
            continue
        body = []
        for text in lines[under + 1:]:
            if not text.strip():
                if body:
                    break
                continue
            body.append(re.sub(r"\s{2,}", "   ", text.strip()))
        return body
    return []


def block_equation(block):
    """The block's equation with the names its builder was given: a
    scheduled coefficient's ``coefficient``, ``offset``, ``slope`` become
    e.g. ``alpha``, ``alpha_a``, ``alpha_b``."""
    builder = builder_of(block)
    if builder is None:
        return []
    names = {}
    for function in (block.updfcn, block.outfcn):
        code = getattr(function, "__code__", None)
        cells = getattr(function, "__closure__", None) or ()
        if code is None:
            continue
        for var, cell in zip(code.co_freevars, cells):
            try:
                value = cell.cell_contents
            except ValueError:
                continue
            if isinstance(value, str):
                names[var] = value
    lines = [re.sub(r":\w+:`~?([^`]+)`", r"\1", line).replace("``", "")
             for line in equation_of(builder)]
    # A builder argument that names the block's single output (e.g. the
    # ``coefficient`` of a scheduled coefficient) is the output's label.
    arguments = set(inspect.signature(resolve(builder)).parameters)
    if len(block.output_labels) == 1 and lines:
        head = re.match(r"(\w+)\s*[(=]", lines[0])
        if head and head.group(1) in arguments and head.group(1) not in names:
            names[head.group(1)] = block.output_labels[0]
    for var, value in names.items():
        lines = [re.sub(rf"\b{re.escape(var)}\b", value, line)
                 for line in lines]
    return lines


def block_parameters(block, params):
    """The diagram parameters that appear in the block's equation, with
    their values (Table 3.1, the excitation, the gains)."""
    words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*",
                           " ".join(block_equation(block))))
    return {k: v for k, v in params.items() if k in words}


@dataclass(frozen=True)
class Wire:
    source: str       # block name, or "" for a diagram input
    target: str       # block name, or "" for a diagram output
    signal: str
    gain: float = 1.0


def wires(diagram):
    """Every connection of an interconnect: block to block, diagram input to
    block, block to diagram output."""
    blocks = diagram.syslist
    in_owner = [(b.name, label) for b in blocks for label in b.input_labels]
    out_owner = [(b.name, label) for b in blocks for label in b.output_labels]
    found = []
    for i, j in zip(*np.nonzero(diagram.connect_map)):
        found.append(Wire(out_owner[j][0], in_owner[i][0], out_owner[j][1],
                          float(diagram.connect_map[i, j])))
    for i, k in zip(*np.nonzero(diagram.input_map)):
        found.append(Wire("", in_owner[i][0], diagram.input_labels[k],
                          float(diagram.input_map[i, k])))
    for m, j in zip(*np.nonzero(diagram.output_map)):
        if j < len(out_owner):
            found.append(Wire(out_owner[j][0], "", diagram.output_labels[m],
                              float(diagram.output_map[m, j])))
    return found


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
        elif isinstance(block, ct.InterconnectedSystem):
            rows.append(f'<tr><td><font point-size="9" color="#555555">'
                        f'diagram of {len(block.syslist)} blocks: '
                        f'{_esc(", ".join(b.name for b in block.syslist))}'
                        f'</font></td></tr>')
    return "<<table border='0' cellborder='0' cellspacing='1'>" + \
        "".join(rows) + "</table>>"


def draw(diagram, focus=()):
    """A graphviz ``Digraph`` of ``diagram``.

    With ``focus`` (block names), those blocks are drawn in full with their
    equations, and only the blocks wired to them appear, dashed, by name;
    without it, every block is drawn in full.
    """
    names = [b.name for b in diagram.syslist]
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
    for block in diagram.syslist:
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
    diagram = resolve(figure.diagram)()
    svg = draw(diagram, figure.blocks).pipe(format="svg").decode("utf-8")
    svg = svg[svg.index("<svg"):]
    if figure.blocks:
        blocks = {b.name: b for b in diagram.syslist}
        builders = [builder_of(blocks[n]) or n for n in figure.blocks]
        built_by = ", ".join(builders) + f" (in {figure.diagram})"
    else:
        built_by = figure.diagram
    return svg, built_by
