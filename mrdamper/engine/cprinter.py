"""A diagram's schedule printed as C: the third printer of the flattened
diagram, beside the Python backend's and numba's
(:mod:`mrdamper.engine.codegen`).

The schedule is lowered once (:mod:`mrdamper.engine.schedules`; the
same ``rhs``, ``probe`` and ``output`` statements numba compiles: kernel
calls on ``t``, ``x`` and the packed vector ``p``, sums of signals) and
printed by the C dialect of :mod:`mrdamper.printing.emitter`; this module
translates the kernels those statements call to C99. A kernel is a block's plain Python function (numbers in, numbers
out), read from its source: arithmetic, ``abs``, ``**``, ``np.sign``,
``np.tanh`` and the like, ``np.minimum``/``np.maximum``, ``if``, local
names, calls of the module's other kernels, and a tuple returned through
out-pointers. Anything else (an array, a loop, a call of another library)
is :class:`NotPrintable`, naming the function and the construct, so a
diagram that only runs in Python is refused before any file is written.

The C module is what an FMU carries (:mod:`mrdamper.files.fmu`)::

    static void mr_rhs(double t, const double *x, const double *p, double *dx);
    static void mr_probe(double t, const double *x, const double *p, double *g);
    static void mr_output(double t, const double *x, const double *p, double *y);
"""

import ast
import inspect
import re
import textwrap
import types as pytypes
from dataclasses import dataclass

from mrdamper.engine.codegen import NotCompilable
from mrdamper.printing import emitter
from mrdamper.printing.emitter import c_number

#: Python calls and their C forms (``mr_sign`` is numpy's sign, 0 at 0).
CALLS = {"abs": "fabs", "np.abs": "fabs", "np.fabs": "fabs",
         "np.sign": "mr_sign", "np.tanh": "tanh", "np.exp": "exp",
         "np.log": "log", "np.sqrt": "sqrt", "np.sin": "sin", "np.cos": "cos",
         "np.arctan": "atan", "np.sinh": "sinh", "np.cosh": "cosh",
         "math.tanh": "tanh", "math.exp": "exp", "math.log": "log",
         "math.sqrt": "sqrt", "math.sin": "sin", "math.cos": "cos",
         "np.minimum": "mr_min", "np.maximum": "mr_max", "min": "mr_min",
         "max": "mr_max", "float": "", "np.float64": "",
         "np.int64": "(double)(long long)"}

#: The helpers the printed kernels call, in every C module.
PRELUDE = """\
#include <math.h>
static double mr_sign(double v) { return v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : v; }
static double mr_min(double a, double b) { return (a < b || a != a) ? a : b; }
static double mr_max(double a, double b) { return (a > b || a != a) ? a : b; }
"""

_OPERATORS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/",
              ast.Eq: "==", ast.NotEq: "!=", ast.Lt: "<", ast.LtE: "<=",
              ast.Gt: ">", ast.GtE: ">=", ast.And: "&&", ast.Or: "||",
              ast.USub: "-", ast.UAdd: "+", ast.Not: "!"}


class NotPrintable(NotCompilable):
    """A kernel or a leaf the C printer cannot print: the message names
    it and what it uses."""


@dataclass(frozen=True)
class CModule:
    """A diagram printed as C.

    Attributes
    ----------
    source : str
        The C text: :data:`PRELUDE`, the kernels, ``mr_rhs``, ``mr_probe``
        and ``mr_output``.
    nx, np, ng, ny : int
        The sizes of ``x``, ``p``, the probes ``g`` and the outputs ``y``.
    """
    source: str
    nx: int
    np: int
    ng: int
    ny: int


