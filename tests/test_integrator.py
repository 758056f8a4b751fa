"""The compiled integrator (mrdamper.engine.integrator) against analytic solutions
and SciPy: accuracy, SciPy RK45's step sequence, events, max_step, a stiff
problem, failures, and numba's on-disk cache. ``python3
tests/test_integrator.py`` prints the timings quoted in the module's
docstring."""

import os
import subprocess
import sys
import timeit
from pathlib import Path

import numba
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from mrdamper.engine.steps import GAUSS_WEIGHTS as GAUSS_WEIGHTS_
from mrdamper.engine.integrator import (KERNEL, METHODS, Kernel, Status,
                                        integrate, kernel, no_probe,
                                        solve_segment)


def solve(rhs, probe, p, x0, t0, t_end, t_eval, levels, directions, method,
          rtol, atol, max_step):
    """The compiled entry point for one stop, its seven values."""
    return solve_segment(rhs, probe, p, x0, t0, np.array([t_end]), t_eval,
                         levels, directions, method, rtol, atol, max_step)

ROOT = Path(__file__).resolve().parents[1]
A = np.array([[-0.1, 2.0, 0.3], [-2.0, -0.1, 0.0], [0.0, 0.5, -0.5]])


@numba.njit(KERNEL, cache=True)
def linear(t, x, p, dx):
    """x' = A x (eigenvalues -0.1 +- 2i and about -0.5)."""
    dx[0] = -0.1 * x[0] + 2.0 * x[1] + 0.3 * x[2]
    dx[1] = -2.0 * x[0] - 0.1 * x[1]
    dx[2] = 0.5 * x[1] - 0.5 * x[2]


@numba.njit(KERNEL, cache=True)
def forced(t, x, p, dx):
    """x' = -x + sin(w t), w = p[0]: non-autonomous."""
    dx[0] = -x[0] + np.sin(p[0] * t)


@numba.njit(KERNEL, cache=True)
def van_der_pol(t, x, p, dx):
    """x'' = mu (1 - x^2) x' - x, mu = p[0]."""
    dx[0] = x[1]
    dx[1] = p[0] * (1.0 - x[0] * x[0]) * x[1] - x[0]


@numba.njit(KERNEL, cache=True)
def oscillator(t, x, p, dx):
    """x1' = x2, x2' = -x1."""
    dx[0] = x[1]
    dx[1] = -x[0]


@numba.njit(KERNEL, cache=True)
def still(t, x, p, dx):
    """x' = 0."""
    dx[0] = 0.0


@numba.njit(KERNEL, cache=True)
def decay(t, x, p, dx):
    """x' = -x."""
    dx[0] = -x[0]


@numba.njit(KERNEL, cache=True)
def square(t, x, p, dx):
    """x' = x^2: from x(0) = 1, x = 1 / (1 - t), infinite at t = 1."""
    dx[0] = x[0] * x[0]


@numba.njit(KERNEL, cache=True)
def root_of_time(t, x, p, dx):
    """x' = sqrt(0.5 - t): NaN beyond t = 0.5."""
    dx[0] = np.sqrt(0.5 - t)


@numba.njit(KERNEL, cache=True)
def first_state(t, x, p, g):
    """Every watched signal is x1."""
    for j in range(g.size):
        g[j] = x[0]


def vdp_py(mu):
    return lambda t, x: [x[1], mu * (1 - x[0] ** 2) * x[1] - x[0]]


@pytest.mark.parametrize("method", list(METHODS))
def test_linear_system_matches_the_matrix_exponential(method):
    x0 = np.array([1.0, 0.0, -0.5])
    t_eval = np.linspace(0.0, 10.0, 21)
    seg = integrate(linear, x0, (0.0, 10.0), t_eval, method=method,
                    rtol=1e-10, atol=1e-10)
    assert seg.status == 0 and seg.event == -1 and seg.t_event == 10.0
    exact = np.stack([expm(A * t) @ x0 for t in t_eval], axis=1)
    assert np.abs(seg.y - exact).max() < 1e-8
    # t_eval at t0 is x0, at t_end the end state, both exactly
    assert np.array_equal(seg.y[:, 0], x0)
    assert np.array_equal(seg.y[:, -1], seg.x_event)


