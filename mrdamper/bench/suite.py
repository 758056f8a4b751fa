"""``mrdamper bench``: the plain interconnect, the compiled diagram and a
hand-written flat right-hand side, timed on the same runs.

Two cases, each 10 s under x = sin(t) m:

- ``open_loop``: the Bouc-Wen model of Fig 3.11 at a constant 1 A;
- ``closed_loop``: the force-tracking loop of Fig 3.21 around the Bouc-Wen
  damper, sine desired force, Section 4.3's gains, integrated with
  :data:`mrdamper.engine.simulation.CLOSED_LOOP_SOLVER` (the open loop with the
  default solver).

Each case is integrated three ways on the Python backend with the same
solver, tolerances and restarts (:func:`mrdamper.engine.simulation.integrate`,
restarted where the diagram's blocks declare): ``plain``,
``simulate(..., fast=False)`` (python-control's interconnect); ``fast``,
``simulate(..., backend="python")`` (the diagram compiled by
:mod:`mrdamper.engine.fastpath`, all outputs evaluated); ``flat``, the equations
written out below as one function, the force evaluated at the output
times. The flat functions re-write the model's equations on purpose: they
are the reference the compiled diagram is measured against, in speed and
in value. Two more ways run on the compiled backend, ``compiled`` and its
hand-written ``reference`` (:mod:`mrdamper.bench.compiled`), which also
times the compilation once per run of the bench (cold and warm caches).

``mrdamper bench --solvers`` also prints the solver evidence quoted in
:mod:`mrdamper.engine.simulation`.

``quarter_car``: the damper in the quarter car of issue 13 with the
force-tracking inner loop (skyhook through Eq 3.1), 100 s of ISO 8608
road C at 20 m/s (ten times ``--duration``), timed once on each backend:
no flat reference, as the point is what a ride costs.

``sweep``: the throughput of ``mrdamper sweep`` (points per second) on a
small grid (:data:`SWEEP_GRID`), on local worker processes and on a Dask
LocalCluster with as many workers.
"""

import json
import os
import statistics
import sys
import time
import timeit
from dataclasses import replace
from functools import partial

import numpy as np

import mrdamper.bench.compiled as bench_compiled

from mrdamper.studies import scenarios
from mrdamper.files.staging import write_text
from mrdamper.engine.runs import diagram_for
from mrdamper.engine.simulation import (CLOSED_LOOP_SOLVER, Scenario, Solver, bind,
                                 discontinuities, integrate, simulate)
from mrdamper.constants.thesis import DURATION_S

#: What the compiled diagram has to show against the flat right-hand side,
#: and the compiled backend against its hand-written reference and the
#: Python backend (:data:`mrdamper.bench.compiled.TARGETS`).
TARGETS = {"fast_over_flat_max": 1.5, "plain_over_fast_min": 5.0,
           "help_s_max": 0.5, **bench_compiled.TARGETS}


# -- hand-written flat right-hand sides (the reference) ----------------------

def flat_open_loop(p, current):
    """The Bouc-Wen model of Fig 3.11 as one function (Eqs 2.1-2.4).

    State (u, z); x = X sin(omega t). Returns ``rhs(t, s)`` and
    ``force(t, u, z)`` (vectorised over arrays).
    """
    eta, gamma, beta, A, n = p["eta"], p["gamma"], p["beta"], p["A"], p["n"]
    X, w = p["X"], p["omega"]

    def rhs(t, s):
        u, z = s
        xdot = X * w * np.cos(w * t)
        az = abs(z)
        return np.array([-eta * (u - current),                      # (2.4)
                         -gamma * abs(xdot) * z * az ** (n - 1)     # (2.2)
                         - beta * xdot * az ** n + A * xdot])

    def force(t, u, z):                                     # (2.1), (2.3)
        return ((p["alpha_a"] + p["alpha_b"] * u) * z
                + (p["c0a"] + p["c0b"] * u) * X * w * np.cos(w * t)
                + (p["k0a"] + p["k0b"] * u) * (X * np.sin(w * t) - p["x0"]))

    return rhs, force


