"""A flattened diagram (:class:`mrdamper.engine.fastpath.FlatSystem`) with
its parameters resolved, run in Python: ``rhs`` and ``output`` printed as
straight-line Python from the diagram's schedule by the one emitter's
Python dialect (:func:`vector_program`, :mod:`mrdamper.printing`), the
leaves' calls checked on the first one (:class:`LeafError` names the
leaf), and the gathers of signals that outputs and probes read
(:class:`Gather`).

The schedule's steps are the compiled backend's and the C printer's
(:func:`mrdamper.engine.schedules.function_steps`, the same leaves in the
same order), but each is a vector statement here, one call of the leaf's
own python-control function on vectors, ``f(t, x, u, params)``, not the
scalar kernel calls the emitter prints for numba and C. That is what the Python backend is for: it is the reference the
other backends are checked against, running exactly what python-control
runs. A user's ``NonlinearIOSystem`` has no kernel of numbers, only its
vector functions (numba compiles them, or calls them in Python, as
they stand); a ``StateSpace`` leaf is python-control's own product with
its matrices; and an input wired from several signals is one product of
the gains with the signal vector (:class:`Gather`), whose sum is not
ordered as the printed sums are, so the Python backend's numbers would
move in their last bits if it printed those instead.
"""

import numpy as np

from mrdamper.blocks import block_of
from mrdamper.engine.schedules import function_steps
from mrdamper.printing import emitter
from mrdamper.printing import schedule as s


class Gather:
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


def vector_program(compiled, params, signals, namespace):
    """The Python backend's ``rhs`` and ``output`` as functions of the
    schedule (:mod:`mrdamper.printing.schedule`'s vector statements), one
    vector call of a leaf's python-control function per step of
    :func:`mrdamper.engine.schedules.function_steps`; the vectors and
    functions they name are put in ``namespace``."""
    n_in, n_x = compiled.ninputs, compiled.nstates
    # Writing through a view made once is about twice as fast as writing
    # to a slice of ``s``.
    namespace["s_u"] = signals[:n_in]
    namespace["s_x"] = signals[n_in:n_in + n_x]

    def call(k, function, where):
        leaf, gather = compiled.leaves[k], compiled.gathers[k]
        namespace[f"f{where}{k}"] = function
        namespace[f"p{k}"] = params[k]
        namespace[f"x{k}"] = signals[n_in + leaf.states.start:
                                     n_in + leaf.states.stop]
        if gather.kind == "view":
            namespace[f"w{k}"] = signals[gather.rows]
            inputs = s.Name(f"w{k}")
        elif gather.kind == "index":
            namespace[f"g{k}"] = gather.rows
            inputs = s.Indexed("s", f"g{k}")
        else:
            namespace[f"m{k}"] = gather.matrix
            inputs = s.Product(f"m{k}", "s")
        return s.VectorCall(f"f{where}{k}", (s.Name("t"), s.Name(f"x{k}"),
                                              inputs, s.Name(f"p{k}")))

    def step(step):
        k, leaf = step.leaf, compiled.leaves[step.leaf]
        if step.kind == "output":
            slots = leaf.outputs
            namespace[f"y{k}"] = signals[slots[0]:slots[-1] + 1]
            return s.Assign((s.Whole(f"y{k}"),), call(k, leaf.output, "o"),
                            leaf.path)
        return s.Assign((s.Range("dx", leaf.states.start,
                                 leaf.states.stop),),
                        call(k, leaf.update, "u"), leaf.path)

    head = (([s.Given("u", s.Whole("s_u"))] if n_in else [])
            + ([s.Assign((s.Whole("s_x"),), s.Name("x"))] if n_x else []))
    steps = function_steps(compiled)
    rhs = s.Function("rhs", ("t", "x", "u=None"), tuple(
        head + [s.Assign((s.Name("dx"),), s.VectorCall(
            "empty", (s.Name("nx"),)))]
        + [step(k) for k in steps["rhs"]]), s.Name("dx"))
    out = compiled.output_gather
    if out.kind == "matrix":
        namespace["m_out"] = out.matrix
        returned = s.Product("m_out", "s")
    elif out.kind == "index":
        namespace["g_out"] = out.rows
        returned = s.Indexed("s", "g_out")
    else:
        returned = s.Copy(s.Range("s", out.rows.start, out.rows.stop))
    output = s.Function("output", ("t", "x", "u=None"), tuple(
        head + [step(k) for k in steps["output"]]), returned)
    return rhs, output


class BoundSystem:
    """A compiled diagram with its parameters resolved, ready to integrate.

    ``rhs(t, x)`` is the state derivative and ``output(t, x)`` the output
    vector, for the inputs last given to :meth:`set_inputs` (or passed as
    ``u``); ``outputs(times, states)`` evaluates the outputs at many times.
    Both ``rhs`` and ``output`` are straight-line Python generated from the
    diagram's schedule (:attr:`source` shows it; the module docstring says
    why each step is a vector call here): each block's function is
    called once, its inputs read from one signal vector laid out as
    [inputs | states | block outputs], its outputs written back into it.
    Not thread-safe: it keeps that one vector.
    """

    def __init__(self, compiled, params):
        self.compiled = compiled
        self.params = params
        self._signals = signals = np.zeros(compiled.nsignals)
        namespace = {"s": signals, "empty": np.empty,
                     "nx": compiled.nstates}
        program = vector_program(compiled, params, signals, namespace)
        printer = emitter.Python(kernel=None)
        lines = []
        for function in program:
            lines += printer.function(function)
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
        for step in function_steps(compiled)["rhs"]:
            k, kind = step.leaf, step.kind
            leaf = compiled.leaves[k]
            function = leaf.output if kind == "output" else leaf.update
            state = self._signals[n_in + leaf.states.start:
                                  n_in + leaf.states.stop].copy()
            inputs = compiled.gathers[k](self._signals.copy())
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
                        states, compiled.gathers[k](signals)[:, 0],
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
            leaf, gather = compiled.leaves[k], compiled.gathers[k]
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
        gather = Gather(list(combos), self.compiled.nsignals)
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

    def __reduce__(self):
        return type(self), (self.path, str(self))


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