@pytest.mark.parametrize("method", list(METHODS))
def test_non_autonomous_rhs_matches_the_analytic_solution(method):
    w = 10.0
    t = np.linspace(0.0, 5.0, 51)
    seg = integrate(forced, [1.0], (0.0, 5.0), t, p=[w], method=method,
                    rtol=1e-9, atol=1e-11)
    particular = (np.sin(w * t) - w * np.cos(w * t)) / (1 + w * w)
    exact = (1.0 + w / (1 + w * w)) * np.exp(-t) + particular
    assert np.abs(seg.y[0] - exact).max() < 1e-7


@pytest.mark.parametrize("method", ["RK45", "RK23"])
def test_an_explicit_tableau_follows_scipy_step_for_step(method):
    """One explicit step (stepping.explicit_attempt) over each tableau
    takes SciPy's own method's steps: the same rhs calls, and step ends
    within 1e-5 of a step's length. Not closer: the error estimate sums
    stages that cancel to some 1e-6 of their size, in another order than
    ``np.dot``'s, so its rounding moves each next step's length, and the
    ends drift apart (the previous code's ends are these, bit for bit)."""
    ref = solve_ivp(vdp_py(1.0), (0.0, 20.0), [2.0, 0.0], method=method,
                    rtol=1e-8, atol=1e-10, dense_output=True)

    @numba.njit(KERNEL)
    def step_ends(t_a, row, config, acc):
        acc[int(acc[0]) + 1] = row[0]
        acc[0] += 1.0
    acc = np.zeros(ref.t.size + 2)
    seg = integrate(van_der_pol, [2.0, 0.0], (0.0, 20.0), ref.t, p=[1.0],
                    method=method, rtol=1e-8, atol=1e-10,
                    observed=(decay, step_ends, np.array([0.0, 1.0]), 1,
                              np.zeros(1), acc))
    ends = acc[1:int(acc[0]) + 1]
    assert seg.nfev == ref.nfev
    assert ends.size == ref.t.size - 1
    assert (np.abs(ends - ref.t[1:]) / np.diff(ref.t)).max() < 1e-5
    assert np.abs(seg.y - ref.y).max() < 1e-9


@pytest.mark.parametrize("method", list(METHODS))
@pytest.mark.parametrize("direction, expected", [
    (0, np.arcsin(0.5)), (1, np.arcsin(0.5)), (-1, np.pi - np.arcsin(0.5))])
def test_event_time_and_the_outputs_before_it(method, direction, expected):
    t_eval = np.linspace(0.0, 10.0, 101)
    seg = integrate(oscillator, [0.0, 1.0], (0.0, 10.0), t_eval,
                    probe=first_state, levels=[0.5], directions=[direction],
                    method=method, rtol=1e-13, atol=1e-14)
    assert seg.status == 1 and seg.event == 0
    assert abs(seg.t_event - expected) < 1e-12
    assert abs(seg.x_event[0] - 0.5) < 1e-12
    assert np.array_equal(seg.t, t_eval[t_eval <= seg.t_event])
    assert np.abs(seg.y[0] - np.sin(seg.t)).max() < 1e-11


@numba.njit(KERNEL, cache=True)
def gauss_of_first_output(t_a, row, config, acc):
    """An observer: acc = [steps, integral of output 0 by the Gauss nodes
    (config the fractions: the five Gauss nodes, after 0 if it is
    there), first t_a, last t_b, largest gap between steps, largest
    |output 0 - sin t| at the fractions]."""
    n_out = (row.size - 1) // config.size
    if acc[0] == 0:
        acc[2] = t_a
    else:
        acc[4] = max(acc[4], abs(t_a - acc[3]))
    h = row[0] - t_a
    first = 1 if config[0] == 0.0 else 0
    for j in range(GAUSS_WEIGHTS_.size):
        acc[1] += h * GAUSS_WEIGHTS_[j] * row[1 + (first + j) * n_out]
    for j in range(config.size):
        t = t_a + config[j] * h
        acc[5] = max(acc[5], abs(row[1 + j * n_out] - np.sin(t)))
    acc[3] = row[0]
    acc[0] += 1


@numba.njit(KERNEL, cache=True)
def both_states(t, x, p, y):
    y[0], y[1] = x[0], x[1]


