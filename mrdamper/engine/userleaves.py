"""The user's own leaves on the compiled backend: what
:mod:`mrdamper.engine.codegen` needs of a leaf that is not a block of
:mod:`mrdamper.blocks`.

- A ``StateSpace`` leaf (a ``TransferFunction`` becomes one inside an
  interconnect, and :func:`mrdamper.engine.responses.simulate` realises
  one given alone) is printed from its matrices: each nonzero entry of A,
  B, C and D one term, its value packed in the run's vector (so other
  values of the same pattern reuse the compiled code).
- A ``NonlinearIOSystem``'s ``updfcn`` and ``outfcn`` are compiled by
  numba as they stand (:func:`compiled_function`), after one rewrite of
  their source: each ``params["name"]`` (or ``params.get("name",
  default)``) becomes an argument of its own, so a parameter reaches the
  compiled function as a number or a float array, packed with the rest.
  The function must be plain Python (a ``def`` or a lambda alone on its
  source line) with the arguments ``(t, x, u, params)``, reading
  ``params`` only that way, doing what numba compiles in nopython mode
  (numpy arithmetic on ``t``, ``x``, ``u`` and the parameters); the
  functions of its module it calls are compiled with it, and the values
  it reads from its module or its closure are frozen into the compiled
  code. The compiled function is called once with the run's first state
  and inputs, and taken only if it gives the Python function's values.
- Any other leaf, or function, runs in Python inside the compiled run
  (numba's ``objmode``), its reason said once in one line
  (:class:`PythonLeaf`).
"""

import ast
import hashlib
import inspect
import os
import textwrap
import types as pytypes
import warnings

import numpy as np

from mrdamper.constants.errors import one_line
from mrdamper.printing import schedule as s


class PythonLeaf(UserWarning):
    """A leaf, or one of its functions, that runs in Python inside the
    compiled run (the message names it and says why)."""


class Unsupported(Exception):
    """Why a user's function cannot be compiled (the message)."""


_SAID = set()


def say_python(path, what, reason):
    """Warn once, in one line, that ``what`` of leaf ``path`` runs in
    Python, and why."""
    line = (f"{path}: its {what} runs in Python inside the compiled run "
            f"({reason})")
    if line not in _SAID:
        _SAID.add(line)
        warnings.warn(PythonLeaf(line), stacklevel=4)


def matrices(leaf):
    """A ``StateSpace`` leaf's A, B, C, D as float arrays."""
    return tuple(np.asarray(m, dtype=float).reshape(shape) for m, shape in (
        (leaf.A, (leaf.nstates, leaf.nstates)),
        (leaf.B, (leaf.nstates, leaf.ninputs)),
        (leaf.C, (leaf.noutputs, leaf.nstates)),
        (leaf.D, (leaf.noutputs, leaf.ninputs))))


# -- the user's functions ------------------------------------------------------

#: Compiled user functions, by the digest :func:`compiled_function` gives.
_REGISTERED = {}


def registered(key):
    """The compiled function registered under ``key`` (what a generated
    module calls)."""
    return _REGISTERED[key]


class UserKernel:
    """A user's function compiled: ``key`` names it in the registry,
    ``params`` are the parameter names it takes after ``(t, x, u)``, in
    order, and ``scalar`` whether it returns one number."""

    def __init__(self, key, params, scalar):
        self.key, self.params, self.scalar = key, tuple(params), scalar


def _source_tree(function):
    """The function's source as a module holding one ``def``."""
    try:
        source = textwrap.dedent(inspect.getsource(function))
    except (OSError, TypeError) as err:
        raise Unsupported(f"its source cannot be read: {one_line(err)}")
    code = function.__code__
    arguments = list(code.co_varnames[:code.co_argcount])
    if function.__name__ != "<lambda>":
        try:
            tree = ast.parse(source)
        except SyntaxError as err:
            raise Unsupported(f"its source does not parse: {one_line(err)}")
        defs = [n for n in tree.body if isinstance(n, ast.FunctionDef)
                and n.name == function.__name__]
        if len(defs) != 1:
            raise Unsupported("its source is not one def")
        node = defs[0]
        node.decorator_list = []
        return node, arguments
    lambdas = []
    for candidate in (source, source.strip().rstrip(",") + "\n",
                      "(" + source.strip().rstrip(",") + "\n)"):
        try:
            tree = ast.parse(candidate)
        except SyntaxError:
            continue
        lambdas = [n for n in ast.walk(tree) if isinstance(n, ast.Lambda)
                   and [a.arg for a in n.args.args] == arguments]
        break
    if len(lambdas) != 1:
        raise Unsupported("a lambda whose source cannot be told apart "
                          "(define it with def)")
    node = ast.FunctionDef(
        name="function", args=lambdas[0].args,
        body=[ast.Return(value=lambdas[0].body)], decorator_list=[],
        returns=None, type_comment=None)
    return node, arguments


