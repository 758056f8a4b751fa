"""Leaf blocks: one Simulink subsystem of the thesis each, as a
python-control ``NonlinearIOSystem`` with named signals.

Grouped by role, as Simulink's library groups them:

- :mod:`mrdamper.blocks.sources`: signals that depend on time only (the
  excitation,
  the desired forces, playback of recorded samples).
- :mod:`mrdamper.blocks.roads`: the road under the quarter car's tyre.
- :mod:`mrdamper.blocks.dynamics`: blocks with states (current filter,
  hysteresis,
  internal displacement of the modified model).
- :mod:`mrdamper.blocks.static_maps`: memoryless maps (parameter scheduling,
  sums,
  force equations).
- :mod:`mrdamper.blocks.control`: the force-tracking controller of Eq 3.1.

Blocks hold equations and no wiring; :mod:`mrdamper.diagrams` wires them.

The block contract
------------------
Every block is made by :func:`leaf` from *kernels*: module-level functions
of plain numbers that are the block's equation, written once. The
python-control system wraps them; the report's drawings read the block's
:class:`Block` description; a compiled backend can take the kernels
themselves.

- **Kernels.** A kernel takes, in this order, the time (only if the block
  says ``time=True``), the block's states, its inputs, its parameters (by
  the names in :attr:`Block.params`) and its constants (data fixed when
  the block is built, such as recorded samples), each a plain number, and
  returns one number per state derivative (an update kernel) or per output
  (an output kernel): the number itself when there is one, else a tuple.
- **One time.** The system's ``updfcn`` and ``outfcn`` are python-control's
  ``f(t, x, u, params)``: ``x`` and ``u`` 1-D arrays; the kernel is given
  Python floats and its result is returned as a list. This is all that
  python-control ever calls.
- **Many times at once.** :meth:`Block.outputs_at` evaluates the outputs
  at T times: ``t`` of shape (T,), ``x`` (nstates, T) and ``u``
  (ninputs, T), one column per time, and returns (noutputs, T). A block
  with ``vectorized=True`` gives its output kernel (or ``array_output``,
  an array form of it) one row per signal as arrays of T values; any other
  block is called once per time. Either way the values are the one-time
  values: ``tests/test_blocks.py`` checks both ways for every block.
- **Discontinuities**, as Simulink blocks declare their zero crossings. A
  block states where its output or its state derivative jumps or kinks:
  ``crossings(params)`` gives :class:`Crossing` s of its own input or
  output signals through levels (the hysteresis where its velocity input
  changes sign, Eq 3.1's sign(F) and its limits); a source states
  ``time_events(params, duration)``, the times its outputs jump or kink
  (a square wave's edges, a recorded current's steps), and, where it knows
  them, ``crossing_times(signal, level, params, duration)``, the times one
  of its outputs crosses a level (the sine's velocity reversals). The
  diagram gathers them (:func:`mrdamper.engine.discontinuities.gather`) and
  :func:`mrdamper.engine.simulation.simulate` restarts the integration at every
  one: at the times known in advance, and at each located crossing of the
  others, so a velocity reversal that depends on the state is found the
  same way as one that depends on time.
- **What the compiled backend needs of a kernel** (numba's nopython mode,
  :mod:`mrdamper.engine.codegen`). A kernel is compiled as it stands, so:
  it is a module-level function (no closure, no ``*args`` or
  ``**kwargs``), of numbers only, returning a number or a tuple of
  numbers, never a list or an array it allocates per call; it uses
  arithmetic, ``math`` and the numpy functions numba supports on scalars
  and float arrays (``np.sign``, ``np.interp``, ``bisect.bisect_right``,
  for which the backend registers an overload), and no Python objects,
  strings, dicts, ``try`` or exceptions built from runtime values; any
  other function it calls is a plain module-level function of its own
  module, compiled with it under the same rules; the globals it reads are
  numbers, or such functions. A block's constants are numbers, float
  arrays, lists or tuples of those, or objects whose attributes the kernel
  reads are such (packed as named tuples). A block that breaks a rule runs
  on the Python backend, which says why once.
"""

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
import control as ct

from mrdamper.printing import emitter
from mrdamper.printing import schedule as sched


@dataclass(frozen=True)
class Crossing:
    """A signal of a block crossing a level, where the block's output or
    state derivative jumps or kinks.

    ``signal`` is one of the block's input or output labels.

    ``latch``, when given, is the label of one of the block's states that
    holds the switch: 1.0 while the signal is above the level, 0.0 below,
    its derivative 0, the block's kernels reading the state rather than
    the signal's sign. The engine sets it, at the start of a run and at
    each located crossing (:class:`mrdamper.engine.restarts.Watched`), so
    the right-hand side is smooth between restarts, and a switching
    hysteresis or a minimum dwell time
    (:class:`mrdamper.engine.restarts.Switching`) can hold it as a
    sampled or real controller would.
    """
    signal: str
    level: float = 0.0
    latch: Optional[str] = None