@pytest.mark.parametrize("ends", [False, True])
@pytest.mark.parametrize("method", list(METHODS))
def test_observed_steps_are_the_dense_output_and_change_nothing(method,
                                                                ends):
    """An observed segment takes the plain one's steps (the same outputs, bit for bit,
    whatever t_eval) and shows each one to the observer with the outputs
    at the fractions on its dense output: the steps tile [0, t_event]
    (the last cut at the located crossing), every sample is on sin t to
    the dense output's accuracy, and the Gauss sum of sin t over the
    steps is 1 - cos(t_event). The fractions are the ride's (the Gauss
    nodes), or with the steps' ends (0, where the row is the step
    before's last, and 1)."""
    from mrdamper.engine.steps import FRACTIONS
    if ends:
        FRACTIONS = np.concatenate([[0.0], FRACTIONS, [1.0]])
    options = dict(probe=first_state, levels=[0.5], directions=[-1],
                   method=method, rtol=1e-11, atol=1e-13)
    t_eval = np.linspace(0.0, 10.0, 101)
    plain = integrate(oscillator, [0.0, 1.0], (0.0, 10.0), t_eval, **options)
    acc = np.zeros(6)
    seg = integrate(oscillator, [0.0, 1.0], (0.0, 10.0), t_eval,
                    observed=(both_states, gauss_of_first_output, FRACTIONS,
                              2, FRACTIONS, acc), **options)
    assert np.array_equal(seg.y, plain.y) and seg.nfev == plain.nfev
    assert seg.t_event == plain.t_event
    assert acc[0] > 10 and acc[2] == 0.0 and acc[3] == seg.t_event
    assert acc[4] == 0.0                       # no gap between steps
    assert acc[5] < 1e-9
    assert acc[1] == pytest.approx(1 - np.cos(seg.t_event), rel=1e-9)
    # the steps do not depend on the output times
    other = np.zeros(6)
    integrate(oscillator, [0.0, 1.0], (0.0, 10.0), [10.0],
              observed=(both_states, gauss_of_first_output, FRACTIONS, 2,
                        FRACTIONS, other), **options)
    assert np.array_equal(other, acc)


def test_a_signal_starting_on_its_level_does_not_fire():
    # x1 = 0.5 cos t + sin t starts on 0.5 and rises: the first crossing
    # is its fall back through 0.5
    seg = integrate(oscillator, [0.5, 1.0], (0.0, 10.0), probe=first_state,
                    levels=[0.5], rtol=1e-12, atol=1e-14)
    r, phase = np.hypot(0.5, 1.0), np.arctan2(0.5, 1.0)
    assert seg.status == 1
    assert abs(seg.t_event - (np.pi - np.arcsin(0.5 / r) - phase)) < 1e-10
    # a signal resting on its level never crosses it
    seg = integrate(still, [0.5], (0.0, 3.0), probe=first_state,
                    levels=[0.5])
    assert seg.status == 0 and seg.event == -1


def test_the_earliest_of_two_roots_in_one_step_wins():
    seg = integrate(oscillator, [0.0, 1.0], (0.0, 3.0), probe=first_state,
                    levels=[0.5 + 1e-7, 0.5], rtol=1e-10, atol=1e-12)
    assert seg.event == 1 and abs(seg.t_event - np.arcsin(0.5)) < 1e-10


@pytest.mark.parametrize("method, calls_per_step", [("RK45", 6),
                                                    ("RK23", 3),
                                                    ("Rodas4", 8)])
def test_max_step_is_honoured_and_the_end_hit_exactly(method,
                                                      calls_per_step):
    seg = integrate(decay, [1.0], (0.0, 10.0), [10.0], method=method,
                    max_step=0.1)
    assert seg.status == 0 and seg.t_event == 10.0
    assert seg.nfev >= calls_per_step * 10.0 / 0.1
    assert seg.y[0, 0] == seg.x_event[0]
    assert abs(seg.x_event[0] - np.exp(-10.0)) < 1e-6