class _Kernel:
    """One kernel function read from its source, printed as C."""

    def __init__(self, function, printer):
        self.function, self.printer = function, printer
        self.name = printer.c_name(function)
        try:
            source = textwrap.dedent(inspect.getsource(function))
        except (OSError, TypeError):
            raise self.refused("its source cannot be read") from None
        tree = ast.parse(source).body[0]
        if not isinstance(tree, ast.FunctionDef):
            raise self.refused("it is not a def")
        self.tree = tree
        args = tree.args
        if (args.vararg or args.kwarg or args.kwonlyargs or args.defaults
                or args.posonlyargs):
            raise self.refused("only plain positional arguments print")
        self.arguments = [a.arg for a in args.args]
        returns = [n for n in ast.walk(tree) if isinstance(n, ast.Return)]
        widths = {len(n.value.elts) if isinstance(n.value, ast.Tuple) else 1
                  for n in returns if n.value is not None}
        if len(widths) != 1:
            raise self.refused("every return must give the same number of "
                               "values")
        self.width = widths.pop()

    def refused(self, why):
        return NotPrintable(f"{self.function.__module__}."
                            f"{self.function.__qualname__} cannot be printed "
                            f"as C: {why}")

    def text(self):
        self.locals = []
        body = []
        for statement in self.tree.body:
            if (isinstance(statement, ast.Expr)
                    and isinstance(statement.value, ast.Constant)):
                continue                    # the docstring
            body += self.statement(statement, 1)
        outs = "".join(f", double *o{k}" for k in range(self.width))
        head = ("static double " if self.width == 1 else "static void ") + (
            f"{self.name}(" + ", ".join(f"double v_{a}" for a in self.arguments)
            + (outs if self.width > 1 else "") + ")")
        if not self.arguments and self.width == 1:
            head = head.replace("()", "(void)")
        declared = [f"    double v_{n};" for n in dict.fromkeys(self.locals)
                    if n not in self.arguments]
        return "\n".join([head + " {", *declared, *body, "}"])

    def statement(self, node, depth):
        pad = "    " * depth
        if isinstance(node, ast.Assign) and len(node.targets) == 1 \
                and isinstance(node.targets[0], ast.Name):
            self.locals.append(node.targets[0].id)
            return [f"{pad}v_{node.targets[0].id} = {self.expr(node.value)};"]
        if isinstance(node, ast.AugAssign) and isinstance(node.target,
                                                          ast.Name):
            op = _OPERATORS.get(type(node.op))
            if op is None or node.target.id not in (self.locals
                                                    + self.arguments):
                raise self.refused(f"line {node.lineno}: this assignment")
            return [f"{pad}v_{node.target.id} = v_{node.target.id} {op} "
                    f"({self.expr(node.value)});"]
        if isinstance(node, ast.Return):
            if self.width == 1:
                return [f"{pad}return {self.expr(node.value)};"]
            return [f"{pad}*o{k} = {self.expr(e)};"
                    for k, e in enumerate(node.value.elts)] + [f"{pad}return;"]
        if isinstance(node, ast.If):
            test = self.expr(node.test)
            lines = [f"{pad}if {test if _wrapped(test) else f'({test})'} {{"]
            for inner in node.body:
                lines += self.statement(inner, depth + 1)
            if node.orelse:
                lines.append(f"{pad}}} else {{")
                for inner in node.orelse:
                    lines += self.statement(inner, depth + 1)
            return lines + [f"{pad}}}"]
        if isinstance(node, ast.Pass):
            return []
        raise self.refused(f"line {node.lineno}: a {type(node).__name__} "
                           f"statement")

    def expr(self, node):
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool):
                return "1.0" if node.value else "0.0"
            if isinstance(node.value, (int, float)):
                return c_number(node.value)
            raise self.refused(f"the constant {node.value!r}")
        if isinstance(node, ast.Name):
            if node.id in self.arguments or node.id in self.locals:
                return f"v_{node.id}"
            value = self.function.__globals__.get(node.id)
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                return c_number(value)
            raise self.refused(f"the name {node.id!r}")
        if isinstance(node, ast.Attribute):
            value = _dotted(node)
            constant = {"np.pi": 3.141592653589793, "math.pi":
                        3.141592653589793, "np.inf": float("inf")}.get(value)
            if constant is not None:
                return c_number(constant)
            raise self.refused(f"the attribute {value}")
        if isinstance(node, ast.BinOp):
            left, right = self.expr(node.left), self.expr(node.right)
            if isinstance(node.op, ast.Pow):
                return f"pow({left}, {right})"
            op = _OPERATORS.get(type(node.op))
            if op is None:
                raise self.refused(f"the operator {type(node.op).__name__}")
            return f"({left} {op} {right})"
        if isinstance(node, ast.UnaryOp):
            return f"({_OPERATORS[type(node.op)]}{self.expr(node.operand)})"
        if isinstance(node, ast.BoolOp):
            op = f" {_OPERATORS[type(node.op)]} "
            return "(" + op.join(self.expr(v) for v in node.values) + ")"
        if isinstance(node, ast.Compare):
            parts, left = [], self.expr(node.left)
            for op, comparator in zip(node.ops, node.comparators):
                if type(op) not in _OPERATORS:
                    raise self.refused(f"the comparison {type(op).__name__}")
                right = self.expr(comparator)
                parts.append(f"({left} {_OPERATORS[type(op)]} {right})")
                left = right
            return parts[0] if len(parts) == 1 else (
                "(" + " && ".join(parts) + ")")
        if isinstance(node, ast.IfExp):
            return (f"({self.expr(node.test)} ? {self.expr(node.body)} : "
                    f"{self.expr(node.orelse)})")
        if isinstance(node, ast.Call):
            return self.call(node)
        raise self.refused(f"a {type(node).__name__} expression")

    def call(self, node):
        if node.keywords:
            raise self.refused("a call with keywords")
        name = _dotted(node.func)
        args = [self.expr(a) for a in node.args]
        if name in CALLS:
            if name in ("min", "max", "np.minimum", "np.maximum") \
                    and len(args) != 2:
                raise self.refused(f"{name} of {len(args)} values")
            return f"{CALLS[name]}({', '.join(args)})"
        called = self.function.__globals__.get(name)
        if isinstance(called, pytypes.FunctionType):
            kernel = self.printer.kernel(called)
            if kernel.width != 1:
                raise self.refused(f"{name} returns {kernel.width} values "
                                   f"inside an expression")
            return f"{kernel.name}({', '.join(args)})"
        raise self.refused(f"the call {name}(...)")


