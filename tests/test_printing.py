"""The one printer of a schedule (mrdamper.printing): one schedule
printed as Python, numba-Python and C computes the same numbers, its
sums left to right in their terms' order; what C cannot take is refused
naming the leaf."""

import math

import numpy as np
import pytest
import control as ct

from mrdamper.printing import emitter
from mrdamper.printing import schedule as s


def rate(z, v, a):
    return a * v - z * abs(v)


def pair(z, a):
    return a * z, -z


SUM = s.Sum(((1.0, s.Element("x", 0)), (-1.0, s.Signal(3)),
             (-2.5, s.Element("x", 1)), (0.1, s.Packed(0))))
STATEMENTS = (
    s.Assign((s.Signal(3),), s.Call(rate, (s.Element("x", 0),
                                           s.Element("x", 1),
                                           s.Packed(0))), "leaf"),
    s.Assign((s.Signal(4), s.Signal(5)), s.Call(pair, (s.Signal(3),
                                                       s.Packed(1)), 2),
             "twin"),
    s.Assign((s.Element("dx", 0),), SUM),
    s.Assign((s.Element("dx", 1),), s.Dot(((s.Packed(1), s.Signal(4)),
                                           (s.Packed(0), s.Signal(5))))))
RHS = s.Function("rhs", ("t", "x", "p", "dx"), STATEMENTS)


def test_a_sum_prints_left_to_right_in_its_terms_order():
    python = emitter.Python(lambda f: f.__name__)
    assert python.expression(SUM) == "x[0] - s3 - 2.5 * x[1] + 0.1 * p[0]"
    c = emitter.C(None, ValueError)
    assert c.expression(SUM) == ("(((x[0] - s3) - (2.5 * x[1])) + "
                                 "(0.1 * p[0]))")
    assert python.expression(s.Sum(())) == c.expression(s.Sum(())) == "0.0"


def test_the_python_dialect_runs_what_it_prints():
    python = emitter.Python(lambda f: f.__name__)
    source = "\n".join(python.function(RHS)) + "\n"
    namespace = {"rate": rate, "pair": pair}
    exec(source, namespace)
    x, p, dx = np.array([0.3, -0.7]), np.array([2.0, 0.5]), np.zeros(2)
    namespace["rhs"](0.0, x, p, dx)
    s3 = rate(0.3, -0.7, 2.0)
    s4, s5 = pair(s3, 0.5)
    assert dx[0] == 0.3 - s3 - 2.5 * -0.7 + 0.1 * 2.0
    assert dx[1] == 0.5 * s4 + 2.0 * s5


class _Printed:
    def __init__(self, name, width):
        self.name, self.width = name, width


def test_the_c_dialect_calls_the_printed_kernels_and_declares_locals():
    widths = {rate: 1, pair: 2}
    c = emitter.C(lambda f: _Printed(f"k_{f.__name__}", widths[f]),
                  ValueError)
    text = c.function(RHS)
    assert text.startswith("static void mr_rhs(double t, const double *x, "
                           "const double *p, double *dx) {")
    assert "    s3 = k_rate(x[0], x[1], p[0]);" in text
    assert "    k_pair(s3, p[1], &s4, &s5);" in text
    assert "    dx[1] = ((p[1] * s4) + (p[0] * s5));" in text
    assert [line for line in text.splitlines() if "double s" in line] == [
        "    double s3 = 0.0;", "    double s4 = 0.0;", "    double s5 = 0.0;"]


def test_c_refuses_a_users_leaf_and_an_array_naming_the_leaf():
    c = emitter.C(lambda f: _Printed("k", 1), ValueError)
    user = s.UserCall(0, "building.law", "output", slice(0, 0),
                      (s.Element("x", 0),), (s.Signal(2),), name="output0")
    with pytest.raises(ValueError, match=r"^building\.law: a leaf that is "
                                         r"not a block"):
        c.function(s.Function("probe", ("t", "x", "p", "g"), (user,)))
    table = s.Assign((s.Signal(2),), s.Call(rate, (s.PackedArray(0, 1),
                                                   s.Packed(4),
                                                   s.Packed(5))), "road")
    with pytest.raises(ValueError, match=r"^road: the diagram holds a "
                                         r"constant that is not a number"):
        c.function(s.Function("rhs", ("t", "x", "p", "dx"), (table,)))


def _law(t, x, u, params):
    return [math.tanh(u[0])]


def test_the_c_module_of_a_diagram_with_a_users_leaf_names_it():
    from mrdamper.engine.codegen import printed_schedule
    from mrdamper.engine.cprinter import NotPrintable, c_module
    from mrdamper.engine.fastpath import flatten
    law = ct.nlsys(None, _law, inputs=["v"], outputs=["f"], name="law")
    compiled = flatten(law)
    printed = printed_schedule(compiled, [], compiled.resolve_params(),
                               np.zeros(1))
    assert [f.name for f in printed.schedule.functions] == [
        "rhs", "probe", "output"]
    with pytest.raises(NotPrintable, match=r"^law: a leaf that is not a "
                                           r"block of mrdamper\.blocks"):
        c_module(printed)


def test_the_python_dialect_prints_the_vector_program_of_the_python_backend():
    """The Python backend's statements (a leaf's vector function called on
    a view, on gathered or multiplied signals, written in place or into a
    slice; an optional argument; the copies returned) print as Python
    that computes what numpy computes directly; C refuses them."""
    signals = np.arange(6.0)
    gains = np.array([[1.0, -2.0, 0.0, 0.0, 0.0, 0.5]])
    namespace = {"s": signals, "s_u": signals[:2], "out": np.zeros(2),
                 "g": np.array([4, 1]), "m": gains, "empty": np.empty,
                 "n": 3, "f": lambda t, w: t * w}
    program = (
        s.Given("u", s.Whole("s_u")),
        s.Assign((s.Whole("out"),), s.VectorCall(
            "f", (s.Name("t"), s.Indexed("s", "g")))),
        s.Assign((s.Name("dx"),), s.VectorCall("empty", (s.Name("n"),))),
        s.Assign((s.Range("dx", 0, 1),), s.VectorCall(
            "f", (s.Name("t"), s.Product("m", "s")))),
        s.Assign((s.Range("dx", 1, 3),), s.Copy(s.Range("s", 2, 4))))
    function = s.Function("run", ("t", "u=None"), program, s.Name("dx"))
    text = "\n".join(emitter.Python(None).function(function)) + "\n"
    exec(compile(text, "<vector program>", "exec"), namespace)
    dx = namespace["run"](2.0, np.array([7.0, 9.0]))
    assert signals[:2].tolist() == [7.0, 9.0]                 # u given
    assert namespace["out"].tolist() == [2.0 * 4.0, 2.0 * 9.0]
    assert dx[0] == 2.0 * (7.0 - 18.0 + 2.5)
    assert dx[1:].tolist() == [2.0, 3.0]
    namespace["run"](1.0)                                      # u not given
    assert signals[:2].tolist() == [7.0, 9.0]
    c = emitter.C(lambda f: None, ValueError)
    with pytest.raises(ValueError, match=r"a (Whole|VectorCall) does not print as C"):
        c.function(s.Function("rhs", ("t", "x", "p", "dx"), (program[1],)))
