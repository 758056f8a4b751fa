"""A flattened diagram's schedule: its ``rhs``, ``probe`` and ``output``
lowered once to the printer-neutral statements of
:mod:`mrdamper.printing.schedule`, which
:mod:`mrdamper.printing.emitter` prints for numba
(:mod:`mrdamper.engine.codegen`) and for C
(:mod:`mrdamper.engine.cprinter`).

:func:`function_steps` says which leaf steps each function runs (the
order the Python backend, :mod:`mrdamper.engine.boundsystem`, prints its
calls in too); :class:`Lowering` turns the steps into statements, given
where each leaf's parameters and constants sit in the packed vector ``p``
(the layout, :meth:`mrdamper.engine.codegen.NativeSystem.pack`'s) and how
a user's leaf is compiled (:mod:`mrdamper.engine.userleaves`). Here:

- a block's step is one call of its kernel on the time, its states
  ``x[i]``, the sums of signals wired to its inputs, its packed
  parameters and constants, assigned to its signal slots or to ``dx``;
- a user's leaf is what :func:`mrdamper.engine.userleaves.statements`
  gives;
- a signal a step reads before any step writes it starts at 0 (a block
  that does not feed that input through, its value then unused);
- ``output`` runs the output steps, ``probe`` those its probed signals
  need (none where there are none), then each writes its diagram
  outputs (``y[j]``) or probed signals (``g[j]``) as sums.

:class:`PrintedSchedule` is the schedule with the numbers of one run, and
:class:`SchedulePrinter` what prints steps of it for another function of
the same diagram (:mod:`mrdamper.engine.quadrature`).
"""

from dataclasses import dataclass

from mrdamper.blocks import block_of
from mrdamper.engine import userleaves
from mrdamper.printing import schedule as s


def function_steps(compiled, probes=()):
    """The leaf steps of ``rhs``, ``probe`` and ``output`` of a flattened
    diagram, by name: the state derivative's
    (:attr:`mrdamper.engine.fastpath.FlatSystem.rhs_steps`), those of the
    probed signals ``probes`` ({signal index: gain} each) alone
    (:func:`needed_steps`: none where nothing is probed), and every
    output's, in dependency order."""
    return {"rhs": tuple(compiled.rhs_steps),
            "probe": tuple(needed_steps(compiled, probes)),
            "output": tuple(compiled.output_steps)}


def needed_steps(compiled, combos, written=frozenset()):
    """The output steps of ``compiled`` that the sums ``combos`` ({signal
    index: gain} each) need, in schedule order, but for those of the
    signals ``written`` (computed already: the rhs's, for a function that
    runs it first)."""
    n_in, n_x = compiled.ninputs, compiled.nstates
    needed = {i for c in combos for i in c if i >= n_in + n_x} - written
    chosen = []
    for step in reversed(compiled.output_steps):
        outputs = {int(i) for i in compiled.leaves[step.leaf].outputs}
        if outputs & needed:
            chosen.append(step)
            needed |= {i for c in compiled.input_combos[step.leaf]
                       for i in c if i >= n_in + n_x} - written
    return chosen[::-1]


def output_combos(compiled):
    """The diagram's outputs as {signal index: gain} each."""
    gather = compiled.output_gather
    if gather.kind == "matrix":
        return [{int(i): float(g) for i, g in enumerate(row) if g != 0}
                for row in gather.matrix]
    rows = (range(gather.rows.start, gather.rows.stop)
            if gather.kind == "view" else gather.rows.tolist())
    return [{int(i): 1.0} for i in rows]


