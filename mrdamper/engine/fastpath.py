"""Block diagrams flattened to one right-hand side, blocks evaluated once.

The flattening (:class:`FlatSystem`) is the one schedule both backends
run: its public ``leaves``, ``order``, ``rhs_order``, ``input_combos`` and
``output_gather`` say which block is evaluated when and from which
signals; :class:`BoundSystem` runs it in Python, and
:mod:`mrdamper.engine.schedules` lowers it to the schedule that
:mod:`mrdamper.engine.codegen` prints as numba code and
:mod:`mrdamper.engine.cprinter` as C.

python-control's ``InterconnectedSystem`` finds its internal signals by
fixed-point iteration: every call of its right-hand side evaluates every
block's output function up to ``len(syslist) + 1`` times (about twenty
times for the diagrams of Figs 3.11, 3.19 and 3.21). :func:`flatten`
reads the interconnect's connection data once, nested interconnects
included, through :func:`mrdamper.engine.interconnects.layout` (the one reader
of
python-control's internals), and returns a :class:`FlatSystem`, which
evaluates each leaf block's output function at most once per call, in
dependency order, by calling the block's own ``outfcn`` and ``updfcn``: no
equation is written here. The right-hand side evaluates only the outputs
some state derivative depends on (in the open-loop diagram of Fig 3.11,
only the excitation's: the scheduled coefficients and the force feed no
state); the diagram's outputs are evaluated separately, at the output
times only, every block once for all times where it says it takes many
times at once (:meth:`blocks.Block.outputs_at`), else once per time.

Which output of a leaf its inputs feed through to at the same time (the
dependency order) is decided per output and input (:func:`feedthrough`):

- a leaf whose ``outfcn`` is None outputs its state and feeds nothing
  through (the current filter of Eq 2.4 and the hysteresis of Eq 2.2/2.6
  are built this way, which is what breaks the loops of Figs 3.19 and
  3.21);
- a linear ``StateSpace`` leaf (a ``TransferFunction`` is one inside an
  interconnect) feeds input j through to output i where D[i, j] != 0;
- a block of :mod:`mrdamper.blocks` with an output kernel feeds every input
  through to every output;
- any other leaf (the user's ``NonlinearIOSystem``) feeds input j through
  to output i where its ``outfcn`` changed output i when input j alone was
  given another value, at a few random points of three scales
  (:func:`mrdamper.engine.feedthrough.probed_feedthrough`); where ``outfcn``
  raises at them, every
  input feeds through.

A cycle of outputs each fed through from the previous one is an algebraic
loop; :func:`flatten` refuses it with :class:`AlgebraicLoopError`, naming
the blocks of each loop. A loop of blocks that passes through no
feed-through pair is not one: a leaf whose outputs are needed at two
points of the order (a building's displacements before the damper that
reads them, its accelerations, fed through from the damper's force,
after) is evaluated at both, each time every output written, the ones not
yet valid overwritten before anything reads them.

Parameters follow python-control exactly: for an interconnect, each
subsystem sees ``sub.params`` updated with the interconnect's ``params``
updated with the parameters passed at simulation time, level by level
(:func:`mrdamper.engine.interconnects.resolve_params`). :meth:`FlatSystem.bind`
resolves them once per simulation.

What a flattened diagram is run by lives beside it: the feedthrough of
each leaf (:mod:`mrdamper.engine.feedthrough`), the loops of the
dependency graph (:mod:`mrdamper.engine.graphs`) and the diagram bound
to its parameters and run in Python (:mod:`mrdamper.engine.boundsystem`).

A compiled system holds the blocks' functions, which are closures, so it
cannot be pickled; to run simulations in worker processes
(:mod:`mrdamper.studies.sweep`), pass what builds the diagram (a model key and
a
scenario) and compile in the worker.
"""

import functools
from dataclasses import dataclass

import numpy as np

from mrdamper.blocks import block_of
from mrdamper.engine import interconnects
from mrdamper.engine.boundsystem import BoundSystem, Gather
from mrdamper.engine.feedthrough import feedthrough
from mrdamper.engine.graphs import cycles


