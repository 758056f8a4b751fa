"""The compiled backend's code: a diagram's right-hand side generated from
its blocks and wiring, compiled by numba, cached on disk.

:func:`native_system` takes the same
:class:`mrdamper.engine.fastpath.FlatSystem`
the Python path integrates (the wiring flattened, the blocks in dependency
order), lowers it to its schedule (:mod:`mrdamper.engine.schedules`) and
prints that as one Python module of straight-line code (the numba dialect
of :mod:`mrdamper.printing.emitter`): ``rhs(t, x, p, dx)`` calls each
block's own kernel (:mod:`mrdamper.blocks`: the equation, written once)
with plain numbers, in the order the Python path calls it, and ``probe(t,
x, p, g)`` gives the signals whose crossings are located. No equation is
written here: a kernel is compiled as it stands, the module-level block
functions it calls compiled with it (:func:`kernel`). A leaf that is not a
block of :mod:`mrdamper.blocks` (the user's ``StateSpace`` or
``NonlinearIOSystem``) is lowered by :mod:`mrdamper.engine.userleaves`:
from its matrices, as its own functions compiled by numba, or called in
Python inside the compiled code (numba's ``objmode``).

Everything that varies between runs of one diagram (the leaves' parameters,
the diagram's constant inputs, the blocks' constants such as recorded
samples or a road's spline) is packed into one vector ``p``
(:meth:`NativeSystem.pack`), so a diagram is compiled once for all its
runs, and numba caches the compiled module on disk: the module's file name
is a digest of its source, of the sources of every kernel it calls and of
numba's version, so a changed block gives a new
module rather than a stale cache. The cache lives in
``$MRDAMPER_CACHE/native`` (default ``~/.cache/mrdamper/native``).

A block's constants are packed by their kind: a number as one entry; an
array as a run of entries after every number, reshaped to its shape and
read through a descriptor among the numbers (its start, size and shape:
so the module does not depend on an array's length, and one module
serves a diagram's records of every length); a list or tuple of
numbers as an array, of arrays as a tuple of arrays; an object (a recorded
:class:`mrdamper.blocks.sources.Samples`, a road's
:class:`mrdamper.blocks.roads.PeriodicQuintic`) as a named tuple of the
attributes
its kernel reads, each packed the same way. A constant of another kind (a
function) cannot be compiled: :class:`NotCompilable` names the block.
"""

import bisect
import functools
import hashlib
import importlib.util
import inspect
import os
import sys
import types as pytypes
from pathlib import Path

import numpy as np

from mrdamper.blocks import block_of
from mrdamper.engine import userleaves
from mrdamper.engine.schedules import (Lowering, PrintedSchedule,
                                       SchedulePrinter)
from mrdamper.printing import emitter
from mrdamper.printing import schedule as s

#: Environment variable naming the cache directory's parent.
CACHE_VARIABLE = "MRDAMPER_CACHE"


class NotCompilable(ValueError):
    """A diagram the compiled backend cannot take (a leaf that is not a
    :mod:`mrdamper.blocks` block, a constant it cannot pack)."""


def cache_directory():
    """Where generated modules and numba's cache of them live."""
    root = os.environ.get(CACHE_VARIABLE) or Path.home() / ".cache" / "mrdamper"
    return Path(root) / "native"


# -- kernels -----------------------------------------------------------------

_KERNELS = {}


def _names_used(code):
    """Global and attribute names a code object (and the code nested in
    it) reads."""
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, pytypes.CodeType):
            names |= _names_used(const)
    return names


def _called_functions(function):
    """The plain Python functions of the function's module globals that it
    reads (the block functions a kernel calls)."""
    return {name: value for name in _names_used(function.__code__)
            if isinstance(value := function.__globals__.get(name),
                          pytypes.FunctionType)}


def kernel(function):
    """``function`` compiled by numba, every plain Python function it calls
    from its module compiled with it (numba calls only compiled code)."""
    found = _KERNELS.get(function)
    if found is None:
        import numba
        _register_overloads()
        namespace = dict(function.__globals__)
        for name, called in _called_functions(function).items():
            namespace[name] = kernel(called)
        clone = pytypes.FunctionType(function.__code__, namespace,
                                     function.__name__, function.__defaults__,
                                     function.__closure__)
        clone.__qualname__ = function.__qualname__
        clone.__module__ = function.__module__
        found = _KERNELS[function] = numba.njit(clone)
    return found