def flat_closed_loop(p):
    """The sine force-tracking loop of Fig 3.21 around the Bouc-Wen damper
    as one function (Eqs 2.1-2.4 and 3.1).

    State (u, z). Returns ``rhs(t, s)`` and ``force(t, u, z)``.
    """
    eta, gamma, beta, A, n = p["eta"], p["gamma"], p["beta"], p["A"], p["n"]
    X, w = p["X"], p["omega"]
    alpha_a, alpha_b, c0a, c0b = p["alpha_a"], p["alpha_b"], p["c0a"], p["c0b"]
    k0a, k0b, x0 = p["k0a"], p["k0b"], p["x0"]
    B, G, i_min, i_max = p["gain_b"], p["gain_g"], p["i_min"], p["i_max"]
    amplitude, period, phase = p["Fc_amplitude"], p["Fc_period"], p["Fc_phase"]

    def rhs(t, s):
        u, z = s
        x, xdot = X * np.sin(w * t), X * w * np.cos(w * t)
        F = ((alpha_a + alpha_b * u) * z + (c0a + c0b * u) * xdot
             + (k0a + k0b * u) * (x - x0))                            # (2.1)
        Fc = amplitude * np.sin(2 * np.pi * t / period + phase)       # Fig 3.20
        i = min(max(B * (Fc - G * F) * np.sign(F), i_min), i_max)     # (3.1)
        az = abs(z)
        return np.array([-eta * (u - i),                              # (2.4)
                         -gamma * abs(xdot) * z * az ** (n - 1)       # (2.2)
                         - beta * xdot * az ** n + A * xdot])

    def force(t, u, z):
        x, xdot = X * np.sin(w * t), X * w * np.cos(w * t)
        return ((alpha_a + alpha_b * u) * z + (c0a + c0b * u) * xdot
                + (k0a + k0b * u) * (x - x0))

    return rhs, force


def integrate_flat(rhs, diagram, scenario, nstates):
    """Integrate ``rhs`` from rest exactly as :func:`simulate` integrates
    ``diagram`` (the same restarts, solver, tolerances and reported times;
    nothing located).

    Returns
    -------
    times, states, rhs_calls
    """
    breakpoints = discontinuities(diagram, scenario).times
    return integrate(rhs, np.zeros(nstates), scenario, breakpoints)


# -- the cases ----------------------------------------------------------------

def cases(duration=DURATION_S):
    """The benchmark's runs: name -> (description, diagram builder,
    scenario, flat builder, compiled reference builder); the builders take
    the run's parameters, the last also the scenario
    (:func:`mrdamper.bench.compiled.reference`)."""
    open_loop = Scenario("bench/open_loop", model="bw", inputs={"i": 1.0},
                         duration=duration)
    # The flat right-hand side has no zero-crossing location, so all three
    # integrate the loop alike: fine steps, no located switching.
    closed_loop = replace(scenarios.TRACKING_RUNS["sine"],
                          name="bench/closed_loop", duration=duration,
                          solver=CLOSED_LOOP_SOLVER, locate_crossings=False)
    return {
        "open_loop": (
            f"open-loop Bouc-Wen (Fig 3.11), {duration:g} s, 1 A, x = sin(t) m",
            lambda: diagram_for("bw"), open_loop,
            lambda p: flat_open_loop(p, open_loop.inputs["i"]),
            partial(bench_compiled.reference, "open_loop")),
        "closed_loop": (
            f"closed-loop force tracking (Fig 3.21), Bouc-Wen, sine, "
            f"{duration:g} s", lambda: diagram_for("bw", "sine"), closed_loop,
            flat_closed_loop, partial(bench_compiled.reference, "closed_loop")),
    }


def median_time(function, repeat):
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), times, result


