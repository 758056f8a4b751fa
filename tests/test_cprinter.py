"""The diagram's schedule printed as C (mrdamper.engine.cprinter): for
every damper model of the registry, the C module compiled here gives the
derivatives and outputs the Python backend gives (each block's kernel
called as Python, flattened by mrdamper.engine.fastpath) at random states
and inputs; what C cannot take is refused, naming the function."""

import ctypes
import subprocess

import numpy as np
import pytest

from mrdamper.engine.codegen import printed_schedule
from mrdamper.engine.cprinter import NotPrintable, c_module, c_number
from mrdamper.engine.fastpath import flatten
from mrdamper.engine.runs import DAMPERS
from mrdamper.files.fmu_export import toolchains

EXPORTS = """
void rhs(double t, const double *x, const double *p, double *dx)
{ mr_rhs(t, x, p, dx); }
void output(double t, const double *x, const double *p, double *y)
{ mr_output(t, x, p, y); }
"""


def compiled_c(source, folder):
    """The shared library of ``source`` built by the FMU's toolchain."""
    command = toolchains().get("linux64")
    if command is None:
        pytest.skip("no toolchain builds linux64 here")
    (folder / "m.c").write_text(source + EXPORTS)
    done = subprocess.run([*command, "-shared", "-fPIC", "-O2", "-Wall",
                           "-Werror", "-Wno-unused-function", "-o",
                           str(folder / "m.so"), str(folder / "m.c"), "-lm"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return ctypes.CDLL(str(folder / "m.so"))


def call(function, t, x, p, n):
    out = np.zeros(n)
    pointer = ctypes.c_void_p
    function(ctypes.c_double(t), x.ctypes.data_as(pointer),
             p.ctypes.data_as(pointer), out.ctypes.data_as(pointer))
    return out


@pytest.mark.parametrize("model", sorted(DAMPERS))
def test_the_printed_c_is_the_python_backends_diagram(model, tmp_path):
    damper = DAMPERS[model]()
    compiled = flatten(damper)
    params = compiled.resolve_params({})
    schedule = printed_schedule(compiled, [], params,
                                np.zeros(damper.ninputs))
    library = compiled_c(c_module(schedule).source, tmp_path)
    bound = compiled.bind({})
    rng = np.random.default_rng(3)
    for _ in range(50):
        t = float(rng.uniform(0, 2))
        x = np.ascontiguousarray(rng.normal(size=damper.nstates) * 0.2)
        u = rng.normal(size=damper.ninputs)
        p = schedule.p.copy()
        p[schedule.u_offset:schedule.u_offset + damper.ninputs] = u
        bound.set_inputs(u)
        np.testing.assert_allclose(
            call(library.rhs, t, x, p, damper.nstates), bound.rhs(t, x),
            rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(
            call(library.output, t, x, p, damper.noutputs),
            bound.output(t, x, u), rtol=1e-12, atol=1e-9)


def a_kernel_with_a_loop(v, n):
    total = 0.0
    for k in range(3):
        total += v
    return total


def test_what_c_cannot_take_is_refused_naming_the_function():
    from mrdamper.engine.cprinter import _Printer
    with pytest.raises(NotPrintable, match=r"a_kernel_with_a_loop cannot be "
                                           r"printed as C: line \d+: a For"):
        _Printer().kernel(a_kernel_with_a_loop)


@pytest.mark.parametrize("value", [0.1, 1e-300, -2.5e17, 3.0, 1 / 3])
def test_a_number_prints_as_a_c_literal_that_reads_back_exactly(value):
    text = c_number(value)
    assert float(text) == value
    assert "." in text or "e" in text           # a double, not an int