def compiled_kernel(dispatcher):
    """A generated function (a lazy numba dispatcher, printed by
    :class:`mrdamper.printing.emitter.Numba`) compiled for its module's
    ``SIGNATURE``, loaded from numba's cache where it is there, and then
    closed to other signatures, as a dispatcher compiled on import is.
    Processes that take one module's function at once (a pool's workers,
    a test suite's) compile it once, under a lock on the module's file
    (:func:`mrdamper.engine.kernelcache.compiled_alone`); the others load
    it."""
    from mrdamper.engine.kernelcache import compiled_alone
    return compiled_alone(dispatcher,
                          dispatcher.py_func.__globals__["SIGNATURE"],
                          lock=dispatcher.py_func.__code__.co_filename)


_RECORDS = {}


def record_class(name, fields):
    """The named tuple ``name`` of ``fields`` that every generated module
    packs a block's object into (:class:`_Packer`), one class per process:
    numba types a record by its class, so a class of each module's own
    would compile the kernels that read it once per module (a road's
    ``periodic_quintic`` 21 times in a first ``reproduce``), not once. It
    lives in this module under a name of its own, so that numba's cache
    pickles it by reference."""
    fields = tuple(fields)
    found = _RECORDS.get((name, fields))
    if found is None:
        import collections
        found = collections.namedtuple(name, fields)
        found.__qualname__ = f"_record_{name}_{'_'.join(fields)}"
        found.__module__ = __name__
        globals()[found.__qualname__] = _RECORDS[name, fields] = found
    return found


@functools.lru_cache(maxsize=None)
def _kernel_sources(function):
    """The sources of ``function`` and of the block functions it calls,
    by function."""
    seen = {function: inspect.getsource(function)}
    for called in _called_functions(function).values():
        for f, text in _kernel_sources(called).items():
            seen.setdefault(f, text)
    return seen


_OVERLOADED = []


def _register_overloads():
    """numba forms of the standard-library calls kernels make."""
    if _OVERLOADED:
        return
    from numba.extending import overload

    @overload(bisect.bisect_right)
    def _bisect_right(a, x):
        def implementation(a, x):
            return np.searchsorted(a, x, side="right")
        return implementation
    _OVERLOADED.append(_bisect_right)


# -- packing -----------------------------------------------------------------

class _Packer:
    """Lays out numbers in the vector ``p`` and gives the expression
    (:mod:`mrdamper.printing.schedule`) that reads each back inside the
    generated functions."""

    def __init__(self):
        self.parts = []
        self.size = 0
        self.classes = {}          # generated name -> (type name, fields)
        self.labels = {}           # offset -> what a number is
        self.arrays = []           # (descriptor offset, values), after all

    def number(self, value, what):
        offset = self.append(np.array([float(value)]))
        self.labels[offset] = what
        if isinstance(value, (bool, np.bool_)):
            return s.Packed(offset, "bool")
        if isinstance(value, (int, np.integer)):
            return s.Packed(offset, "int")
        return s.Packed(offset)

    def append(self, values):
        """Append a run of numbers; its offset in ``p``."""
        offset = self.size
        self.parts.append(np.ascontiguousarray(values, dtype=float).ravel())
        self.size += self.parts[-1].size
        return offset

    def array(self, values, what):
        """An array's values go after every number, and its descriptor
        (its start, size and shape) among them: the numbers' offsets, and
        so the generated code, do not depend on an array's length (a
        record's samples), and one module serves every record."""
        values = np.asarray(values)
        if values.dtype.kind != "f":
            raise NotCompilable(f"{what}: only float arrays can be compiled "
                                f"(got {values.dtype})")
        descriptor = self.append(np.zeros(2 + values.ndim))
        self.arrays.append((descriptor, values))
        return s.PackedArray(descriptor, values.ndim)

    def value(self, value, what, used):
        """The expression of one constant (see the module docstring)."""
        import array
        if isinstance(value, (bool, int, float, np.number, np.bool_)):
            return self.number(value, what)
        if isinstance(value, np.ndarray):
            return self.array(value, what)
        if isinstance(value, array.array):
            return self.array(np.frombuffer(value, dtype=float)
                              if value.typecode == "d" else np.array(value),
                              what)
        if isinstance(value, (list, tuple)):
            if _numbers(value):
                return self.array(np.asarray(value, dtype=float), what)
            items = [self.value(v, f"{what}[{k}]", used)
                     for k, v in enumerate(value)]
            return s.Items(tuple(items))
        if hasattr(value, "__dict__") and not callable(value):
            fields = sorted(name for name in vars(value) if name in used)
            name = f"_{type(value).__name__}{len(self.classes)}"
            self.classes[name] = (type(value).__name__, fields)
            items = [self.value(getattr(value, f), f"{what}.{f}", used)
                     for f in fields]
            return s.Record(name, tuple(items))
        raise NotCompilable(f"{what}: a constant of type "
                            f"{type(value).__name__} cannot be compiled")

    def vector(self):
        head = (np.concatenate(self.parts) if self.parts
                else np.zeros(0)).astype(float)
        start, tails = head.size, []
        for descriptor, values in self.arrays:
            head[descriptor:descriptor + 2 + values.ndim] = (
                start, values.size, *values.shape)
            tails.append(np.ascontiguousarray(values, dtype=float).ravel())
            start += values.size
        return np.concatenate([head, *tails]) if tails else head