def bench_case(description, build, scenario, flat, reference=None,
               repeat=5):
    """Time one case three ways, and two more on the compiled backend with
    a ``reference`` builder; see the module docstring.

    Returns
    -------
    dict
        Median seconds per way, every run's seconds, the ratios fast/flat
        and plain/fast, the largest force difference between each pair of
        ways (N), and whether the targets are met; with ``reference``
        also :func:`mrdamper.bench.compiled.compiled_summary`'s entries
        (merged into ``ratios`` and ``max_abs_force_difference_N``).
    """
    diagram = build()
    params = {**diagram.params, **scenario.params}
    rhs, force = flat(params)

    def run_flat():
        t, s, _ = integrate_flat(rhs, diagram, scenario, 2)
        return force(t, s[0], s[1])

    ways = {
        "plain": lambda: simulate(diagram, scenario, fast=False).outputs["F"],
        "fast": lambda: simulate(diagram, scenario,
                                 backend="python").outputs["F"],
        "flat": run_flat,
    }
    if reference is not None:
        compiled, counters = bench_compiled.compiled_ways(
            diagram, scenario, force, reference(params, scenario))
        ways.update(compiled)
    medians, runs, forces = {}, {}, {}
    for way, function in ways.items():
        medians[way], runs[way], forces[way] = median_time(function, repeat)
    costs = rhs_costs(diagram, scenario, rhs,
                      simulate(diagram, scenario, backend="python"))
    ratios = {"fast_over_flat": medians["fast"] / medians["flat"],
              "plain_over_fast": medians["plain"] / medians["fast"]}
    diff = {f"{a}_{b}": float(np.max(np.abs(forces[a] - forces[b])))
            for a, b in (("plain", "fast"), ("fast", "flat"),
                         ("plain", "flat"))}
    met = {"fast_over_flat": ratios["fast_over_flat"]
           <= TARGETS["fast_over_flat_max"],
           "plain_over_fast": ratios["plain_over_fast"]
           >= TARGETS["plain_over_fast_min"]}
    result = {
        "description": description, "scenario": scenario.name,
        "solver": scenario.solver.as_dict(), "repeat": repeat,
        "samples": int(len(forces["fast"])),
        "median_s": medians, "runs_s": runs, "ratios": ratios,
        "max_abs_force_difference_N": diff, "rhs_call": costs}
    if reference is not None:
        summary = bench_compiled.compiled_summary(medians, forces, counters)
        ratios.update(summary.pop("ratios"))
        diff.update(summary.pop("max_abs_force_difference_N"))
        result.update(summary)
        result["compiled_solver"] = bench_compiled.solver_settings(
            scenario.solver)
        met["compiled_over_reference"] = (
            ratios["compiled_over_reference"]
            <= TARGETS["compiled_over_reference_max"])
    result["targets_met"] = met
    result["meets_targets"] = all(met.values())
    return result


def _per_call_us(function, number=2000, repeat=5):
    return min(timeit.repeat(function, number=number, repeat=repeat)) \
        / number * 1e6


def rhs_costs(diagram, scenario, flat_rhs, response):
    """Microseconds per right-hand-side call, at the state a third of the way
    through ``response``: the flat function, the compiled diagram, and the
    part of the latter spent inside the blocks' own functions (the rest is
    the compiled diagram's wiring)."""
    k = len(response.time) // 3
    t, x = float(response.time[k]), response.states[:, k].copy()
    bound = bind(diagram, scenario)
    blocks = {f"{path} ({kind})": _per_call_us(call)
              for path, kind, call in bound.rhs_calls(t, x)}
    return {"t_s": t, "flat_us": _per_call_us(lambda: flat_rhs(t, x)),
            "fast_us": _per_call_us(lambda: bound.rhs(t, x)),
            "blocks_us": sum(blocks.values()), "per_block_us": blocks}


def format_case(name, result):
    """The lines ``mrdamper bench`` prints for one case."""
    s = result["solver"]
    m, r, d = result["median_s"], result["ratios"], result[
        "max_abs_force_difference_N"]
    c = result["rhs_call"]
    return "\n".join([
        f"{name}: {result['description']}",
        f"  {s['method']} rtol = {s['rtol']:g}, atol = {s['atol']:g}, "
        f"max_step = {s['max_step']:g} s; median of {result['repeat']} runs",
        f"  plain interconnect {m['plain']:8.3f} s",
        f"  fast path          {m['fast']:8.3f} s",
        f"  flat rhs           {m['flat']:8.3f} s",
        f"  fast/flat  {r['fast_over_flat']:6.2f}  (target <= "
        f"{TARGETS['fast_over_flat_max']:g})",
        f"  plain/fast {r['plain_over_fast']:6.1f}  (target >= "
        f"{TARGETS['plain_over_fast_min']:g})",
        f"  max |F difference|: plain-fast {d['plain_fast']:.2e} N, "
        f"fast-flat {d['fast_flat']:.2e} N, plain-flat {d['plain_flat']:.2e} N",
        f"  per rhs call: flat {c['flat_us']:.1f} us; fast {c['fast_us']:.1f}"
        f" us = blocks' own functions {c['blocks_us']:.1f} us + wiring "
        f"{c['fast_us'] - c['blocks_us']:.1f} us",
    ] + ([bench_compiled.format_compiled(result)] if "compiled" in m
         else []))