@dataclass(frozen=True, eq=False)
class Block:
    """What a leaf block knows about itself (see the module docstring).

    Attributes
    ----------
    builder : str
        Dotted name of the function that built the block.
    equation : tuple of str
        The equation, one line each, with the block's own signal and
        parameter names.
    update, output : callable or None
        The update and output kernels (no output kernel: the output is the
        state).
    params : tuple of str
        The parameters the kernels take, in their order.
    constants : tuple
        Data the kernels take after the parameters.
    time : bool
        Whether the kernels take the time first.
    vectorized : bool
        Whether the output kernel (or ``array_output``) takes arrays of
        many times.
    array_output : callable or None
        The output kernel's form for arrays, where it is not the kernel
        itself (same arguments, one row per signal).
    crossings : callable or None
        ``params -> sequence of Crossing``.
    time_events : callable or None
        ``(params, duration) -> array of times`` in (0, duration).
    crossing_times : callable or None
        ``(signal, level, params, duration) -> array of times``, or None
        where the block does not know them.
    """
    builder: str
    equation: tuple
    update: Optional[Callable] = None
    output: Optional[Callable] = None
    params: tuple = ()
    constants: tuple = ()
    time: bool = False
    vectorized: bool = False
    array_output: Optional[Callable] = None
    crossings: Optional[Callable] = None
    time_events: Optional[Callable] = None
    crossing_times: Optional[Callable] = None

    def kernel_arguments(self, time, states, inputs, params, constants):
        """A kernel call's arguments in the contract's order (the module
        docstring): ``time`` if the block takes it, then ``states``,
        ``inputs``, ``params`` (in :attr:`params`' order) and ``constants``,
        each an expression of whoever calls the kernel (the one-time
        function here, the compiled backend's generated code)."""
        return (([time] if self.time else []) + list(states) + list(inputs)
                + list(params) + list(constants))

    def outputs_at(self, system, times, x, u, params):
        """The outputs of ``system`` (the block this describes) at many
        ``times`` at once: ``x`` (nstates, T), ``u`` (ninputs, T), one
        column per time; returns (noutputs, T). A vectorized block's kernel
        is called once with rows of T values, any other once per time
        with plain numbers."""
        times = np.asarray(times, dtype=float)
        x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
        if self.output is None:
            return x
        if self.vectorized:
            kernel = self.array_output or self.output
            args = ([times] if self.time else []) + list(x) + list(u) + [
                params[k] for k in self.params] + list(self.constants)
            rows = kernel(*args)
            if system.noutputs == 1 and np.ndim(rows) < 2:
                rows = [rows]
            return np.array([np.broadcast_to(r, times.shape) for r in rows],
                            dtype=float).reshape(system.noutputs, len(times))
        fixed = [params[k] for k in self.params] + list(self.constants)
        values = [self.output(*([t] if self.time else []), *xk, *uk, *fixed)
                  for t, xk, uk in zip(times.tolist(), x.T.tolist(),
                                       u.T.tolist())]
        return np.array(values, dtype=float).reshape(
            len(times), system.noutputs).T


def block_of(system):
    """The :class:`Block` of a leaf made by :func:`leaf`, else None."""
    return getattr(system, "block", None)


def _one_time(kernel, block, nstates, ninputs, single):
    """python-control's ``f(t, x, u, params)`` around ``kernel``.

    The function is a one-statement schedule (:mod:`mrdamper.printing`)
    printed for the block's shape by the emitter's Python dialect: its
    states and inputs unpacked from one ``tolist`` each, its parameters
    looked up by name, the kernel called once. A right-hand-side call
    then costs little more than the kernel: a generic function with no
    printed code, star-unpacking the same arguments, costs 1.05 to 2.6
    times more per call (``docs/evidence.md``).
    """
    xs = tuple(sched.Name(f"x{k}") for k in range(nstates))
    us = tuple(sched.Name(f"u{k}") for k in range(ninputs))
    call = sched.Call(kernel, tuple(block.kernel_arguments(
        sched.Name("t"), xs, us,
        [sched.Key("p", name) for name in block.params],
        [sched.Name(f"c{k}") for k in range(len(block.constants))])))
    unpacked = (([sched.Unpack(xs, "x")] if nstates else [])
                + ([sched.Unpack(us, "u")] if ninputs else []))
    function = sched.Function("function", ("t", "x", "u", "p"),
                              tuple(unpacked),
                              sched.Listed(call) if single else call)
    source = "\n".join(emitter.Python(lambda _: "kernel").function(
        function)) + "\n"
    namespace = {"kernel": kernel, **{f"c{k}": c for k, c in
                                      enumerate(block.constants)}}
    exec(compile(source, f"<block {block.builder}>", "exec"), namespace)
    return namespace["function"]


def leaf(block, *, inputs, outputs, states=(), params=None, name):
    """A python-control system from a :class:`Block`.

    Parameters
    ----------
    block : Block
    inputs, outputs, states : list of str
        Signal names; with states and no output kernel the outputs are the
        states (no direct feedthrough).
    params : mapping, optional
        Default parameter values.
    name : str

    Returns
    -------
    control.NonlinearIOSystem
        With the description as its ``block`` attribute.
    """
    shape = (len(states), len(inputs))
    update = (_one_time(block.update, block, *shape, len(states) == 1)
              if block.update else None)
    output = (_one_time(block.output, block, *shape, len(outputs) == 1)
              if block.output else None)
    system = ct.nlsys(update, output, inputs=list(inputs) or 0,
                      outputs=list(outputs), states=list(states) or None,
                      params=dict(params or {}), name=name)
    system.block = block
    return system