def _wrapped(text):
    """Whether ``text`` is one parenthesised expression, ``(...)``."""
    if not text.startswith("("):
        return False
    depth = 0
    for k, character in enumerate(text):
        depth += {"(": 1, ")": -1}.get(character, 0)
        if depth == 0:
            return k == len(text) - 1
    return False


def _dotted(node):
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        return f"{_dotted(node.value)}.{node.attr}"
    return type(node).__name__


class _Printer:
    """The kernels printed so far, each once, callees first."""

    def __init__(self):
        self.kernels, self.order, self.names = {}, [], {}

    def c_name(self, function):
        key = (function.__module__, function.__qualname__)
        if key not in self.names:
            base = re.sub(r"\W", "_", function.__name__)
            self.names[key] = f"k_{base}_{len(self.names)}"
        return self.names[key]

    def kernel(self, function):
        found = self.kernels.get(function)
        if found is None:
            found = self.kernels[function] = _Kernel(function, self)
            text = found.text()         # callees print (and order) first
            self.order.append(text)
        return found


def c_module(printed):
    """The C module of a diagram's schedule (a
    :class:`mrdamper.engine.schedules.PrintedSchedule`), printed by the C
    dialect of :mod:`mrdamper.printing.emitter`, each kernel it calls
    translated once.

    Raises
    ------
    NotPrintable
        A leaf that is not a block (it runs in Python, or as the user's
        compiled function), a kernel or a constant C cannot take.
    """
    printer = _Printer()
    dialect = emitter.C(printer.kernel, NotPrintable)
    bodies = [dialect.function(f) for f in printed.schedule.functions]
    return CModule("\n".join([PRELUDE, *printer.order, *bodies]) + "\n",
                   printed.nx, printed.np, printed.ng, printed.ny)