# -- solver evidence ------------------------------------------------------------

#: The solvers compared in :func:`solver_evidence`, for every class.
CANDIDATES = (
    Solver("RK45", 1e-8, 1e-8, 0.01),
    Solver("DOP853", 1e-10, 1e-10, np.inf),
    Solver("Radau", 1e-8, 1e-8, np.inf),
    Solver("BDF", 1e-8, 1e-8, np.inf),
    Solver("LSODA", 1e-8, 1e-8, 0.01),
    Solver("LSODA", 1e-10, 1e-10, 0.01),
    Solver("LSODA", 1e-10, 1e-10, np.inf),
)

#: Tighter step bounds, compared for the closed loop only.
CLOSED_LOOP_CANDIDATES = (
    Solver("LSODA", 1e-10, 1e-10, 2e-3),
    Solver("LSODA", 1e-10, 1e-10, 1e-3),
    Solver("LSODA", 1e-10, 1e-10, 5e-4),
)


def scenario_classes():
    """Scenario class -> (runs, reference solver, candidate solvers).

    ``open_loop``: Table 4.1's six runs and the modified model's run of
    Figs 4.1-4.3, against DOP853 at rtol = atol = 1e-13 (nothing switches
    there, and the restarts keep every step off a reversal).
    ``closed_loop``: every force-tracking run (Section 4.3's three, the same
    with B and G swapped, the 42 appendix trials), against LSODA at
    rtol = atol = 1e-10 with steps of at most 0.1 ms: Eq 3.1 switches the
    current to Imin for windows as short as 0.55 ms after each zero crossing
    of the force, and a solver that takes no step inside such a window
    never sees it, so the reference must step more finely than any window.
    """
    return {
        "open_loop": (list(scenarios.TABLE_4_1.values())
                      + [scenarios.BW_VS_MBW["mbw"]],
                      Solver("DOP853", 1e-13, 1e-13, np.inf), CANDIDATES),
        "closed_loop": (list(scenarios.TRACKING_RUNS.values())
                        + list(scenarios.SWAPPED_GAIN_RUNS.values())
                        + [s for runs in scenarios.TRIALS.values()
                           for s in runs],
                        Solver("LSODA", 1e-10, 1e-10, 1e-4),
                        CANDIDATES + CLOSED_LOOP_CANDIDATES),
    }


def _compiled_run(scenario):
    """Force trace and right-hand-side calls of one run on its compiled
    diagram."""
    diagram = diagram_for(scenario.model, scenario.waveform)
    bound = bind(diagram, scenario)
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        t, s, calls = integrate_flat(bound.rhs, diagram, scenario,
                                     diagram.nstates)
        y = bound.outputs(t, s)
    return y[diagram.output_labels.index("F")], calls


def solver_evidence(classes=None, stream=None):
    """For each scenario class, each candidate solver's largest force error
    anywhere on any of the class's traces against the class's reference,
    its right-hand-side calls per run and its time on the compiled
    diagram (see :func:`scenario_classes`; a few minutes in all)."""
    result = {}
    for name, (runs, reference, candidates) in (
            classes or scenario_classes()).items():
        references = {s.name: _compiled_run(replace(s, solver=reference))[0]
                      for s in runs}
        rows = []
        for solver in candidates:
            errors, calls, start = {}, 0, time.perf_counter()
            for s in runs:
                try:
                    force, n = _compiled_run(replace(s, solver=solver))
                    errors[s.name] = float(np.max(np.abs(
                        force - references[s.name])))
                    calls += n
                except (RuntimeError, FloatingPointError) as err:
                    errors[s.name] = f"failed: {err}"
            numeric = [e for e in errors.values() if isinstance(e, float)]
            worst = max(errors, key=lambda k: errors[k] if isinstance(
                errors[k], float) else np.inf)
            row = {"solver": solver.as_dict(),
                   "max_trace_error_N": max(numeric) if len(numeric) == len(
                       errors) else None,
                   "worst_run": worst,
                   "trace_error_N": errors,
                   "rhs_calls_per_run": calls / len(runs),
                   "seconds": time.perf_counter() - start}
            rows.append(row)
            if stream:
                print(_format_row(name, row), file=stream, flush=True)
        result[name] = {"runs": [s.name for s in runs],
                        "reference": reference.as_dict(), "rows": rows}
    return result