class _Parameters(ast.NodeTransformer):
    """``params["name"]`` and ``params.get("name", default)`` as names of
    their own; ``found`` the parameter names, in order."""

    def __init__(self, name, available):
        self.name, self.available = name, available
        self.found = []

    def _argument(self, key):
        if key not in self.found:
            self.found.append(key)
        return ast.Name(id=f"_param{self.found.index(key)}", ctx=ast.Load())

    def _is_params(self, node):
        return isinstance(node, ast.Name) and node.id == self.name

    def visit_Subscript(self, node):
        if (self._is_params(node.value) and isinstance(node.slice, ast.Constant)
                and isinstance(node.slice.value, str)):
            if node.slice.value not in self.available:
                raise Unsupported(f"it reads the parameter "
                                  f"{node.slice.value!r}, which is not set")
            return self._argument(node.slice.value)
        return self.generic_visit(node)

    def visit_Call(self, node):
        func = node.func
        if (isinstance(func, ast.Attribute) and func.attr == "get"
                and self._is_params(func.value) and node.args
                and isinstance(node.args[0], ast.Constant)
                and isinstance(node.args[0].value, str)
                and not node.keywords and len(node.args) <= 2):
            key = node.args[0].value
            if key in self.available:
                return self._argument(key)
            if len(node.args) == 2:
                return self.generic_visit(node.args[1])
            raise Unsupported(f"it reads the parameter {key!r}, which is "
                              f"not set")
        return self.generic_visit(node)


def _still_reads(tree, name):
    return any(isinstance(n, ast.Name) and n.id == name
               for n in ast.walk(tree))


def _value_digest(value):
    """A stable digest of a value a compiled function freezes, or None
    where there is none (the compiled code is then not shared between
    processes)."""
    if isinstance(value, (bool, int, float, complex, str, type(None),
                          np.number)):
        return repr(value)
    if isinstance(value, np.ndarray):
        return hashlib.sha256(np.ascontiguousarray(value).tobytes()
                              + str((value.dtype, value.shape)).encode()
                              ).hexdigest()
    if isinstance(value, pytypes.ModuleType):
        return f"module {value.__name__}"
    if isinstance(value, pytypes.FunctionType):
        return _code_digest(value.__code__)
    if hasattr(value, "py_func"):                # a numba dispatcher
        return "jit " + _code_digest(value.py_func.__code__)
    if isinstance(value, pytypes.BuiltinFunctionType) or (
            type(value).__name__ == "ufunc"):
        return f"builtin {getattr(value, '__module__', '')}." \
               f"{getattr(value, '__name__', '')}"
    return None


def _code_digest(code):
    digest = hashlib.sha256(code.co_code)
    digest.update(repr([c for c in code.co_consts
                        if not isinstance(c, pytypes.CodeType)]).encode())
    digest.update(repr(code.co_names).encode())
    for const in code.co_consts:
        if isinstance(const, pytypes.CodeType):
            digest.update(_code_digest(const).encode())
    return digest.hexdigest()


def _names_used(code):
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, pytypes.CodeType):
            names |= _names_used(const)
    return names


def _jitted(function, seen=None):
    """A plain function the user's function calls, compiled with its own
    module's functions it calls in turn."""
    import numba
    seen = {} if seen is None else seen
    if function in seen:
        return seen[function]
    namespace = dict(function.__globals__)
    for name in _names_used(function.__code__):
        value = namespace.get(name)
        if isinstance(value, pytypes.FunctionType):
            namespace[name] = _jitted(value, seen)
    clone = pytypes.FunctionType(function.__code__, namespace,
                                 function.__name__, function.__defaults__,
                                 function.__closure__)
    seen[function] = numba.njit(clone)
    return seen[function]


