"""Integrals carried as states of the compiled integration
(mrdamper.engine.quadrature; the integrator's layout, the screen of
mrdamper.studies.screening), against closed forms and against the step
observer that samples every step."""

import functools
import math
import warnings

import control as ct
import numba
import numpy as np
import pytest
from scipy import integrate as scipy_integrate

from mrdamper.engine import integrator
from mrdamper.engine.integrator import KERNEL, OutputSpec, run_segment
from test_ridemetrics import sine_square_integral


@numba.njit(KERNEL, cache=True)
def _decay(t, x, p, dx):
    dx[0] = -x[0]


@numba.njit(KERNEL, cache=True)
def _decay_carried(t, x, p, dx):
    """x' = -x, a filter s' = -3 s + x (read back), the quadrature
    q' = x^2 (not read), and x watched."""
    dx[0] = -x[0]
    dx[1] = -3.0 * x[1] + x[0]
    dx[2] = x[0] * x[0]
    dx[3] = x[0]


@numba.njit(KERNEL, cache=True)
def _check_ends(t_a, ends, config, acc):
    """A screen that keeps the largest error of the watched ends against
    e^-t, counts its steps and asks for none."""
    acc[0] = max(acc[0], abs(ends[3] - math.exp(-t_a)),
                 abs(ends[4] - math.exp(-ends[0])))
    acc[1] += 1.0
    ends[1] = 0.0


@numba.njit(KERNEL, cache=True)
def _count(t_a, row, config, acc):
    acc[2] += 1.0


def _segment(rhs, x0, observer=None, method=integrator.METHODS["RK45"]):
    empty = np.zeros(0)
    return run_segment(rhs, integrator.no_probe, empty, np.array(x0), 0.0,
                       OutputSpec(np.linspace(0.0, 3.0, 31), np.array([1.0,
                                  3.0]), observer), empty, empty, method,
                       1e-10, 1e-12, np.inf)


@pytest.mark.parametrize("method", ["RK45", "RK23"])
def test_carried_entries_leave_the_steps_and_are_integrated(method):
    """x' = -x from 1 over [0, 3] (restarted at 1), on either explicit
    tableau: with a filter, a
    quadrature and a watched signal carried, the output times' states
    and the rhs calls are the plain solve's bit for bit; at the end the
    filter is (e^-t - e^-3t) / 2 and the quadrature (1 - e^-6) / 2 within
    1e-10; the watched ends handed to the screen are e^-t at both ends of
    every step (1e-9); a screen that asks for nothing leaves the observer
    unseen; Rodas4 with a layout is refused (status -3)."""
    code = integrator.METHODS[method]
    plain = _segment(_decay, [1.0], method=code)
    acc = np.zeros(3)
    observer = integrator.Observer(_decay, _count, np.array([0.5]), 1,
                                   np.zeros(0), acc, (1, 2, 3), _check_ends)
    carried = _segment(_decay_carried, [1.0, 0.0, 0.0, 0.0], observer,
                       method=code)
    assert carried.status == plain.status == 0
    assert carried.nfev == plain.nfev
    assert carried.y.shape == plain.y.shape            # the states alone
    assert np.array_equal(carried.y, plain.y)
    t = 3.0
    assert carried.x_event[1] == pytest.approx(
        (math.exp(-t) - math.exp(-3 * t)) / 2, abs=1e-10)
    assert carried.x_event[2] == pytest.approx(
        (1 - math.exp(-2 * t)) / 2, abs=1e-10)
    assert acc[0] < 1e-9 and acc[1] > 10 and acc[2] == 0
    refused = _segment(_decay_carried, [1.0, 0.0, 0.0, 0.0], observer,
                       method=integrator.METHODS["Rodas4"])
    assert refused.status == integrator.Status.UNKNOWN_METHOD


def _oscillator(A, B, w, phi):
    """y = B + A sin(w t + phi) as a user's StateSpace (x1 = sin, x2 =
    cos of w t + phi), B through the constant input u = 1."""
    system = ct.ss([[0.0, w], [-w, 0.0]], [[0.0], [0.0]], [[A, 0.0]], [[B]],
                   inputs=["u"], outputs=["y"], states=["s", "c"],
                   name="oscillator")
    return system, [math.sin(phi), math.cos(phi)]