def _numbers(items):
    """Whether the list or tuple ``items`` holds numbers alone (ints,
    floats, numpy's), packed as one array. Plain floats and ints are
    told by their types' set, in C; the test of each item in Python took
    a fifth of a simulation of a 52,000-sample record (its playback's
    times), and is left for the other kinds."""
    return set(map(type, items)) <= {float, int} or all(
        isinstance(v, (int, float, np.number)) for v in items)


# -- the generated module ------------------------------------------------------

def _output_loop():
    """The compiled loop evaluating a generated ``output`` at many times
    (compiled once: the function arrives as a first-class function)."""
    import numba
    from numba import types
    vector = types.float64[::1]
    kernel_type = types.FunctionType(types.void(types.float64, vector,
                                                vector, vector))

    @numba.njit(types.void(kernel_type, vector, vector, types.float64[:, ::1],
                           types.float64[:, ::1]), cache=True)
    def outputs_at(output, p, times, states, y):
        x = np.empty(states.shape[0])
        row = np.empty(y.shape[0])
        for k in range(times.size):
            for i in range(x.size):
                x[i] = states[i, k]
            output(times[k], x, p, row)
            for j in range(row.size):
                y[j, k] = row[j]
    return outputs_at


def _outputs_at(output, p, times, states, y):
    global _OUTPUTS_AT
    if _OUTPUTS_AT is None:
        _OUTPUTS_AT = _output_loop()
    _OUTPUTS_AT(output, p, times, states, y)


_OUTPUTS_AT = None