class AlgebraicLoopError(ValueError):
    """A diagram whose feed-through blocks form a cycle.

    ``loops`` lists, per loop, the dotted paths of its blocks."""

    def __init__(self, system_name, loops, message=None):
        self.loops = [list(loop) for loop in loops]
        described = "; ".join(" -> ".join(loop + [loop[0]])
                              for loop in self.loops)
        super().__init__(message or (
            f"algebraic loop in {system_name}: {described} (each of these "
            f"blocks feeds its input through to its output)"))

    def __reduce__(self):
        return type(self), (None, self.loops, str(self))


@dataclass(frozen=True)
class Leaf:
    """One leaf block of a compiled diagram.

    Attributes
    ----------
    path : str
        Dotted subsystem names from the top diagram down, e.g.
        ``"bouc_wen_damper.hysteresis"``.
    system : control.NonlinearIOSystem
        The block itself.
    update, output : callable or None
        Its ``updfcn`` and ``outfcn``: what is called.
    states : slice
        Its states within the diagram's state vector.
    outputs : ndarray of int
        Where its outputs sit in the signal vector (its states, when it
        has no output function).
    feedthrough : bool
        Whether any input reaches an output at the same time.
    passes : ndarray of bool, shape (noutputs, ninputs)
        Which input reaches which output (:func:`feedthrough`).
    """
    path: str
    system: object
    update: object
    output: object
    states: slice
    outputs: np.ndarray
    feedthrough: bool
    passes: np.ndarray = None


class _Wiring:
    """Every internal signal of a (nested) interconnect as a linear
    combination of the base signals: the diagram's inputs, the leaves'
    states and the outputs of the leaves that have an output function.

    The signal vector is laid out as [inputs | states | leaf outputs]."""

    def __init__(self, top):
        self.top = top
        self.leaves = []          # (path, system, state offset, output slots)
        self.leaf_inputs = []     # per leaf: list of signal nodes
        self._definitions = {}    # derived node -> [(gain, node)]
        self._combos = {}
        ninputs, nstates = top.ninputs, top.nstates
        self.nsignals_fixed = ninputs + nstates
        base_inputs = [("base", k) for k in range(ninputs)]
        if interconnects.is_interconnect(top):
            self.outputs = self._walk(top, (), 0, base_inputs)
        else:
            self.outputs = self._leaf(top, (top.name,), 0, base_inputs)

    # -- structure -------------------------------------------------------
    def _leaf(self, system, path, state_offset, inputs):
        if system.nstates and interconnects.leaf_functions(system)[1] is None:
            slots = [self.top.ninputs + state_offset + k
                     for k in range(system.noutputs)]
        else:
            slots = [None] * system.noutputs   # filled in after the walk
        self.leaves.append((".".join(path), system, state_offset, slots))
        self.leaf_inputs.append(inputs)
        return [("slot", len(self.leaves) - 1, k)
                for k in range(system.noutputs)]

    def _walk(self, system, path, state_offset, ext):
        """Register the leaves under ``system`` and the definitions of its
        internal signals; return its outputs as signal nodes."""
        if not system.isctime():
            raise ValueError(f"{system.name}: only continuous-time diagrams "
                             f"can be compiled")
        wiring = interconnects.layout(system)
        key = ("ic", path, id(system))
        sub_outputs = []          # node of each stacked subsystem output
        for j, (sub_name, sub) in enumerate(wiring.subsystems):
            sub_path = path + (sub_name,)
            inputs = [("in", key, wiring.input_offset[j] + k)
                      for k in range(sub.ninputs)]
            offset = state_offset + wiring.state_offset[j]
            if interconnects.is_interconnect(sub):
                sub_outputs += self._walk(sub, sub_path, offset, inputs)
            else:
                if not sub.isctime():
                    raise ValueError(f"{'.'.join(sub_path)}: only "
                                     f"continuous-time blocks can be compiled")
                sub_outputs += self._leaf(sub, sub_path, offset, inputs)
        nin = wiring.connect_map.shape[0]
        nout = len(sub_outputs)
        for r in range(nin):
            terms = [(g, sub_outputs[c])
                     for c, g in enumerate(wiring.connect_map[r]) if g != 0]
            terms += [(g, ext[m])
                      for m, g in enumerate(wiring.input_map[r]) if g != 0]
            self._definitions[("in", key, r)] = terms
        outputs = []
        for o in range(system.noutputs):
            row = wiring.output_map[o]
            terms = [(row[c], sub_outputs[c]) for c in range(nout) if row[c] != 0]
            terms += [(row[nout + r], ("in", key, r)) for r in range(nin)
                      if row[nout + r] != 0]
            node = ("out", key, o)
            self._definitions[node] = terms
            outputs.append(node)
        return outputs

    def allocate(self):
        """Give the output of every leaf with an output function a slot."""
        nslots = self.nsignals_fixed
        for _, system, _, slots in self.leaves:
            for k, slot in enumerate(slots):
                if slot is None:
                    slots[k] = nslots
                    nslots += 1
        self.nsignals = nslots

    # -- linear combinations ----------------------------------------------
    def combo(self, node, visiting=()):
        """``node`` as {signal index: gain}."""
        if node in self._combos:
            return self._combos[node]
        if node[0] == "base":
            result = {node[1]: 1.0}
        elif node[0] == "slot":
            result = {self.leaves[node[1]][3][node[2]]: 1.0}
        else:
            if node in visiting:
                raise AlgebraicLoopError(
                    self.top.name, [], f"algebraic loop in {self.top.name}: "
                    f"a signal is wired back to itself through "
                    f"{node[1][1] and '.'.join(node[1][1]) or self.top.name}"
                    f" without any block in between")
            result = {}
            for gain, term in self._definitions[node]:
                for index, g in self.combo(term, visiting + (node,)).items():
                    result[index] = result.get(index, 0.0) + gain * g
            result = {i: g for i, g in result.items() if g != 0}
        self._combos[node] = result
        return result