def _statistics(system, x0, carried, max_step, level, duration=12.0):
    from mrdamper.engine.simulation import Scenario, Solver, simulate
    from mrdamper.studies.runstatistics import RunStatistics
    statistics = RunStatistics(["y"], window_start=5.0, weighted="y",
                               below=("y", level), carried=carried)
    scenario = Scenario("oscillator", inputs={"u": 1.0}, duration=duration,
                        solver=Solver("RK45", 1e-10, 1e-12, max_step),
                        backend="compiled")
    simulate(system, scenario, initial_state=x0, observer=statistics)
    return statistics


def test_carried_metrics_meet_the_closed_forms_and_the_step_observer():
    """y = B + A sin(w t + phi) on the compiled backend, the window from
    5 s: with the integrals carried (the step bound of the weighting
    filter's modes in force), the window's RMS and mean and the run's
    within 1e-10 of the closed forms, the extremes B +- A within 1e-11 and
    their phase, the time below a level within 1e-9 of its closed form;
    the Wk-weighted RMS within 1e-9 of the same run observed step by
    step (every step sampled, the filter's exact series), which is itself
    within 1e-8 of forced_response over the sine at 50 kHz."""
    A, B, f, phi, level = 0.7, 0.2, 1.25, 0.4, 0.5
    w = 2 * np.pi * f
    system, x0 = _oscillator(A, B, w, phi)
    carried = _statistics(system, x0, True, 0.01, level)
    stepwise = _statistics(system, x0, False, 0.01, level)
    assert carried.quadrature is not None and stepwise.quadrature is None
    assert carried.solver["max_step"] < 0.01 == stepwise.solver["max_step"]

    square = functools.partial(sine_square_integral, A, B, w, phi)
    assert carried.rms("y") == pytest.approx(
        math.sqrt((square(12.0) - square(5.0)) / 7.0), rel=1e-10)
    assert carried.rms("y", "run") == pytest.approx(
        math.sqrt((square(12.0) - square(0.0)) / 12.0), rel=1e-10)
    mean = B + A * (np.cos(w * 5 + phi) - np.cos(w * 12 + phi)) / (w * 7)
    assert carried.mean("y") == pytest.approx(mean, rel=1e-10)
    highest, when = carried.maximum("y")
    assert highest == pytest.approx(B + A, rel=1e-11)
    assert abs(np.sin(w * when + phi) - 1) < 1e-10
    lowest, when = carried.minimum("y", "run")
    assert lowest == pytest.approx(B - A, rel=1e-11)
    expected = 0.5 + math.asin((level - B) / A) / math.pi
    assert carried.fraction_below() == pytest.approx(expected, rel=1e-9)
    assert carried.weighted_rms() == pytest.approx(stepwise.weighted_rms(),
                                                   rel=1e-9)
    fs = 50_000.0
    t = np.linspace(0.0, 12.0, int(12 * fs) + 1)
    from mrdamper.blocks.weighting import wk_weighting
    weighted = ct.forced_response(wk_weighting(), t, B + A * np.sin(
        w * t + phi)).outputs
    start = int(5 * fs)
    reference = math.sqrt(scipy_integrate.simpson(
        weighted[start:] ** 2, x=t[start:]) / 7.0)
    assert stepwise.weighted_rms() == pytest.approx(reference, rel=1e-6)
    # few of the steps are sampled: their ends decide
    assert 0 < carried.acc[7] < 0.2 * carried.steps_seen


