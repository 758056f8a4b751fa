"""Figure 3.20, the flow chart of force tracking control, as data: its
steps from the thesis's text (Section 3.2's steps 5-7, Section 3.6 and
Eq 3.1), each with the code that does it, drawn top to bottom with
Graphviz.
"""

from dataclasses import dataclass

import graphviz

#: Shapes of a flow chart's steps: terminal, process, decision.
SHAPES = {"terminal": "oval", "process": "box", "decision": "diamond"}


@dataclass(frozen=True)
class Step:
    """One box of the flow chart: ``text`` from the thesis, ``code`` the
    dotted names of what does it in this project (empty for Start and
    End)."""
    id: str
    kind: str
    text: str
    code: tuple = ()


#: The steps, in the thesis's order (Section 3.6.1: the desired force's
#: waveforms and the Bouc-Wen model as the damper; Section 3.6 after
#: Fig 3.21 and Eq 3.1: the force fed back with G, compared with the
#: desired force, scaled by B, kept where the signs agree, saturated;
#: Section 3.2, step 7: B and G tuned by trial and error until the actual
#: force is close to the desired one).
STEPS = (
    Step("start", "terminal", "Start"),
    Step("desired", "process",
         "Select the desired force Fc:\nsine, saw-tooth or square wave",
         ("mrdamper.blocks.sources.desired_force",
          "mrdamper.diagrams.force_tracking.loop_params")),
    Step("damper", "process",
         "Take the Bouc-Wen model (Fig 3.11)\nas the MR damper",
         ("mrdamper.diagrams.bouc_wen.bouc_wen_damper",)),
    Step("gains", "process", "Set the gains B and G",
         ("mrdamper.studies.tracking.tracking_scenario",)),
    Step("feedback", "process",
         "Feed the actual force Fd\nback with gain G, compare\nwith Fc: Fc - G Fd", ("mrdamper.blocks.control.eq_3_1",)),
    Step("scale", "process",
         "Scale the error by B where\nit has the sign of Fd:\nB (Fc - G Fd) sign(Fd)", ("mrdamper.blocks.control.eq_3_1",)),
    Step("saturate", "process",
         "Saturate between Imin\nand Imax: the command\ncurrent i",
         ("mrdamper.blocks.control.eq_3_1",)),
    Step("simulate", "process",
         "Simulate the loop of Fig 3.21:\nthe damper's actual force Fd",
         ("mrdamper.diagrams.force_tracking.force_tracking_loop",
          "mrdamper.engine.simulation.simulate")),
    Step("close", "decision", "Fd close to Fc?",
         ("mrdamper.studies.tracking.tracking_score",)),
    Step("tune", "process", "Tune B and G by trial and error",
         ("mrdamper.studies.tracking.best_trial",
          "mrdamper.studies.tracking.tune")),
    Step("results", "process",
         "Record the force-tracking\nresult (Figs 4.7-4.9)",
         ("mrdamper.reports.figures.tracking_figure",)),
    Step("end", "terminal", "End"),
)

#: The arrows: (from, to, label); the ones back up the chart do not order
#: the steps.
ARROWS = (
    ("start", "desired", ""), ("desired", "damper", ""),
    ("damper", "gains", ""), ("gains", "feedback", ""),
    ("feedback", "scale", ""), ("scale", "saturate", ""),
    ("saturate", "simulate", ""), ("simulate", "close", ""),
    ("close", "results", "yes"), ("close", "tune", "no"),
    ("tune", "gains", ""), ("results", "end", ""),
)

#: The chart's rows, top to bottom, the steps of a row side by side (so
#: that the chart fits a landscape page); the chart snakes, the Eq 3.1 row
#: read from right to left, under the gains and above the simulation.
ROWS = (("start",), ("desired", "damper"), ("gains",),
        ("saturate", "scale", "feedback"), ("simulate",), ("close", "tune"),
        ("results", "end"))

#: Steps that run inside the loop at every time step (Eq 3.1), framed.
EQ_3_1_STEPS = ("feedback", "scale", "saturate")

INK, CODE = "#1f3b5b", "#555555"
TEXT_PT, CODE_PT = 11, 9


def _esc(text):
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _label(step):
    rows = [f'<tr><td><font point-size="{TEXT_PT}" color="{INK}">'
            f'{_esc(line)}</font></td></tr>' for line in step.text.split("\n")]
    rows += [f'<tr><td><font point-size="{CODE_PT}" color="{CODE}" '
             f'face="DejaVu Sans Mono">{_esc(name)}</font></td></tr>'
             for name in step.code]
    return (f'<<table border="0" cellborder="0" cellspacing="0" '
            f'cellpadding="1">{"".join(rows)}</table>>')


def draw_flow_chart():
    """A graphviz ``Digraph`` of Fig 3.20: :data:`STEPS` top to bottom in
    the :data:`ROWS`, the Eq 3.1 steps shaded apart and titled, the tuning loop back to the
    gains on the right, each step with the code that does it."""
    g = graphviz.Digraph(name="fig_3_20", format="svg")
    g.attr(rankdir="TB", fontname="DejaVu Sans", nodesep="0.3",
           ranksep="0.16", bgcolor="white", pad="0.1")
    g.attr("node", fontname="DejaVu Sans", color=INK, margin="0.08,0.03")
    g.attr("edge", fontname="DejaVu Sans", fontsize=f"{TEXT_PT}", color=INK,
           fontcolor=INK, arrowsize="0.6")
    row_of = {step: k for k, row in enumerate(ROWS) for step in row}
    place = {step: j for row in ROWS for j, step in enumerate(row)}
    steps = {step.id: step for step in STEPS}
    for row in ROWS:
        with g.subgraph() as c:
            if len(row) > 1:
                c.attr(rank="same")
            for step in row:
                # the Eq 3.1 steps, run at every time step, shaded apart
                fill = "#fdf3e1" if step in EQ_3_1_STEPS else "#eef3f8"
                c.node(step, _label(steps[step]),
                       shape=SHAPES[steps[step].kind], style="filled",
                       fillcolor=fill)
    for tail, head, label in ARROWS:
        attrs = {"xlabel": label} if label else {}
        if row_of[head] < row_of[tail]:
            # back up the chart: out of the step's right, into the target's
            attrs.update(constraint="false", tailport="n", headport="e")
            g.edge(tail, head, **attrs)
        elif row_of[head] > row_of[tail]:
            g.edge(tail, head, tailport="s", headport="n", **attrs)
        elif place[head] > place[tail]:
            g.edge(tail, head, tailport="e", headport="w", **attrs)
        else:
            # a row read from right to left: drawn as the reverse edge,
            # its arrowhead on the left
            g.edge(head, tail, dir="back", **attrs)
    return g