def test_stiff_van_der_pol():
    mu, t_eval = 1000.0, np.linspace(0.0, 1000.0, 11)

    def jac(t, x):
        return [[0, 1], [-2 * mu * x[0] * x[1] - 1, mu * (1 - x[0] ** 2)]]

    ref = solve_ivp(vdp_py(mu), (0.0, 1000.0), [2.0, 0.0], method="Radau",
                    t_eval=t_eval, jac=jac, rtol=1e-10, atol=1e-10)
    stiff = integrate(van_der_pol, [2.0, 0.0], (0.0, 1000.0), t_eval,
                      p=[mu], method="Rodas4", rtol=1e-8, atol=1e-8)
    explicit = integrate(van_der_pol, [2.0, 0.0], (0.0, 1000.0), [1000.0],
                         p=[mu], method="RK45", rtol=1e-8, atol=1e-8)
    assert stiff.status == 0 and explicit.status == 0
    assert stiff.nfev * 100 < explicit.nfev
    assert np.abs(stiff.y[0] - ref.y[0]).max() < 1e-5
    assert np.abs(stiff.y[1] - ref.y[1]).max() < 1e-6


@pytest.mark.parametrize("method", list(METHODS))
def test_blow_up_stops_near_its_time(method):
    seg = integrate(square, [1.0], (0.0, 2.0), method=method)
    assert seg.status in (-1, -2) and abs(seg.t_event - 1.0) < 2e-3
    if method != "Rodas4":            # where SciPy's own method gives up
        ref = solve_ivp(lambda t, x: x * x, (0.0, 2.0), [1.0],
                        method=method)
        assert ref.status == -1 and seg.t_event == ref.t[-1]


@pytest.mark.parametrize("method", list(METHODS))
def test_a_non_finite_derivative_is_reported_where_it_happens(method):
    seg = integrate(root_of_time, [0.0], (0.0, 1.0), method=method)
    assert seg.status == -2 and abs(seg.t_event - 0.5) < 1e-6
    seg = integrate(root_of_time, [0.0], (0.6, 1.0), method=method)
    assert seg.status == -2 and seg.t_event == 0.6 and seg.nfev == 1


def test_edge_cases_of_the_arguments():
    empty = integrate(decay, [1.0], (0.0, 1.0), t_eval=[])
    assert empty.status == 0 and empty.y.shape == (1, 0)
    ref = solve_ivp(lambda t, x: -x, (0.0, 1.0), [1.0])   # default tols
    assert abs(empty.x_event[0] - ref.y[0, -1]) < 1e-12
    out = solve(kernel(decay), kernel(no_probe), np.zeros(0), np.ones(1),
                0.0, 1.0, np.zeros(0), np.zeros(0), np.zeros(0), 7, 1e-3,
                1e-6, np.inf)
    assert out[0] == -3 == Status.UNKNOWN_METHOD
    assert Status(out[0]).describe().startswith("unknown method code")
    # a dispatcher works as well as a Kernel
    direct = solve(decay, no_probe, np.zeros(0), np.ones(1), 0.0, 1.0,
                   np.zeros(0), np.zeros(0), np.zeros(0), 0, 1e-3, 1e-6,
                   np.inf)
    assert direct[0] == 0 and direct[6][0] == empty.x_event[0]
    assert isinstance(kernel(decay), Kernel) and kernel(decay) is kernel(
        kernel(decay))


def test_the_compiled_entry_point_is_loaded_from_the_disk_cache():
    code = ("import mrdamper.engine.integrator as m;"
            "print(len(m.solve_segment.stats.cache_hits),"
            " len(m.solve_segment.stats.cache_misses))")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    for _ in range(2):
        done = subprocess.run([sys.executable, "-c", code], cwd=ROOT,
                              env=env, capture_output=True, text=True,
                              timeout=300)
        assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["1", "0"]


#: A module of two small entry points compiled as the integrator's are
#: (:func:`mrdamper.engine.kernelcache.compile_entry_points`); run, it
#: prints whether each was a miss of numba's disk cache in this process
#: (compiled here) and the children it forked.
TWO_ENTRIES = '''
import os, sys
import numba
from numba import types
from mrdamper.engine import kernelcache

forks = []
real_fork = os.fork
def fork():
    pid = real_fork()
    if pid:
        forks.append(pid)
    return pid
os.fork = fork

@numba.njit(cache=True)
def plain(x):
    return x + 1.0

@numba.njit(cache=True)
def observed(x):
    return x * 2.0

entries = ((plain, types.float64(types.float64)),
           (observed, types.float64(types.float64)))
# both processes start compiling together (each waits for the other)
ready = sys.argv[1]
open(ready + "." + str(os.getpid()), "w").close()
import glob, time
while len(glob.glob(ready + ".*")) < 2:
    time.sleep(0.001)
kernelcache.compile_entry_points(entries)
assert plain(1) == 2.0 and observed(3.0) == 6.0
with_int = False
try:
    plain.compile(types.int64(types.int64))
except RuntimeError:
    with_int = True
print(plain.stats.cache_misses.total(), observed.stats.cache_misses.total(),
      len(forks), with_int)
'''