def parameter_value(value):
    """A parameter as the compiled function takes it: a number, or a
    float array."""
    if isinstance(value, (bool, np.bool_, int, float, np.integer,
                          np.floating)):
        return value
    array = np.asarray(value)
    if array.dtype.kind in "biuf" and array.ndim:
        return np.ascontiguousarray(array, dtype=float)
    raise Unsupported(f"a parameter of type {type(value).__name__} cannot "
                      f"be compiled")


def compiled_function(function, params, t, x, u):
    """The user's ``function(t, x, u, params)`` compiled by numba (see the
    module docstring), checked by one call at (t, x, u).

    Returns
    -------
    UserKernel

    Raises
    ------
    Unsupported
        Saying why it cannot be compiled.
    """
    if not isinstance(function, pytypes.FunctionType):
        raise Unsupported(f"it is a {type(function).__name__}, not a plain "
                          f"Python function")
    node, arguments = _source_tree(function)
    if len(arguments) != 4 or function.__code__.co_flags & (
            inspect.CO_VARARGS | inspect.CO_VARKEYWORDS):
        raise Unsupported("its arguments are not (t, x, u, params)")
    rewrite = _Parameters(arguments[3], set(params))
    node = rewrite.visit(node)
    if _still_reads(node, arguments[3]):
        raise Unsupported(f"it reads {arguments[3]} other than as "
                          f"{arguments[3]}['name']")
    node.name = "function"
    node.args = ast.arguments(
        posonlyargs=[], args=[ast.arg(arg=a) for a in arguments[:3]]
        + [ast.arg(arg=f"_param{k}") for k in range(len(rewrite.found))],
        vararg=None, kwonlyargs=[], kw_defaults=[], kwarg=None, defaults=[])
    module = ast.fix_missing_locations(ast.Module(body=[node],
                                                  type_ignores=[]))
    namespace = dict(function.__globals__)
    for name, cell in zip(function.__code__.co_freevars,
                          function.__closure__ or ()):
        namespace[name] = cell.cell_contents
    source = ast.unparse(module)
    digest = hashlib.sha256(source.encode())
    code = compile(module, f"<{function.__qualname__}>", "exec")
    for name in sorted(_names_used(code)):
        if name in namespace:
            value = namespace[name]
            if isinstance(value, pytypes.FunctionType):
                namespace[name] = _jitted(value)
            found = _value_digest(value)
            digest.update(f"{name}={found or (os.getpid(), id(value))}"
                          .encode())
    values = [parameter_value(params[key]) for key in rewrite.found]
    for key, value in zip(rewrite.found, values):
        digest.update(f"{key}:{type(value).__name__}:{np.ndim(value)}"
                      .encode())
    key = digest.hexdigest()[:20]
    if key not in _REGISTERED:
        import numba
        exec(code, namespace)
        _REGISTERED[key] = numba.njit(namespace["function"])
    compiled = _REGISTERED[key]
    try:
        with np.errstate(all="ignore"):
            got = compiled(t, x, u, *values)
    except Exception as err:
        del _REGISTERED[key]
        raise Unsupported(f"numba cannot compile it: "
                          f"{numba_reason(err)}") from None
    with np.errstate(all="ignore"):
        expected = function(t, x, u, params)
    same = np.shape(np.asarray(got, dtype=float).reshape(-1)) == np.shape(
        np.asarray(expected, dtype=float).reshape(-1)) and np.allclose(
        np.asarray(got, dtype=float).reshape(-1),
        np.asarray(expected, dtype=float).reshape(-1),
        rtol=1e-9, atol=1e-12, equal_nan=True)
    if not same:
        raise Unsupported("compiled, it gives other values than in Python")
    return UserKernel(key, rewrite.found, np.ndim(expected) == 0)


def numba_reason(err):
    """The telling line of a numba error."""
    lines = [line.strip() for line in str(err).splitlines() if line.strip()]
    for line in lines:
        if not line.startswith(("Failed in", "During:", "File", "^")) and (
                "pipeline" not in line):
            return line[:200]
    return one_line(err)[:200]


# -- the leaves, planned, packed and printed -----------------------------------

class Plan:
    """How a user's leaf is compiled: ``kind`` ``"ss"`` (from its
    matrices) or ``"functions"``; then ``update`` and ``output`` each a
    :class:`UserKernel`, ``"python"`` (numba's ``objmode``) or None (the
    leaf has no such function to call)."""

    def __init__(self, kind, update=None, output=None):
        self.kind, self.update, self.output = kind, update, output