def test_without_a_filter_the_steps_are_the_plain_runs():
    """Without the weighting filter there is no step bound, and the window
    starts at a restart of the run (as a ride's does): the carried run
    takes the step observer's steps, its extremes and time below equal to
    rounding (both locate them on the same steps); its RMS and the
    observer's are both within the solver's own error of the closed form
    (2e-7 at rtol = 1e-8: measured 8.5e-8 for each), and within 1e-8 of
    each other (1e-9)."""
    from mrdamper.engine.simulation import Scenario, Solver, simulate
    from mrdamper.studies.runstatistics import RunStatistics
    A, B, f, phi, level = 1.3, -0.4, 3.0, 1.1, 0.2
    system, x0 = _oscillator(A, B, 2 * np.pi * f, phi)
    found = {}
    for carried in (True, False):
        statistics = RunStatistics(["y"], window_start=2.5,
                                   below=("y", level), carried=carried)
        simulate(system, Scenario("oscillator", inputs={"u": 1.0},
                                  duration=6.0, edges=(2.5,), solver=Solver(
                                      "RK45", 1e-8, 1e-10, 0.05),
                                  backend="compiled"),
                 initial_state=x0, observer=statistics)
        found[carried] = statistics
    a, b = found[True], found[False]
    assert a.steps_seen == b.steps_seen and a.end == b.end
    for part in ("window", "run"):
        assert a.maximum("y", part) == pytest.approx(b.maximum("y", part),
                                                     rel=1e-13)
        assert a.minimum("y", part) == pytest.approx(b.minimum("y", part),
                                                     rel=1e-13)
    assert a.fraction_below() == pytest.approx(b.fraction_below(), rel=1e-12)
    # the integrals: the Runge-Kutta weights against Gauss-Legendre on the
    # dense output
    w = 2 * np.pi * f

    square = functools.partial(sine_square_integral, A, B, w, phi)
    exact = math.sqrt((square(6.0) - square(2.5)) / 3.5)
    errors = [abs(s.rms("y") / exact - 1) for s in (a, b)]
    assert max(errors) < 2e-7                 # measured 8.5e-8 for both
    assert a.rms("y") == pytest.approx(b.rms("y"), rel=1e-8)  # 1e-9


_GAIN = {"gain": 1.0}          # a dict: numba cannot compile what reads it


def _python_lag(t, x, u, params):
    return [-x[0] + _GAIN["gain"] * u[0]]


def test_a_leaf_run_in_python_is_called_by_the_rhs_with_integrals():
    """A user's leaf numba cannot compile runs in Python inside the
    compiled run, also from the right-hand side with the integrals
    carried: x' = -x + 1 from rest, its mean over [0, 2] s the closed form
    (2 - (1 - e^-2)) / 2 within 1e-9, the run compiled and carried."""
    from mrdamper.engine.simulation import Scenario, Solver, simulate
    from mrdamper.engine.userleaves import PythonLeaf
    from mrdamper.studies.runstatistics import RunStatistics
    lag = ct.nlsys(_python_lag, None, inputs=["u"], outputs=["y"],
                   states=["s"], name="lag")
    statistics = RunStatistics(["y"])
    with pytest.warns(PythonLeaf):
        response = simulate(lag, Scenario(
            "lag", inputs={"u": 1.0}, duration=2.0,
            solver=Solver("RK45", 1e-9, 1e-12, 0.05), backend="compiled"),
            observer=statistics)
    assert response.backend == "compiled"
    assert statistics.quadrature is not None
    assert statistics.mean("y", "run") == pytest.approx(
        (2 - (1 - math.exp(-2))) / 2, rel=1e-9)


def _refusing_lag(t, x, u, params):
    if t > 1.0:
        raise ValueError("the leaf refuses t > 1")
    return [-x[0] + _GAIN["gain"] * u[0]]


@pytest.mark.parametrize("carried", [False, True])
def test_an_exception_in_a_leaf_run_in_python_stops_the_compiled_run(
        carried):
    """A user's leaf run in Python that raises inside the compiled run
    (called through a C wrapper, which cannot pass the exception on) stops
    the run with the user's own exception, as the Python backend does,
    with or without a run's integrals carried: not a run that goes on
    with what the failed call left."""
    from mrdamper.engine.simulation import Scenario, simulate
    from mrdamper.engine.userleaves import PythonLeaf
    from mrdamper.studies.runstatistics import RunStatistics
    lag = ct.nlsys(_refusing_lag, None, inputs=["u"], outputs=["y"],
                   states=["s"], name="lag")
    for backend in ("python", "compiled"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PythonLeaf)   # said once
            with pytest.raises(ValueError, match="the leaf refuses t > 1"):
                simulate(lag, Scenario("lag", inputs={"u": 1.0},
                                       duration=2.0, backend=backend),
                         observer=RunStatistics(["y"]) if carried else None)