class NativeSystem:
    """A diagram's generated, compiled ``rhs`` and ``probe``.

    Attributes
    ----------
    compiled : mrdamper.engine.fastpath.FlatSystem
    rhs, probe, output : numba dispatchers
        ``rhs(t, x, p, dx)``, ``probe(t, x, p, g)`` and ``output(t, x,
        p, y)`` (the diagram's outputs), each ``void(float64,
        float64[::1], float64[::1], float64[::1])``.
    probes : list of dict
        The probed signals, {signal index: gain} each, in ``g``'s order.
    source : str
        The generated module.
    path : pathlib.Path
        Its file in the cache.
    """

    def __init__(self, compiled, probes, source, layout, path, module):
        self.compiled = compiled
        self.probes = list(probes)
        self.source = source
        self._layout = layout
        self.path = path
        self._module = module
        self.python = {}
        #: the functions of leaves run in Python, by name (the module's
        #: ``PY``, set per run by :meth:`pack`), for other generated code
        #: of the diagram to call (:mod:`mrdamper.engine.quadrature`)
        self.python_calls = module.PY
        #: the exceptions those functions raised in this run (see
        #: :func:`mrdamper.engine.userleaves.python_call`)
        self.python_errors = []
        # probe and output compiled now (a diagram whose code does not
        # compile is refused before its run), rhs when first taken
        self.probe_values = compiled_kernel(module.probe)
        self.output_values = compiled_kernel(module.output)

    @functools.cached_property
    def rhs_values(self):
        """The compiled ``rhs``, callable from Python (compiled when first
        taken: a ride whose integrals ride along as states runs
        :func:`mrdamper.engine.quadrature.quadrature_rhs` instead, and a
        first ``reproduce`` compiled 28 plain ones it never called)."""
        try:
            return compiled_kernel(self._module.rhs)
        except Exception as err:
            raise NotCompilable(f"{self.compiled.name}: its generated rhs "
                                f"does not compile: "
                                f"{userleaves.numba_reason(err)}") from None

    @functools.cached_property
    def rhs(self):
        """``rhs`` as the integrator takes it fastest (its address looked
        up once: :func:`mrdamper.engine.integrator.kernel`)."""
        from mrdamper.engine.integrator import kernel as first_class
        return first_class(self.rhs_values)

    @functools.cached_property
    def probe(self):
        from mrdamper.engine.integrator import kernel as first_class
        return first_class(self.probe_values)

    @functools.cached_property
    def output(self):
        from mrdamper.engine.integrator import kernel as first_class
        return first_class(self.output_values)

    def pack(self, params, inputs):
        """The vector ``p`` for one run: each leaf's resolved parameters
        (:meth:`FlatSystem.resolve_params`) and the diagram's constant
        input vector."""
        packer, _ = self._layout(params, inputs)
        self.python_errors.clear()
        for name, (function, k) in getattr(self, "python", {}).items():
            system = self.compiled.leaves[k].system
            self._module.PY[name] = userleaves.python_call(
                function, params[k], system.nstates
                if name.startswith("update") else system.noutputs,
                self.python_errors)
        return packer.vector()

    def outputs(self, times, states, p):
        """The diagram's outputs at each of ``times`` (states one column
        per time), evaluated by the compiled ``output``."""
        times = np.ascontiguousarray(times, dtype=float)
        y = np.empty((self.compiled.noutputs, len(times)))
        _outputs_at(self.output, p, times,
                    np.ascontiguousarray(states, dtype=float), y)
        self.raise_python_error()
        return y

    def raise_python_error(self):
        """Raise the first exception a leaf run in Python raised inside
        the compiled code since the run was packed, as it was raised."""
        if self.python_errors:
            raise self.python_errors[0]


def _plans(compiled, params):
    """The :class:`mrdamper.engine.userleaves.Plan` of each leaf that is
    not a block of :mod:`mrdamper.blocks`, by leaf index."""
    return {k: userleaves.plan(leaf.system, leaf.path, params[k],
                               compiled.evaluated(leaf))
            for k, leaf in enumerate(compiled.leaves)
            if block_of(leaf.system) is None}


def _generate(compiled, probes, params, inputs, plans):
    """The module's source, the block functions it calls, a function
    giving (packer, reads) of the values packed in ``p`` for a run, the
    :class:`SchedulePrinter` of its steps, and its schedule."""
    kernels, imports = {}, []

    def kernel_name(function):
        if function not in kernels:
            kernels[function] = f"_k{len(kernels)}"
            imports.append(f"{kernels[function]} = kernel(import_module("
                           f"{function.__module__!r}).{function.__name__})")
        return kernels[function]

    def layout(params, inputs):
        """Pack a run's values; the expressions are the same for every run
        of the diagram (only the numbers differ)."""
        packer = _Packer()
        reads = {"u": packer.append(np.asarray(inputs, dtype=float))}
        for k, leaf in enumerate(compiled.leaves):
            block = block_of(leaf.system)
            if block is None:
                reads[k] = userleaves.pack(packer, plans[k], leaf.system,
                                           params[k], leaf.path)
                continue
            used = set()
            for function in (block.update, block.output):
                if function is not None:
                    for source_function in _kernel_sources(function):
                        used |= _names_used(source_function.__code__)
            reads[k] = ([packer.number(params[k][name], f"{leaf.path}.{name}")
                         for name in block.params]
                        + [packer.value(c, f"{leaf.path} constant {j}", used)
                           for j, c in enumerate(block.constants)])
        return packer, reads

    packer, reads = layout(params, inputs)
    lowering = Lowering(compiled, reads, plans)
    schedule = lowering.schedule(probes, packer.classes)
    dialect = emitter.Numba(kernel_name, imports)
    functions = []
    for function in schedule.functions:
        functions += [""] + dialect.function(function)
    header = [
        f'"""{compiled.name}: generated by mrdamper.engine.codegen from its '
        f'blocks and wiring; do not edit."""',
        "from importlib import import_module",
        "import numba",
        "import numpy as np",
        "from numba import types",
        "from mrdamper.engine.codegen import kernel, record_class",
        "from mrdamper.engine.userleaves import registered",
        "#: the functions of leaves run in Python (numba's objmode), set "
        "per run",
        "PY = {}",
        "SIGNATURE = types.void(types.float64, types.float64[::1], "
        "types.float64[::1], types.float64[::1])",
    ]
    preamble = header + imports + dialect.records(schedule.records)
    source = "\n".join(preamble + functions) + "\n"
    printer = SchedulePrinter(preamble, lowering.statements,
                              lowering.combination, dialect.function,
                              tuple(kernels))
    return source, kernels, layout, printer, schedule