@dataclass(frozen=True)
class Step:
    """One block call of a :class:`FlatSystem`'s schedule: leaf ``leaf``
    (an index into :attr:`FlatSystem.leaves`) evaluates its outputs
    (``kind == "output"``: written into its signal slots) or its state
    derivative (``kind == "update"``)."""
    leaf: int
    kind: str


class FlatSystem:
    """A diagram flattened for fast simulation; see :func:`flatten`.

    Attributes
    ----------
    name : str
    input_labels, output_labels, state_labels : list of str
        Those of the diagram it was compiled from, in the same order.
    ninputs, noutputs, nstates : int
    leaves : tuple of Leaf
        Every leaf block, in the diagram's stacking order.
    order : tuple of int
        Indices into ``leaves`` of the blocks with an output function, in
        the order their outputs are evaluated (every input a block feeds
        through is computed before it); a block appears twice or more
        where its outputs are needed at more points than one (the module
        docstring).
    rhs_order : tuple of int
        The part of ``order`` the state derivatives depend on: the blocks
        whose outputs :meth:`BoundSystem.rhs` evaluates, once each.
    input_combos : tuple of list of dict
        Per leaf, per input port: the signals it adds, ``{signal index:
        gain}`` (a signal index below ``ninputs`` is a diagram input).
    output_gather : callable
        The diagram's outputs from the vector of every signal; its
        ``combos`` say which signals each output adds.
    rhs_steps, output_steps : tuple of Step
        The steps every backend runs (lowered to statements by
        :mod:`mrdamper.engine.schedules`): the block calls of the state
        derivative (the outputs it needs, in dependency order, then every
        update), and of the outputs (every output, in dependency order;
        the located crossings' probe is evaluated after the same steps).
    """

    def __init__(self, system, params=None):
        wiring = _Wiring(system)
        resolved = interconnects.resolve_params(system, dict(params or {}))
        wiring.allocate()
        self.system = system
        self.name = system.name
        self.input_labels = list(system.input_labels)
        self.output_labels = list(system.output_labels)
        self.state_labels = list(system.state_labels)
        self.ninputs, self.noutputs = system.ninputs, system.noutputs
        self.nstates = system.nstates
        self.nsignals = wiring.nsignals
        leaves, gathers, combos = [], [], []
        for ((path, leaf, offset, slots), inputs,
             leaf_params) in zip(wiring.leaves, wiring.leaf_inputs, resolved):
            update, output = interconnects.leaf_functions(leaf)
            passes = feedthrough(leaf, leaf_params)
            leaves.append(Leaf(path, leaf, update, output,
                               slice(offset, offset + leaf.nstates),
                               np.array(slots, dtype=int),
                               bool(passes.any()), passes))
            combos.append([wiring.combo(n) for n in inputs])
            gathers.append(Gather(combos[-1], wiring.nsignals))
        self.leaves = tuple(leaves)
        self.gathers = tuple(gathers)
        self.input_combos = tuple(combos)
        self.output_gather = Gather([wiring.combo(n) for n in wiring.outputs],
                                      wiring.nsignals)
        self.order, self._valid = self._evaluation_order()
        self.rhs_order = self._needed_for_rhs()
        self.rhs_steps = tuple(
            [Step(k, "output") for k in self.rhs_order]
            + [Step(k, "update") for k, leaf in enumerate(self.leaves)
               if leaf.system.nstates])
        self.output_steps = tuple(Step(k, "output") for k in self.order)

    # -- dependency order ------------------------------------------------
    @functools.cached_property
    def _owners(self):
        """Signal slot -> index of the leaf whose output function writes it."""
        owner = {}
        for k, leaf in enumerate(self.leaves):
            if self.evaluated(leaf):
                for slot in leaf.outputs:
                    owner[int(slot)] = k
        return owner

    @staticmethod
    def evaluated(leaf):
        """Whether a leaf's outputs come from its output function (rather
        than being its state)."""
        return leaf.system.noutputs > 0 and not (
            leaf.system.nstates and leaf.output is None)

    def _inputs_from(self, k, owner, inputs=None):
        """Leaves whose evaluated outputs leaf ``k``'s inputs (all, or the
        input ports ``inputs``) read."""
        gather = self.gathers[k]
        if inputs is None:
            sources = gather.sources()
        else:
            sources = set()
            for j in inputs:
                sources |= set(self.input_combos[k][j])
        return sorted({owner[s] for s in sources if s in owner})

    def _output_needs(self, owner):
        """Per evaluated output (leaf, output index): the evaluated
        outputs it is fed through from."""
        slot_of = {int(leaf.outputs[j]): (k, j)
                   for k, leaf in enumerate(self.leaves)
                   if self.evaluated(leaf)
                   for j in range(leaf.system.noutputs)}
        needs = {}
        for k, leaf in enumerate(self.leaves):
            if not self.evaluated(leaf):
                continue
            for j in range(leaf.system.noutputs):
                ports = np.flatnonzero(leaf.passes[j])
                sources = set()
                for i in ports:
                    sources |= set(self.input_combos[k][i])
                needs[(k, j)] = sorted(slot_of[s] for s in sources
                                       if s in slot_of)
        return needs

    def _evaluation_order(self):
        """The order of the output evaluations, and per position the
        outputs (leaf, index) valid after it."""
        owner = self._owners
        evaluated = [k for k, leaf in enumerate(self.leaves)
                     if self.evaluated(leaf)]
        # Edges j -> k: k feeds through and reads an output of j.
        needs = {k: (self._inputs_from(k, owner)
                     if self.leaves[k].feedthrough else [])
                 for k in evaluated}
        if not cycles(evaluated, needs):
            order, done = [], set()

            def visit(k):
                if k in done:
                    return
                done.add(k)
                for j in needs[k]:
                    visit(j)
                order.append(k)

            for k in evaluated:
                visit(k)
            return tuple(order), tuple(
                frozenset((k, j) for j in range(
                    self.leaves[k].system.noutputs)) for k in order)
        return self._split_order(evaluated)

    def _split_order(self, evaluated):
        """The order where the blocks form a loop: per output, refused
        where the outputs form one (an algebraic loop), else each block
        evaluated whenever outputs of it become computable, all of them
        at once where it can."""
        nodes_needs = self._output_needs(self._owners)
        nodes = sorted(nodes_needs)
        loops = cycles(nodes, nodes_needs)
        if loops:
            raise AlgebraicLoopError(self.name, [
                [self.leaves[k].path for k in sorted({k for k, _ in loop})]
                for loop in loops])
        done, order, valid = set(), [], []
        remaining = {k: {(k, j) for j in range(
            self.leaves[k].system.noutputs)} for k in evaluated}
        while any(remaining.values()):
            ready = {k: {n for n in left
                         if all(m in done for m in nodes_needs[n])}
                     for k, left in remaining.items() if left}
            ready = {k: r for k, r in ready.items() if r}
            whole = [k for k, r in ready.items() if r == remaining[k]]
            k = whole[0] if whole else min(ready)
            done |= ready[k]
            remaining[k] -= ready[k]
            order.append(k)
            valid.append(frozenset(ready[k]))
        return tuple(order), tuple(valid)

    def _needed_for_rhs(self):
        owner = self._owners
        nodes_needs = self._output_needs(owner)
        slot_of = {int(leaf.outputs[j]): (k, j)
                   for k, leaf in enumerate(self.leaves)
                   if self.evaluated(leaf)
                   for j in range(leaf.system.noutputs)}
        needed, stack = set(), []
        for k, leaf in enumerate(self.leaves):
            if leaf.system.nstates:
                stack += [slot_of[s] for s in self.gathers[k].sources()
                          if s in slot_of]
        while stack:
            node = stack.pop()
            if node in needed:
                continue
            needed.add(node)
            stack += nodes_needs[node]
        return tuple(k for k, valid in zip(self.order, self._valid)
                     if valid & needed)

    # -- signals -----------------------------------------------------------
    def signal(self, k, port):
        """Input or output ``port`` (a label) of leaf ``k`` as
        {signal index: gain}: an output is its slot, an input the
        combination of signals wired to it."""
        leaf = self.leaves[k]
        if port in leaf.system.output_labels:
            return {int(leaf.outputs[leaf.system.output_labels.index(port)]):
                    1.0}
        if port in leaf.system.input_labels:
            return dict(self.input_combos[k][
                leaf.system.input_labels.index(port)])
        raise ValueError(f"{leaf.path} has no signal {port!r}")

    def producer(self, index):
        """(leaf index, output label) of the leaf whose output function
        writes signal ``index``; None for an input, a state, or a state
        output."""
        owner = self._owners.get(index)
        if owner is None:
            return None
        leaf = self.leaves[owner]
        return owner, leaf.system.output_labels[
            list(leaf.outputs).index(index)]

    # -- parameters -------------------------------------------------------
    def resolve_params(self, params=None):
        """Each leaf's parameter dict, as python-control would pass it.

        Parameters
        ----------
        params : mapping, optional
            The parameters passed at simulation time (the ``params`` of
            ``control.input_output_response``).

        Returns
        -------
        list of dict
            One per leaf, in the order of :attr:`leaves`.
        """
        return interconnects.resolve_params(self.system, dict(params or {}))

    def bind(self, params=None):
        """A :class:`BoundSystem`: this diagram with its parameters resolved
        once, ready to integrate."""
        return BoundSystem(self, self.resolve_params(params))

    def __getstate__(self):
        raise TypeError(
            f"a compiled {self.name} holds its blocks' closures and cannot be "
            f"pickled; send what builds the diagram to the worker and compile "
            f"there")

    def __repr__(self):
        return (f"<FlatSystem {self.name}: {len(self.leaves)} leaves, "
                f"{len(self.rhs_order)} of {len(self.order)} outputs per rhs>")


def flatten(system, params=None):
    """Compile a python-control diagram (or a single block) for simulation.

    Parameters
    ----------
    system : control.InterconnectedSystem or control.NonlinearIOSystem
        Continuous time; interconnects may contain interconnects.
    params : mapping, optional
        The parameters of the run, with which the user's output functions
        are probed for their feedthrough (:func:`feedthrough`).

    Returns
    -------
    FlatSystem

    Raises
    ------
    AlgebraicLoopError
        If the diagram's feed-through outputs form a cycle.
    """
    return FlatSystem(system, params)
