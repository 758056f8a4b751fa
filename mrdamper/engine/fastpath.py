"""Block diagrams flattened to one right-hand side, blocks evaluated once.

The flattening (:class:`FlatSystem`) is the one schedule both backends
run: its public ``leaves``, ``order``, ``rhs_order``, ``input_combos`` and
``output_gather`` say which block is evaluated when and from which
signals; :class:`BoundSystem` runs it in Python, and
:mod:`mrdamper.engine.codegen` prints it as numba code.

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
  (:func:`probed_feedthrough`); where ``outfcn`` raises at them, every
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

This module is long (about 650 lines) because it is one compiler read in
one pass: the flattening of the wiring, the dependency order, and the code
generated from them share their data structures and would only be
coupled across modules.

A compiled system holds the blocks' functions, which are closures, so it
cannot be pickled; to run simulations in worker processes
(:mod:`mrdamper.studies.sweep`), pass what builds the diagram (a model key and
a
scenario) and compile in the worker.
"""

import functools
from dataclasses import dataclass

import numpy as np
import control as ct

from mrdamper.blocks import block_of
from mrdamper.engine import interconnects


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


def feedthrough(leaf, params=None):
    """Which inputs of a leaf reach which of its outputs at the same time:
    a bool array (noutputs, ninputs). See the module docstring for the
    rule; ``params`` are the leaf's parameters (its own by default), with
    which the user's output function is probed."""
    shape = (leaf.noutputs, leaf.ninputs)
    output = interconnects.leaf_functions(leaf)[1]
    if leaf.nstates and output is None:
        return np.zeros(shape, dtype=bool)
    if isinstance(leaf, ct.StateSpace):
        return np.asarray(leaf.D != 0, dtype=bool).reshape(shape)
    if block_of(leaf) is not None or output is None:
        return np.ones(shape, dtype=bool)
    return probed_feedthrough(leaf, output, dict(
        leaf.params if params is None else params))


#: Random points per scale at which :func:`probed_feedthrough` evaluates
#: an output function, and the scales of the states and inputs there.
PROBE_POINTS, PROBE_SCALES = 4, (1e-3, 1.0, 1e3)


def probed_feedthrough(leaf, output, params):
    """Which inputs feed through ``output`` (a leaf's ``outfcn``), found by
    evaluation: at :data:`PROBE_POINTS` random points (fixed seed) of each
    of :data:`PROBE_SCALES` (states, inputs and a time in [0, 10] s), input
    j is drawn anew, alone, and output i counts as fed from it where its
    value changed. A new draw rather than a small step, so a switch
    (``sign(u)``) or a saturation is seen on either side. Where the
    function raises, or gives the wrong number of outputs, every input
    feeds through."""
    rng = np.random.default_rng(20240533)
    found = np.zeros((leaf.noutputs, leaf.ninputs), dtype=bool)

    def value(t, x, u):
        y = np.asarray(output(t, x, u, params), dtype=float).reshape(-1)
        if y.size != leaf.noutputs:
            raise ValueError("wrong number of outputs")
        return y

    try:
        with np.errstate(all="ignore"):
            for scale in PROBE_SCALES:
                for _ in range(PROBE_POINTS):
                    t = float(rng.uniform(0.0, 10.0))
                    x = rng.normal(size=leaf.nstates) * scale
                    u = rng.normal(size=leaf.ninputs) * scale
                    y = value(t, x, u)
                    for j in range(leaf.ninputs):
                        other = u.copy()
                        other[j] = rng.normal() * scale
                        z = value(t, x, other)
                        same = (y == z) | (np.isnan(y) & np.isnan(z))
                        found[:, j] |= ~same
    except Exception:
        return np.ones_like(found)
    return found


def feeds_through(leaf, params=None):
    """Whether any input of a leaf reaches an output at the same time
    (:func:`feedthrough`)."""
    return bool(feedthrough(leaf, params).any())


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