def _format_row(name, row):
    s = row["solver"]
    error = row["max_trace_error_N"]
    return (f"{name:12s} {s['method']:7s} rtol = atol = {s['rtol']:<6g} "
            f"max_step {s['max_step']:<5g} trace error "
            f"{'failed' if error is None else f'{error:.1e} N':>10s}  "
            f"RHS calls/run {row['rhs_calls_per_run']:8.0f}  "
            f"{row['seconds']:6.2f} s  worst: {row['worst_run']}")


# -- command line ------------------------------------------------------------

def help_seconds(repeat=5):
    """Median wall-clock time of ``mrdamper --help`` in a new process (the
    command line imports the numerical libraries only when a command
    runs)."""
    import subprocess
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "mrdamper.cli", "--help"],
                       check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


#: The quarter car's run is this many times the cases' duration (100 s of
#: road at the default 10 s).
QUARTER_CAR_SCALE = 10.0


def quarter_car_case(duration, controller="skyhook", compiled=True):
    """The damper in the quarter car with the force-tracking inner loop
    (:mod:`mrdamper.studies.suspension`: skyhook's desired force through Eq 3.1),
    on ISO 8608 road C at 20 m/s for ``duration`` s, the default solver
    with every stroke reversal and switching located: wall time, its ratio
    to the simulated time, the located crossings and the cost of one
    right-hand-side call, on the Python backend; with ``compiled``, the
    same on the compiled backend under ``"compiled"``
    (:func:`mrdamper.bench.compiled.quarter_car_compiled`)."""
    from mrdamper.engine import simulation
    from mrdamper.studies.roads import Road
    from mrdamper.studies.suspension import Ride, run_ride
    ride = Ride(Road(kind="random", road_class="C", duration=duration),
                controller=controller, backend="python")
    counts = {"crossings": 0}
    original = simulation.ZeroCrossings.fired

    def fired(self, segment):
        counts["crossings"] += 1
        return original(self, segment)

    diagram = ride.diagram()
    compiled = simulation.flatten(diagram)
    rhs = compiled.bind(ride.scenario().params).rhs
    simulation.ZeroCrossings.fired = fired
    try:
        start = time.perf_counter()
        response = run_ride(ride, diagram=diagram)
        seconds = time.perf_counter() - start
    finally:
        simulation.ZeroCrossings.fired = original
    state = np.full(diagram.nstates, 1e-3)
    per_call = _per_call_us(lambda: rhs(0.1, state))
    result = {"description": f"quarter car, {controller} through the Eq "
                             f"3.1 loop, road C at 20 m/s",
              "simulated_s": duration, "wall_s": seconds,
              "wall_over_simulated": seconds / duration,
              "samples": len(response.time),
              "located_crossings": counts["crossings"],
              "rhs_us_per_call": per_call,
              "solver": ride.solver.as_dict()}
    if compiled:
        result["compiled"] = bench_compiled.quarter_car_compiled(ride,
                                                                 diagram)
        result["python_over_compiled"] = (seconds
                                          / result["compiled"]["wall_s"])
    return result


#: The sweep timed by the bench (``mrdamper sweep`` on this grid): 2
#: currents x 3 frequencies x 2 amplitudes, 3 periods a point.
SWEEP_GRID = {"currents": (0.0, 5.0), "frequencies": (0.5, 1.0, 2.0),
              "amplitudes": (0.01, 0.02), "cycles": 3}