class Lowering:
    """A flattened diagram's steps as statements.

    Parameters
    ----------
    compiled : mrdamper.engine.fastpath.FlatSystem
    reads : dict
        The layout: ``"u"``, the offset of the diagram's inputs in ``p``;
        per leaf index, a block's parameter and constant expressions in
        its kernels' order, or what :func:`userleaves.pack` gave.
    plans : dict
        The :class:`mrdamper.engine.userleaves.Plan` of each user's leaf.
    """

    def __init__(self, compiled, reads, plans):
        self.compiled, self.reads, self.plans = compiled, reads, plans
        self.n_in, self.n_x = compiled.ninputs, compiled.nstates

    def signal(self, index):
        """Signal ``index``: a diagram input (packed), a state or a
        leaf's output."""
        if index < self.n_in:
            return s.Packed(self.reads["u"] + index)
        if index < self.n_in + self.n_x:
            return s.Element("x", index - self.n_in)
        return s.Signal(index)

    def combination(self, combo):
        """{signal index: gain} as a :class:`schedule.Sum`, in the order
        of the signals."""
        return s.Sum(tuple((gain, self.signal(index))
                           for index, gain in sorted(combo.items())))

    def inputs(self, k):
        """The sums wired to leaf ``k``'s input ports."""
        return [self.combination(c) for c in self.compiled.input_combos[k]]

    def step(self, step):
        """The statements of one step (a
        :class:`mrdamper.engine.fastpath.Step`)."""
        k, leaf = step.leaf, self.compiled.leaves[step.leaf]
        block = block_of(leaf.system)
        if block is None:
            targets = ([s.Signal(int(i)) for i in leaf.outputs]
                       if step.kind == "output" else
                       [s.Element("dx", j) for j in range(leaf.states.start,
                                                          leaf.states.stop)])
            return [s.Comment(leaf.path)] + userleaves.statements(
                step.kind, k, leaf.path, leaf.states, self.plans[k],
                self.reads[k], self.inputs(k), targets)
        values = self.reads[k]
        function = block.output if step.kind == "output" else block.update
        args = block.kernel_arguments(
            s.Name("t"), [s.Element("x", leaf.states.start + j)
                          for j in range(leaf.system.nstates)],
            self.inputs(k), values[:len(block.params)],
            values[len(block.params):])
        if step.kind == "output":
            slots = tuple(s.Signal(int(i)) for i in leaf.outputs)
            return [s.Assign(slots, s.Call(function, tuple(args), len(slots)),
                             leaf.path)]
        n, start = leaf.system.nstates, leaf.states.start
        if n == 1:
            return [s.Assign((s.Element("dx", start),),
                             s.Call(function, tuple(args)), leaf.path)]
        result = s.Name(f"r{k}")
        return [s.Assign((result,), s.Call(function, tuple(args), n),
                         leaf.path)] + [
            s.Assign((s.Element("dx", start + j),), s.Part(result, j))
            for j in range(n)]

    def unwritten(self, steps):
        """A 0 for each signal a step reads before any writes it."""
        written, statements = set(), []
        first = self.n_in + self.n_x
        for step in steps:
            read = {i for c in self.compiled.input_combos[step.leaf]
                    for i in c if i >= first}
            statements += [s.Assign((s.Signal(i),), s.Number(0.0))
                           for i in sorted(read - written)]
            written |= read
            if step.kind == "output":
                written |= {int(i) for i in
                            self.compiled.leaves[step.leaf].outputs}
        return statements

    def statements(self, steps):
        """The statements of ``steps``, unwritten signals first."""
        statements = self.unwritten(steps)
        for step in steps:
            statements += self.step(step)
        return statements

    def function(self, name, steps, result=None, combos=()):
        """Function ``name(t, x, p, result)``: ``steps``, then each of
        ``combos`` written into ``result``."""
        statements = self.statements(steps) + [
            s.Assign((s.Element(result, j),), self.combination(c))
            for j, c in enumerate(combos)]
        return s.Function(name, ("t", "x", "p", result), tuple(statements))

    def schedule(self, probes, records):
        """The diagram's :class:`schedule.Schedule`: ``rhs``, ``probe`` of
        the signals ``probes`` and ``output``."""
        steps = function_steps(self.compiled, probes)
        return s.Schedule((
            self.function("rhs", steps["rhs"], "dx"),
            self.function("probe", steps["probe"], "g", probes),
            self.function("output", steps["output"], "y",
                          output_combos(self.compiled))), dict(records))


@dataclass(frozen=True)
class SchedulePrinter:
    """What prints another function of a diagram as its module's numba
    code (:mod:`mrdamper.engine.quadrature`'s right-hand side with
    integrals): ``preamble``, the module's lines before its functions;
    ``statements(steps)``, the schedule statements
    (:mod:`mrdamper.printing.schedule`) of schedule steps
    (:attr:`mrdamper.engine.fastpath.FlatSystem.rhs_steps`' kind);
    ``combination(combo)``, the :class:`mrdamper.printing.schedule.Sum` of
    {signal index: gain}; ``function(f)``, the lines of a
    :class:`mrdamper.printing.schedule.Function` as the module's own are
    printed (the emitter's numba dialect); ``kernels``, the block
    functions the code calls (for the digest)."""
    preamble: list
    statements: object
    combination: object
    function: object
    kernels: tuple


@dataclass(frozen=True)
class PrintedSchedule:
    """A diagram's schedule with the numbers of one run
    (:func:`mrdamper.engine.codegen.printed_schedule`), what the C printer
    (:mod:`mrdamper.engine.cprinter`) prints.

    Attributes
    ----------
    schedule : mrdamper.printing.schedule.Schedule
        ``rhs``, ``probe`` and ``output``.
    source : str
        The module numba compiles from it.
    nx, np, ng, ny : int
        The sizes of the states, of the packed vector ``p``, of the probes
        and of the outputs.
    p : numpy.ndarray
        ``p`` packed for the parameters and inputs given.
    labels : dict
        Offset in ``p`` -> what the number there is
        (``"leaf.path.param"``).
    u_offset : int
        Where the diagram's inputs sit in ``p`` (one number each).
    """
    schedule: object
    source: str
    nx: int
    np: int
    ng: int
    ny: int
    p: object
    labels: dict
    u_offset: int