class _Gather:
    """How one block's input vector is taken from the signal vector.

    ``kind`` is ``"view"`` when the inputs are consecutive signals with
    gain 1 (the block is handed a view, as python-control hands it a slice
    of its input list), ``"index"`` when each input is one signal with gain
    1, else ``"matrix"`` (a product with the gains)."""

    def __init__(self, combos, nsignals):
        single = all(len(c) == 1 and next(iter(c.values())) == 1.0
                     for c in combos)
        index = [next(iter(c)) for c in combos] if single else []
        self.matrix = None
        if single and (not index or index == list(range(index[0],
                                                         index[0] + len(index)))):
            self.kind = "view"
            first = index[0] if index else 0
            self.rows = slice(first, first + len(index))
        elif single:
            self.kind = "index"
            self.rows = np.array(index, dtype=int)
        else:
            self.kind = "matrix"
            self.rows = None
            self.matrix = np.zeros((len(combos), nsignals))
            for r, c in enumerate(combos):
                for i, g in c.items():
                    self.matrix[r, i] = g

    def sources(self):
        """Indices of the signals read."""
        if self.kind == "view":
            return set(range(self.rows.start, self.rows.stop))
        if self.kind == "index":
            return set(self.rows.tolist())
        return set(np.nonzero(self.matrix.any(axis=0))[0].tolist())

    def __call__(self, signals):
        """The inputs from ``signals`` (a vector, or one column per time)."""
        if self.kind == "matrix":
            return self.matrix @ signals
        return signals[self.rows]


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
        The schedule both backends print: the block calls of the state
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
            gathers.append(_Gather(combos[-1], wiring.nsignals))
        self.leaves = tuple(leaves)
        self._gathers = tuple(gathers)
        self.input_combos = tuple(combos)
        self.output_gather = _Gather([wiring.combo(n) for n in wiring.outputs],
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
            if self._evaluated(leaf):
                for slot in leaf.outputs:
                    owner[int(slot)] = k
        return owner

    @staticmethod
    def _evaluated(leaf):
        """Whether a leaf's outputs come from its output function (rather
        than being its state)."""
        return leaf.system.noutputs > 0 and not (
            leaf.system.nstates and leaf.output is None)

    def _inputs_from(self, k, owner, inputs=None):
        """Leaves whose evaluated outputs leaf ``k``'s inputs (all, or the
        input ports ``inputs``) read."""
        gather = self._gathers[k]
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
                   if self._evaluated(leaf)
                   for j in range(leaf.system.noutputs)}
        needs = {}
        for k, leaf in enumerate(self.leaves):
            if not self._evaluated(leaf):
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
                     if self._evaluated(leaf)]
        # Edges j -> k: k feeds through and reads an output of j.
        needs = {k: (self._inputs_from(k, owner)
                     if self.leaves[k].feedthrough else [])
                 for k in evaluated}
        if not _cycles(evaluated, needs):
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
        loops = _cycles(nodes, nodes_needs)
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
                   if self._evaluated(leaf)
                   for j in range(leaf.system.noutputs)}
        needed, stack = set(), []
        for k, leaf in enumerate(self.leaves):
            if leaf.system.nstates:
                stack += [slot_of[s] for s in self._gathers[k].sources()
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


def _cycles(nodes, needs):
    """The strongly connected components of ``needs`` that are loops
    (more than one node, or a node that needs itself), in ``nodes`` order.
    Tarjan's algorithm."""
    index, low, on_stack, stack, result = {}, {}, set(), [], []
    counter = [0]

    def connect(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in needs[v]:
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1 or v in needs[v]:
                result.append(sorted(component))
    for v in nodes:
        if v not in index:
            connect(v)
    return sorted(result)


class BoundSystem:
    """A compiled diagram with its parameters resolved, ready to integrate.

    ``rhs(t, x)`` is the state derivative and ``output(t, x)`` the output
    vector, for the inputs last given to :meth:`set_inputs` (or passed as
    ``u``); ``outputs(times, states)`` evaluates the outputs at many times.
    Both ``rhs`` and ``output`` are straight-line Python generated from the
    evaluation order (:attr:`source` shows it): each block's function is
    called once, its inputs read from one signal vector laid out as
    [inputs | states | block outputs], its outputs written back into it.
    Not thread-safe: it keeps that one vector.
    """

    def __init__(self, compiled, params):
        self.compiled = compiled
        self.params = params
        n_in, n_x = compiled.ninputs, compiled.nstates
        self._signals = signals = np.zeros(compiled.nsignals)
        namespace = {"s": signals, "empty": np.empty}
        lines = []

        def call(k, function, where):
            leaf, gather = compiled.leaves[k], compiled._gathers[k]
            namespace[f"f{where}{k}"] = function
            namespace[f"p{k}"] = params[k]
            namespace[f"x{k}"] = signals[n_in + leaf.states.start:
                                         n_in + leaf.states.stop]
            if gather.kind == "view":
                namespace[f"w{k}"] = signals[gather.rows]
                inputs = f"w{k}"
            elif gather.kind == "index":
                namespace[f"g{k}"] = gather.rows
                inputs = f"s[g{k}]"
            else:
                namespace[f"m{k}"] = gather.matrix
                inputs = f"(m{k} @ s)"
            return f"f{where}{k}(t, x{k}, {inputs}, p{k})"

        # Writing through a view made once is about twice as fast as
        # writing to a slice of ``s``.
        namespace["s_u"] = signals[:n_in]
        namespace["s_x"] = signals[n_in:n_in + n_x]

        def header(name):
            lines.append(f"def {name}(t, x, u=None):")
            if n_in:
                lines.append("    if u is not None: s_u[...] = u")
            if n_x:
                lines.append("    s_x[...] = x")

        def print_step(step):
            k, leaf = step.leaf, compiled.leaves[step.leaf]
            if step.kind == "output":
                slots = leaf.outputs
                namespace[f"y{k}"] = signals[slots[0]:slots[-1] + 1]
                lines.append(f"    y{k}[...] = " + call(k, leaf.output, "o")
                             + f"  # {leaf.path}")
            else:
                lines.append(f"    dx[{leaf.states.start}:{leaf.states.stop}]"
                             f" = " + call(k, leaf.update, "u")
                             + f"  # {leaf.path}")

        header("rhs")
        lines.append(f"    dx = empty({n_x})")
        for step in compiled.rhs_steps:
            print_step(step)
        lines.append("    return dx")
        header("output")
        for step in compiled.output_steps:
            print_step(step)
        out = compiled.output_gather
        if out.kind == "matrix":
            namespace["m_out"] = out.matrix
            lines.append("    return m_out @ s")
        elif out.kind == "index":
            namespace["g_out"] = out.rows
            lines.append("    return s[g_out]")
        else:
            lines.append(f"    return s[{out.rows.start}:{out.rows.stop}].copy()")
        #: The generated source of ``rhs`` and ``output``.
        self.source = "\n".join(lines) + "\n"
        exec(compile(self.source, f"<compiled {compiled.name}>", "exec"),
             namespace)
        self.rhs = namespace["rhs"]
        self.output = namespace["output"]

    def rhs_calls(self, t, x):
        """The block calls ``rhs(t, x)`` makes, with the arguments it gives
        them, for measuring what the blocks themselves cost.

        Returns
        -------
        list of (str, str, callable)
            Block path, ``"output"`` or ``"update"``, and a function of no
            arguments making that call.
        """
        compiled = self.compiled
        self.rhs(t, x)
        n_in = compiled.ninputs
        calls = []
        for k, kind in [(k, "output") for k in compiled.rhs_order] + [
                (k, "update") for k, leaf in enumerate(compiled.leaves)
                if leaf.system.nstates]:
            leaf = compiled.leaves[k]
            function = leaf.output if kind == "output" else leaf.update
            state = self._signals[n_in + leaf.states.start:
                                  n_in + leaf.states.stop].copy()
            inputs = compiled._gathers[k](self._signals.copy())
            calls.append((leaf.path, kind,
                          lambda f=function, s=state, w=inputs, p=self.params[k]:
                          f(t, s, w, p)))
        return calls

    def first_call(self, t, x, u=None):
        """Call every leaf's output function (in the order) and update
        function once at (t, x), as the first call of a run makes them.

        Raises
        ------
        LeafError
            Naming the first leaf whose function raises, or gives a value
            of the wrong size or not a number.
        """
        compiled = self.compiled
        n_in = compiled.ninputs
        signals = self._all_signals([t], np.reshape(x, (-1, 1)), u,
                                    checked=True)
        for k, leaf in enumerate(compiled.leaves):
            if leaf.system.nstates and leaf.update is not None:
                states = signals[n_in + leaf.states.start:
                                 n_in + leaf.states.stop, 0]
                _called(leaf, "update", leaf.update, leaf.system.nstates, t,
                        states, compiled._gathers[k](signals)[:, 0],
                        self.params[k])

    def set_inputs(self, u):
        """Fix the diagram's input vector for the following calls."""
        self._signals[:self.compiled.ninputs] = np.asarray(
            u, dtype=float).reshape(-1)

    def outputs(self, times, states, u=None):
        """The diagram's outputs at each of ``times``.

        Each block is evaluated once for all the times when it says it
        takes many times at once (:meth:`blocks.Block.outputs_at`), else
        once per time.

        Parameters
        ----------
        times : array_like, shape (T,)
        states : array_like, shape (nstates, T)
        u : array_like, shape (ninputs,) or (ninputs, T), optional
            Defaults to the inputs given to :meth:`set_inputs`.

        Returns
        -------
        ndarray, shape (noutputs, T)
        """
        return self.compiled.output_gather(self._all_signals(times, states, u))

    def _all_signals(self, times, states, u=None, checked=False):
        """The signal vector at each of ``times``, one column per time;
        ``checked``: at one time, every leaf called as :meth:`first_call`
        calls it."""
        compiled = self.compiled
        times = np.asarray(times, dtype=float)
        n_in, n_x, count = compiled.ninputs, compiled.nstates, len(times)
        signals = np.zeros((compiled.nsignals, count))
        if n_in:
            inputs = self._signals[:n_in] if u is None else np.asarray(u, float)
            signals[:n_in] = inputs.reshape(n_in, -1)
        signals[n_in:n_in + n_x] = np.asarray(states, float).reshape(n_x, count)
        for k in compiled.order:
            leaf, gather = compiled.leaves[k], compiled._gathers[k]
            x = signals[n_in + leaf.states.start:n_in + leaf.states.stop]
            w = gather(signals)
            block = block_of(leaf.system)
            if checked:
                y = _called(leaf, "output", leaf.output, leaf.system.noutputs,
                            times[0], x[:, 0], w[:, 0], self.params[k])[:, None]
            elif block is not None:
                y = block.outputs_at(leaf.system, times, x, w, self.params[k])
            else:
                y = self._per_time(k, times, x, w)
            signals[leaf.outputs[0]:leaf.outputs[-1] + 1] = y
        return signals

    def _per_time(self, k, times, x, w):
        """Block ``k``'s outputs, one call per time."""
        leaf = self.compiled.leaves[k]
        outfcn, p, n = leaf.output, self.params[k], leaf.system.noutputs
        values = [outfcn(t, xj, wj, p) for t, xj, wj in zip(times, x.T, w.T)]
        return np.array([np.asarray(v, dtype=float).reshape(-1)
                         for v in values]).reshape(len(times), n).T

    def probe(self, combos):
        """A function ``(t, x) -> values`` of the signals ``combos`` (each
        {signal index: gain}, as :meth:`FlatSystem.signal`), every
        block evaluated once, as :meth:`output` evaluates them."""
        gather = _Gather(list(combos), self.compiled.nsignals)
        output, signals = self.output, self._signals

        def values(t, x):
            output(t, x)
            return gather(signals)
        return values


class LeafError(ValueError):
    """A leaf whose function raised, or gave a wrong value, when first
    called; ``path`` names it."""

    def __init__(self, path, message):
        self.path = path
        super().__init__(message)


def _called(leaf, what, function, size, t, x, u, params):
    """``function(t, x, u, params)`` of ``leaf`` as a float vector of
    ``size``, else :class:`LeafError`."""
    try:
        value = np.asarray(function(t, x, u, params), dtype=float).reshape(-1)
    except Exception as err:
        raise LeafError(leaf.path, f"{leaf.path}: its {what} function raises "
                        f"on the first call (t = {t:g}): "
                        f"{type(err).__name__}: {err}") from err
    if value.size != size:
        raise LeafError(leaf.path, f"{leaf.path}: its {what} function gives "
                        f"{value.size} values on the first call, not {size}")
    return value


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