def printed_schedule(compiled, probes, params, inputs):
    """The :class:`PrintedSchedule` of a compiled diagram (arguments as
    :func:`native_system` takes them), without compiling it."""
    plans = _plans(compiled, params)
    source, _, layout, _, schedule = _generate(compiled, probes, params,
                                               inputs, plans)
    packer, reads = layout(params, inputs)
    p = packer.vector()
    return PrintedSchedule(schedule, source, compiled.nstates, p.size,
                           len(probes), compiled.noutputs, p,
                           dict(packer.labels), reads["u"])


def _digest(source, kernels):
    import numba
    digest = hashlib.sha256(source.encode())
    for function in kernels:
        for text in _kernel_sources(function).values():
            digest.update(text.encode())
    digest.update(numba.__version__.encode())
    return digest.hexdigest()[:20]


_MODULES = {}


def compiled_module(source, kernels, prefix="mrdamper_native"):
    """The module of generated ``source`` (calling the block functions
    ``kernels``), written to the cache under a name that is the digest of
    both and loaded: (path, module)."""
    name = f"{prefix}_{_digest(source, kernels)}"
    directory = cache_directory()
    path = directory / f"{name}.py"
    if not path.exists():
        directory.mkdir(parents=True, exist_ok=True)
        temporary = path.with_suffix(f".{os.getpid()}.tmp")
        temporary.write_text(source)
        os.replace(temporary, path)
    try:
        return path, _load(path, name)
    except Exception:
        _MODULES.pop(name, None)
        raise


def _load(path, name):
    if name in _MODULES:
        return _MODULES[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _MODULES[name] = module
    return module


def native_system(compiled, probes, params, inputs):
    """The :class:`NativeSystem` of a compiled diagram.

    Parameters
    ----------
    compiled : mrdamper.engine.fastpath.FlatSystem
    probes : sequence of dict
        Signals to probe, {signal index: gain} each (the located
        crossings' signals).
    params : list of dict
        A run's resolved parameters (they fix which values are packed, not
        the code).
    inputs : array_like
        The diagram's constant input vector.

    Raises
    ------
    NotCompilable
    """
    plans = _plans(compiled, params)
    source, kernels, layout, printer, schedule = _generate(
        compiled, probes, params, inputs, plans)
    try:
        path, module = compiled_module(source, kernels)
        native = NativeSystem(compiled, probes, source, layout, path, module)
    except Exception as err:
        raise NotCompilable(f"its generated code does not compile: "
                            f"{userleaves.numba_reason(err)}") from None
    native.printer = printer
    #: the schedule the module is printed from
    #: (:class:`mrdamper.printing.schedule.Schedule`)
    native.schedule = schedule
    native.python = {
        f"{which}{k}": (getattr(compiled.leaves[k].system,
                                "updfcn" if which == "update" else "outfcn"),
                        k)
        for k, plan in plans.items() for which in ("update", "output")
        if getattr(plan, which) == "python"}
    return native