def sweep_case(grid=SWEEP_GRID):
    """Sweep throughput (points per second) on local worker processes and
    on a Dask LocalCluster of as many single-threaded worker processes,
    the same grid from scratch each time (the cluster's start-up not
    counted), and whether the two gave the same table."""
    import tempfile
    from mrdamper.pipelines.characterisation import csv_text, grid as grid_of, run_sweep
    from mrdamper.studies.executors import executor_for
    from mrdamper.studies.sweep import default_workers
    points = grid_of("bw", grid["currents"], grid["frequencies"],
                     grid["amplitudes"], grid["cycles"])
    workers = default_workers()
    result = {"points": len(points), "workers": workers, "grid": grid}
    tables = {}
    quiet = open(os.devnull, "w")

    def timed(executor, name):
        with tempfile.TemporaryDirectory() as folder:
            start = time.perf_counter()
            rows = run_sweep(points, folder, executor, quiet)
            seconds = time.perf_counter() - start
        tables[name] = csv_text([row for row, _ in rows])
        result[name] = {"s": seconds, "points_per_s": len(points) / seconds}

    with executor_for(None, workers) as pool:
        timed(pool, "local")
    try:
        from distributed import LocalCluster
    except ImportError:
        result["dask"] = None
    else:
        with LocalCluster(n_workers=workers, threads_per_worker=1,
                          processes=True, dashboard_address=None) as cluster:
            with executor_for(cluster.scheduler_address) as executor:
                timed(executor, "dask")
        result["same_table"] = tables["dask"] == tables["local"]
    quiet.close()
    return result


def format_sweep(result):
    line = (f"sweep: {result['points']} points on {result['workers']} "
            f"local processes: {result['local']['points_per_s']:.2f} points/s")
    if result.get("dask"):
        line += (f"; on a Dask LocalCluster of {result['workers']} workers: "
                 f"{result['dask']['points_per_s']:.2f} points/s (dask/local "
                 f"{result['dask']['points_per_s'] / result['local']['points_per_s']:.2f}), "
                 f"same table: {result['same_table']}")
    else:
        line += "; Dask not installed (pip install 'mrdamper[dask]')"
    return line


def format_quarter_car(result):
    line = (f"quarter_car: {result['description']}, "
            f"{result['simulated_s']:g} s simulated in "
            f"{result['wall_s']:.1f} s ({result['wall_over_simulated']:.2f} "
            f"s per simulated second), {result['located_crossings']} located "
            f"crossings, {result['rhs_us_per_call']:.0f} us per "
            f"right-hand-side call")
    if "compiled" in result:
        line += "\n" + bench_compiled.format_quarter_car_compiled(
            result, result["compiled"])
    return line


def run_bench(repeat=5, duration=DURATION_S, json_path=None, solvers=False,
              stream=sys.stdout, compile_cost=True, reproduce=False,
              ride_duration=None):
    """Run every case (and the solver evidence if asked), print the
    results and write them as JSON to ``json_path`` if given; with
    ``compile_cost``, time the compilation on cold and warm caches
    (:func:`mrdamper.bench.compiled.compile_cost`). With ``reproduce``,
    only ``mrdamper reproduce`` on both backends instead
    (:func:`mrdamper.bench.compiled.reproduce_case`, its random road
    ``ride_duration`` s long, reproduce's default if None)."""
    results = {"targets": TARGETS}
    if reproduce:
        results["reproduce"] = bench_compiled.reproduce_case(ride_duration,
                                                             stream)
        print(bench_compiled.format_reproduce(results["reproduce"]),
              file=stream, flush=True)
        return _written(results, json_path, stream)
    results["cases"] = {}
    for name, case in cases(duration).items():
        result = bench_case(*case, repeat=repeat)
        results["cases"][name] = result
        print(format_case(name, result), file=stream, flush=True)
    if compile_cost:
        results["compile_cost"] = bench_compiled.compile_cost()
        print(bench_compiled.format_compile_cost(results["compile_cost"]),
              file=stream, flush=True)
    results["quarter_car"] = quarter_car_case(QUARTER_CAR_SCALE * duration)
    print(format_quarter_car(results["quarter_car"]), file=stream,
          flush=True)
    results["sweep"] = sweep_case()
    print(format_sweep(results["sweep"]), file=stream, flush=True)
    seconds = help_seconds(repeat)
    results["help_s"] = seconds
    print(f"mrdamper --help: {seconds:.3f} s (target "
          f"<= {TARGETS['help_s_max']:g} s: "
          f"{'met' if seconds <= TARGETS['help_s_max'] else 'missed'})",
          file=stream, flush=True)
    if solvers:
        results["solver_evidence"] = solver_evidence(stream=stream)
    return _written(results, json_path, stream)


def _written(results, json_path, stream):
    if json_path:
        write_text(json_path, json.dumps(results, indent=2) + "\n")
        print(f"wrote {json_path}", file=stream)
    return results