def plan(leaf, path, params, evaluated):
    """The :class:`Plan` of leaf ``leaf`` at ``path`` under its resolved
    ``params``; ``evaluated`` whether its outputs come from its output
    function. Says, once, what runs in Python and why."""
    import control as ct
    if isinstance(leaf, ct.StateSpace):
        return Plan("ss")
    rng = np.random.default_rng(7)
    t = 0.5
    x = rng.normal(size=leaf.nstates) * 0.5
    u = rng.normal(size=leaf.ninputs) * 0.5
    found = {}
    for which, function, wanted in (("update", leaf.updfcn, leaf.nstates > 0),
                                    ("output", leaf.outfcn, evaluated)):
        if not wanted:
            found[which] = None
            continue
        try:
            found[which] = compiled_function(function, params, t, x, u)
        except Unsupported as err:
            say_python(path, f"{which} function", str(err))
            found[which] = "python"
    return Plan("functions", found["update"], found["output"])


def pack(packer, plan, leaf, params, path):
    """Pack a run's values of a user's leaf: the nonzero matrix entries of
    a ``StateSpace``, the parameters each compiled function takes."""
    if plan.kind == "ss":
        return {name: {(int(i), int(j)): packer.number(m[i, j],
                                                       f"{path}.{name}")
                       for i, j in zip(*np.nonzero(m))}
                for name, m in zip("ABCD", matrices(leaf))}
    reads = {}
    for which in ("update", "output"):
        kernel = getattr(plan, which)
        if isinstance(kernel, UserKernel):
            reads[which] = []
            for key in kernel.params:
                value = parameter_value(params[key])
                reads[which].append(
                    packer.array(value, f"{path}.{key}")
                    if isinstance(value, np.ndarray)
                    else packer.number(value, f"{path}.{key}"))
    return reads


def statements(kind, k, path, states, plan, reads, inputs, targets):
    """The statements (:mod:`mrdamper.printing.schedule`) of one step of a
    user's leaf ``k`` at ``path``: its state derivative (``kind ==
    "update"``, ``targets`` the ``dx`` entries) or its outputs
    (``targets`` the signal slots); ``inputs`` the sums of its input
    ports, ``states`` its slice of the diagram's state vector, ``reads``
    what :func:`pack` gave. A ``StateSpace`` is a sum of products per
    target, its inputs read once each into a local; a function is one
    :class:`mrdamper.printing.schedule.UserCall`."""
    if plan.kind == "ss":
        left, right = ("A", "B") if kind == "update" else ("C", "D")
        used = sorted({j for _, j in reads[right]})
        lines = [s.Assign((s.Name(f"a{k}_{j}"),), inputs[j]) for j in used]
        for r, target in enumerate(targets):
            terms = [(value, s.Element("x", states.start + j))
                     for (i, j), value in sorted(reads[left].items())
                     if i == r]
            terms += [(value, s.Name(f"a{k}_{j}"))
                      for (i, j), value in sorted(reads[right].items())
                      if i == r]
            lines.append(s.Assign((target,), s.Dot(tuple(terms))))
        return lines
    kernel = getattr(plan, kind)
    python = kernel == "python"
    return [s.UserCall(k, path, kind, states, tuple(inputs), tuple(targets),
                       key=None if python else kernel.key,
                       name=kind + str(k) if python else None,
                       params=() if python else tuple(reads[kind]),
                       scalar=not python and kernel.scalar)]


def python_call(function, params, size, raised):
    """A user's function, as a leaf run in Python is called inside the
    compiled run: ``(t, x, u)``, a contiguous float vector of ``size``
    back. The compiled code calls it through a C wrapper, which cannot
    pass an exception on (numba prints it and goes on with whatever the
    call left): an exception is kept in the list ``raised`` instead, and
    ``size`` NaN returned, which fails the step; the backend raises the
    first one kept after the solve
    (:func:`mrdamper.engine.backends.native_pieces`)."""
    def call(t, x, u):
        try:
            return np.ascontiguousarray(np.asarray(
                function(t, x, u, params), dtype=float).reshape(-1))
        except Exception as err:          # noqa: BLE001 (kept, re-raised)
            raised.append(err)
            return np.full(size, np.nan)
    return call