def test_a_cold_cache_compiles_the_entry_points_at_once_and_once(tmp_path):
    """From an empty cache the first process forks a child that compiles
    the second entry point into the cache (its own load is no miss),
    while a second process started beside it waits on the lock and loads
    both: nothing is compiled twice. Then, as numba's signature in the
    decorator would, no other signature compiles."""
    module = tmp_path / "two_entries.py"
    module.write_text(TWO_ENTRIES)
    env = {**os.environ, "PYTHONPATH": str(ROOT),
           "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    first, second = (subprocess.Popen([sys.executable, str(module),
                                       str(tmp_path / "ready")],
                                      env=env, stdout=subprocess.PIPE,
                                      stderr=subprocess.PIPE, text=True)
                     for _ in range(2))
    said = []
    for run in (first, second):
        out, err = run.communicate(timeout=300)
        assert run.returncode == 0, err
        said.append(out.split())
    # one of them compiled the first entry point and forked for the
    # second; the other compiled nothing and forked nothing
    assert sorted(said) == [["0", "0", "0", "True"], ["1", "0", "1", "True"]]

def best_ms(call, repeat=5):
    """The best of ``repeat`` wall times of ``call()``, in ms."""
    return min(timeit.repeat(call, number=1, repeat=repeat)) * 1e3


def measure():
    """The numbers quoted in mrdamper.engine.integrator's docstring."""
    f, g = kernel(decay), kernel(no_probe)
    args = (np.zeros(0), np.ones(1), 0.0, 1e-3, np.array([1e-3]),
            np.zeros(0), np.zeros(0), 0, 1e-3, 1e-6, np.inf)
    for name, call in [("solve, Kernels", lambda: solve(f, g, *args)),
                       ("solve, dispatchers",
                        lambda: solve(decay, no_probe, *args)),
                       ("integrate", lambda: integrate(decay, [1.0],
                                                       (0, 1e-3)))]:
        per_call = min(timeit.repeat(call, number=2000, repeat=5)) / 2000
        print(f"per call, {name}: {per_call * 1e6:.1f} us")
    p1, compiled = np.array([1.0]), van_der_pol.py_func

    def python_rhs(t, x):
        dx = np.empty(2)
        compiled(t, x, p1, dx)
        return dx

    def numba_rhs(t, x):
        dx = np.empty(2)
        van_der_pol(t, x, p1, dx)
        return dx
    cases = [("mu=1, [0, 20], rtol 1e-8, atol 1e-10", 1.0, 20.0, 1e-8,
              1e-10, [("RK45", python_rhs, "Python rhs"),
                      ("RK45", numba_rhs, "numba rhs")]),
             ("mu=1000, [0, 1000], rtol = atol = 1e-6", 1000.0, 1000.0,
              1e-6, 1e-6, [("Radau", vdp_py(1000.0), "Python rhs")])]
    for label, mu, t_end, rtol, atol, references in cases:
        for method in METHODS:
            def run():
                return integrate(van_der_pol, [2.0, 0.0], (0.0, t_end),
                                 p=[mu], method=method, rtol=rtol, atol=atol)
            print(f"vdp {label}, {method}: {run().nfev} rhs calls, "
                  f"{best_ms(run):.2f} ms")
        for method, fun, what in references:
            def run():
                return solve_ivp(fun, (0.0, t_end), [2.0, 0.0],
                                 method=method, rtol=rtol, atol=atol)
            print(f"vdp {label}, SciPy {method} ({what}): {run().nfev} rhs "
                  f"calls, {best_ms(run, 3):.1f} ms")


if __name__ == "__main__":
    measure()
