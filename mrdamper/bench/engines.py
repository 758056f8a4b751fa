"""The evidence behind the compiled backend's engine (``mrdamper bench
--engines`` prints it again).

Three ways of integrating compiled code were measured on the sine
force-tracking loop of Fig 3.21 (Bouc-Wen damper, Section 4.3's gains,
10 s), each with the same hand-written numba right-hand side
(:func:`mrdamper.bench.reference.closed_loop`), restarted at the same
velocity reversals, every step at most 0.5 ms, none of them locating the
switching of Eq 3.1:

- SciPy's ``solve_ivp`` (LSODA and RK45) calling the numba function: the
  integrator stays in Python, so each call still crosses into the
  interpreter;
- CyRK's ``nbsolve_ivp`` (RK45, numba-compiled), which has no events
  and no stiff method;
- :mod:`mrdamper.engine.integrator` (RK45 and Rodas4, numba-compiled, terminal
  events located on the dense output).

Measured on this 2-core machine (numba 0.68, CyRK 0.20, SciPy 1.17; the
median of 5 runs, compilation excluded, the other core busy),
rtol = atol = 1e-10:

==========================================  ==========  ===========
engine                                       seconds     RHS calls
==========================================  ==========  ===========
SciPy LSODA, numba rhs                        0.37         34,200
SciPy RK45, numba rhs                         1.39        121,000
CyRK nbsolve_ivp RK45                         0.032      (not counted)
mrdamper.engine.integrator RK45                      0.027       121,000
mrdamper.engine.integrator Rodas4                    0.055       254,000
==========================================  ==========  ===========

(:func:`engine_evidence` measures them again.) The compiled integrators
are 14-50 times faster than SciPy driving compiled code. CyRK's numba
entry points, ``nbsolve_ivp`` and the newer ``nbsolve2_ivp`` (C++
solvers, BDF, LSODA and Radau among them, behind a C callback), have no
events, so they could not locate the crossings the backend needs (Eq
3.1's Imin windows, the quarter car's laws). CyRK's ``cysolve_ivp`` and
``pysolve_ivp`` have had events since CyRK 0.16.0; measured with the
events located, the project's RK45 is still 1.16 times faster than
``cysolve_ivp``'s RK45, and the project's integrator needs no C++
compiler (a ``cysolve_ivp`` right-hand side is a Cython ``cdef``
function, built with one), so the project keeps its integrator. The
measurements, with the others, are on docs/evidence.md, section "The
compiled engine". JAX/diffrax and CasADi were not installed: both would
add a framework of their own (JAX is about 600 MB) for a right-hand side
of a few dozen operations, and diffrax's events stop a solve, leaving the
thousands of restarts of a ride to Python.
"""

import numpy as np


def engine_evidence(repeat=5, rtol=1e-10, atol=1e-10, max_step=5e-4,
                    duration=10.0):
    """Seconds and right-hand-side calls of each engine on the sine
    tracking loop (see the module docstring); CyRK's row is None where
    CyRK is not installed.

    Returns
    -------
    dict
        Engine name -> {"s": median seconds, "rhs_calls": int}.
    """
    from dataclasses import replace
    from scipy.integrate import solve_ivp

    import mrdamper.bench.reference as ref
    from mrdamper.engine import integrator
    from mrdamper.studies import scenarios
    from mrdamper.bench.suite import median_time
    from mrdamper.engine.runs import scenario_diagram
    from mrdamper.engine.simulation import discontinuities

    scenario = replace(scenarios.TRACKING_RUNS["sine"], duration=duration)
    diagram = scenario_diagram(scenario)
    p = ref.packed(ref.CLOSED_LOOP, {**diagram.params, **scenario.params})
    bounds = np.concatenate([[0.0], discontinuities(diagram, scenario).times,
                             [duration]])
    times = scenario.times()
    rhs = integrator.kernel(ref.closed_loop)
    probe = integrator.kernel(ref.no_probe)
    dx = np.empty(2)

    def python_rhs(t, x):
        ref.closed_loop(t, np.ascontiguousarray(x), p, dx)
        return dx.copy()

    def scipy(method):
        def run():
            x, calls = np.zeros(2), 0
            for a, b in zip(bounds[:-1], bounds[1:]):
                done = solve_ivp(python_rhs, (a, b), x, method=method,
                                 rtol=rtol, atol=atol, max_step=max_step,
                                 t_eval=times[(times >= a) & (times <= b)])
                x, calls = done.y[:, -1], calls + done.nfev
            return calls
        return run

    def ours(method):
        code = integrator.METHODS[method]

        def run():
            x, calls = np.zeros(2), 0
            for a, b in zip(bounds[:-1], bounds[1:]):
                inside = np.ascontiguousarray(times[(times >= a)
                                                    & (times <= b)])
                status, nfev, n, y, _, _, x = integrator.run_segment(
                    rhs, probe, p, x, a,
                    integrator.OutputSpec(inside, np.array([b])),
                    np.zeros(0), np.zeros(0), code, rtol, atol, max_step)
                calls += nfev
            return calls
        return run

    ways = {"SciPy LSODA, numba rhs": scipy("LSODA"),
            "SciPy RK45, numba rhs": scipy("RK45"),
            "mrdamper.engine.integrator RK45": ours("RK45"),
            "mrdamper.engine.integrator Rodas4": ours("Rodas4")}
    cyrk = _cyrk_run(p, bounds, times, rtol, atol, max_step)
    if cyrk is not None:
        ways["CyRK nbsolve_ivp RK45"] = cyrk
    result = {}
    for name, run in ways.items():
        run()                                       # compile, warm up
        seconds, _, calls = median_time(run, repeat)
        result[name] = {"s": seconds,
                        "rhs_calls": None if calls is None else int(calls)}
    if cyrk is None:
        result["CyRK nbsolve_ivp RK45"] = None
    return result


def _cyrk_run(p, bounds, times, rtol, atol, max_step):
    """CyRK's ``nbsolve_ivp`` on the same loop, or None without CyRK."""
    try:
        import numba
        from CyRK import nbsolve_ivp
    except ImportError:
        return None
    import mrdamper.bench.reference as ref
    closed_loop = ref.closed_loop

    @numba.njit
    def diffeq(t, x, p):
        dx = np.empty(2)
        closed_loop(t, x, p, dx)
        return dx

    def run():
        x = np.zeros(2)
        for a, b in zip(bounds[:-1], bounds[1:]):
            inside = times[(times >= a) & (times <= b)]
            solved = nbsolve_ivp(diffeq, (a, b), x, args=(p,), rtol=rtol,
                                 atol=atol, max_step=max_step, rk_method=1,
                                 t_eval=inside, warnings=False)
            x = np.ascontiguousarray(solved.y[:, -1])
        return None                  # nbsolve_ivp does not count its calls
    return run


def format_evidence(result):
    """The lines ``mrdamper bench --engines`` prints."""
    lines = ["engines (sine tracking loop, 10 s, rtol = atol = 1e-10, "
             "max_step 0.5 ms):"]
    for name, row in result.items():
        if row is None:
            lines.append(f"  {name:30s} not installed")
            continue
        calls = row["rhs_calls"]
        lines.append(f"  {name:30s} {row['s']:8.4f} s  " + (
            "rhs calls not counted" if calls is None
            else f"{calls:9d} rhs calls"))
    return "\n".join(lines)
