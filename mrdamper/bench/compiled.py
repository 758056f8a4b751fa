"""``mrdamper bench`` on the compiled backend: the generated diagram
against a hand-written compiled reference, the compilation's cost, the
quarter car and ``reproduce`` on both backends.

Ways added to each case of :mod:`mrdamper.bench.suite` (see
:func:`compiled_ways`):

- ``compiled``: ``simulate(..., backend="compiled")``, all outputs
  evaluated, as ``fast`` evaluates them;
- ``reference``: the case's equations written by hand as numba functions
  (:mod:`mrdamper.bench.reference`), integrated by the same compiled
  integrator with the same settings
  (:func:`mrdamper.engine.backends.native_solver`) and the same restarts
  (:func:`mrdamper.engine.backends.native_pieces` between the times
  :func:`mrdamper.engine.simulation.discontinuities` gives, nothing located:
  :func:`mrdamper.bench.reference.integrate_reference`), the force
  evaluated in numpy at the output times as the flat Python reference
  does.

Each is run once untimed (loading its machine code), then timed, its
solves counted and timed by :class:`SolveCounter`. The cost per
right-hand-side call is given twice: a whole run's median time over its
calls, and the time inside the integrator over them (the rest, per run,
is the Python around it: ``simulate`` binding the diagram, gathering its
restarts and evaluating its outputs).

:func:`compile_cost`: the first compiled run of each case in a new process
with an empty ``$MRDAMPER_CACHE`` and ``NUMBA_CACHE_DIR`` (cold: the
integrator and the generated diagrams compiled), then in a second process
with the same folders (warm: all loaded from the cache).

:func:`reproduce_case` (``mrdamper bench --reproduce``): ``mrdamper
reproduce`` in a new process on each backend, the compiled one cold
(empty caches) and then warm (the same caches); ``results.json`` compared
at the precision the report prints (:func:`differing_numbers`), every
trace of ``traces.rrd`` in N compared sample by sample
(:func:`trace_differences`).

Measured (2 cores, numba 0.68, SciPy 1.17, shared with other work, so
+-20 %): ``mrdamper bench`` (10 s runs, median of 5): open loop compiled
0.006 s, reference 0.005 s, compiled/reference 1.22, python/compiled 6.6;
closed loop 0.031 s and 0.026 s, 1.20, python/compiled 17; the same rhs
calls (28736, 124724), per call inside the integrator 0.99 and 1.15 times
the reference's; outside it 2.5 and 5.8 ms per run (the reference's 1.4
and 3.9 ms): ``simulate`` building the Python fast path, regenerating the
native module's source and evaluating every output on every call. Forces
equal to the reference's bit for bit, within 1.2e-7 N of the Python
backend's. Quarter car, 100 s: 78.5 s Python, 2.9 s compiled (27 times),
9988 and 7181 located crossings (10006 compiled before the integrator
took an event's far side: a crossing coinciding with the located one is
then stepped over, and the next one of the same signal too, watched the
wrong way). Compilation, cold: the integrator 14.6 s, each case's diagram
1.3-1.6 s; warm: 0.5 s in all. ``--reproduce`` at the default 100 s of
road: Python 625 s, compiled 57 s warm (11.0 times), 108 s cold (5.8);
results.json differs in 84 of about 3200 numbers at 6 significant
figures: the convergence check's two (each backend's own tightening),
31 of the identification (fits to noisy runs, parameters within 7e-6
relative), 51 of the quarter car (mostly the sweep's transmissibility at
high frequency, and the skyhook on-off bump); the traces of every thesis
run agree within 3.6e-7 N, the quarter car's within 2e-3 N but for
skyhook on-off (the sweep 0.27 N; the bump 214 N near 4 s, where neither
backend's default is converged: LSODA at 1e-13, RK45 at 1e-14 and Rodas4
at 1e-10 agree within 7 N, and are 190 N from the Python backend's LSODA
at 1e-10 and 162 N from the compiled backend's RK45 at 1e-12).
"""

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


#: What the compiled backend has to show.
TARGETS = {"compiled_over_reference_max": 2.0,
           "reproduce_python_over_compiled_min": 5.0,
           "reproduce_trace_max_N": 1e-6}


# -- counting the compiled integrator's work -----------------------------------

class SolveCounter:
    """While active, counts the compiled integrator's solves, their
    right-hand-side calls, the events that stopped them (the located
    crossings) and the seconds spent inside them, by wrapping
    :func:`mrdamper.engine.integrator.run_segment`, which
    :func:`mrdamper.engine.backends.native_pieces` looks up at every call. The
    counts add up over every ``with`` block; ``entries`` counts those."""

    def __init__(self):
        self.entries = self.solves = self.rhs_calls = self.events = 0
        self.solve_s = 0.0

    def __enter__(self):
        from mrdamper.engine import integrator
        self._module, self._solve = integrator, integrator.run_segment
        self.entries += 1

        def counted(*args):
            start = time.perf_counter()
            result = self._solve(*args)
            self.solve_s += time.perf_counter() - start
            self.solves += 1
            self.rhs_calls += int(result[1])
            self.events += int(result[0] == 1)
            return result

        integrator.run_segment = counted
        return self

    def __exit__(self, *exc):
        self._module.run_segment = self._solve
        return False


# -- the cases' compiled ways -----------------------------------------------------

def reference(case, params, scenario):
    """:func:`mrdamper.bench.reference.reference` (imported when called:
    numba compiles that module's functions as it is imported)."""
    import mrdamper.bench.reference as bench_reference
    return bench_reference.reference(case, params, scenario)


def compiled_ways(diagram, scenario, force, reference_rhs):
    """The ``compiled`` and ``reference`` ways of a case (see the module
    docstring), each run once here, and the :class:`SolveCounter` that
    counts their later runs.

    Parameters
    ----------
    force : callable
        ``force(t, u, z)`` of the flat Python reference.
    reference_rhs : (dispatcher, ndarray)
        :func:`mrdamper.bench.reference.reference`'s ``(rhs, p)``.

    Returns
    -------
    ways : dict
        Way -> function returning the force at the output times.
    counters : dict
        Way -> :class:`SolveCounter` of its runs.
    """
    from mrdamper.bench.reference import integrate_reference
    from mrdamper.engine.simulation import simulate
    rhs, p = reference_rhs

    def run_compiled():
        return simulate(diagram, scenario, backend="compiled").outputs["F"]

    def run_reference():
        t, s, _ = integrate_reference(rhs, p, diagram, scenario, 2)
        return force(t, s[0], s[1])

    ways = {"compiled": run_compiled, "reference": run_reference}
    counters = {way: SolveCounter() for way in ways}

    def counted(way):
        def run():
            with counters[way]:
                return ways[way]()
        return run

    for function in ways.values():
        function()
    return {way: counted(way) for way in ways}, counters


def solver_settings(solver):
    """The compiled integrator's method and settings for a scenario's
    solver (:func:`mrdamper.engine.backends.native_solver`), as a dict."""
    from mrdamper.engine import integrator
    from mrdamper.engine.backends import native_solver
    code, rtol, atol, max_step = native_solver(solver)
    names = {number: name for name, number in integrator.METHODS.items()}
    return {"method": names[code], "rtol": rtol, "atol": atol,
            "max_step": max_step}


def compiled_summary(medians, forces, counters):
    """The compiled ways' ratios, force differences, right-hand-side calls
    per run and cost per call, from the medians and forces of every way
    and the compiled ways' :class:`SolveCounter` s: a whole run's median
    time over its calls, and the time inside the integrator over them."""
    ways = ("compiled", "reference")
    rhs_calls = {w: counters[w].rhs_calls // counters[w].entries
                 for w in ways}
    per_call = {w: medians[w] / rhs_calls[w] * 1e6 for w in ways}
    solving = {w: counters[w].solve_s / counters[w].rhs_calls * 1e6
               for w in ways}
    return {
        "ratios": {
            "compiled_over_reference": medians["compiled"]
            / medians["reference"],
            "python_over_compiled": medians["fast"] / medians["compiled"]},
        "max_abs_force_difference_N": {
            f"{a}_{b}": float(np.max(np.abs(forces[a] - forces[b])))
            for a, b in (("compiled", "fast"), ("compiled", "reference"))},
        "rhs_calls": dict(rhs_calls),
        "per_rhs_call_us": {**per_call, "compiled_over_reference":
                            per_call["compiled"] / per_call["reference"]},
        "in_integrator_per_rhs_call_us": {
            **solving, "compiled_over_reference":
            solving["compiled"] / solving["reference"]},
        "outside_integrator_s": {
            w: medians[w] - counters[w].solve_s / counters[w].entries
            for w in ways},
    }


def format_compiled(result):
    """The lines ``mrdamper bench`` prints for a case's compiled ways."""
    m, r = result["median_s"], result["ratios"]
    d, c = result["max_abs_force_difference_N"], result["per_rhs_call_us"]
    n, s = result["rhs_calls"], result["compiled_solver"]
    i, o = (result["in_integrator_per_rhs_call_us"],
            result["outside_integrator_s"])
    return "\n".join([
        f"  compiled: {s['method']} rtol = {s['rtol']:g}, atol = "
        f"{s['atol']:g}, max_step = {s['max_step']:g} s",
        f"  compiled backend   {m['compiled']:8.3f} s",
        f"  compiled reference {m['reference']:8.3f} s",
        f"  compiled/reference {r['compiled_over_reference']:6.2f}  (target "
        f"<= {TARGETS['compiled_over_reference_max']:g})",
        f"  python/compiled    {r['python_over_compiled']:6.1f}  (fast path "
        f"over compiled backend)",
        f"  max |F difference|: compiled-fast {d['compiled_fast']:.2e} N, "
        f"compiled-reference {d['compiled_reference']:.2e} N",
        f"  per rhs call (run time / calls): compiled {c['compiled']:.3f} us "
        f"({n['compiled']} calls), reference {c['reference']:.3f} us "
        f"({n['reference']} calls), compiled/reference "
        f"{c['compiled_over_reference']:.2f}",
        f"  per rhs call inside the integrator: compiled {i['compiled']:.3f} "
        f"us, reference {i['reference']:.3f} us, compiled/reference "
        f"{i['compiled_over_reference']:.2f}; outside it per run: compiled "
        f"{o['compiled'] * 1e3:.2f} ms, reference {o['reference'] * 1e3:.2f}"
        f" ms",
    ])


# -- compilation cost ---------------------------------------------------------

def first_runs(cases, started):
    """In a new process: seconds to import the compiled integrator, then,
    for each of :func:`mrdamper.bench.suite.cases`' ``cases``, of its first and
    second compiled run; printed as JSON by :func:`compile_cost`'s child.
    ``started``: the process's ``time.perf_counter()`` before its first
    import."""
    from mrdamper.engine.simulation import simulate
    result = {"imports_s": time.perf_counter() - started}
    start = time.perf_counter()
    from mrdamper.engine import integrator
    result["integrator_s"] = time.perf_counter() - start
    result["integrator_cache_hits"] = sum(
        integrator.solve_segment.stats.cache_hits.values())
    for name, (_, build, scenario, *_) in cases.items():
        diagram = build()
        times = []
        for _ in range(2):
            start = time.perf_counter()
            simulate(diagram, scenario, backend="compiled")
            times.append(time.perf_counter() - start)
        result[name] = {"first_s": times[0], "second_s": times[1]}
    return result


_CHILD = ("import time; started = time.perf_counter()\n"
          "import json, sys\n"
          "from mrdamper.bench.suite import cases\n"
          "from mrdamper.bench.compiled import first_runs\n"
          "print(json.dumps(first_runs(cases(float(sys.argv[1])), "
          "started)))\n")


def _child(environment, duration):
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", _CHILD, repr(duration)],
                          env=environment, capture_output=True, text=True,
                          check=True)
    result = json.loads(done.stdout.strip().splitlines()[-1])
    result["process_s"] = time.perf_counter() - start
    return result


def compile_cost(duration=1.0):
    """:func:`first_runs` in a process with empty caches (cold), then in
    another with the same caches (warm).

    Returns
    -------
    dict
        ``cold`` and ``warm``, each :func:`first_runs`' result and the
        process's wall time ``process_s``.
    """
    from mrdamper.engine.codegen import CACHE_VARIABLE
    with tempfile.TemporaryDirectory() as cache, \
            tempfile.TemporaryDirectory() as numba_cache:
        environment = {**os.environ, CACHE_VARIABLE: cache,
                       "NUMBA_CACHE_DIR": numba_cache}
        return {"cold": _child(environment, duration),
                "warm": _child(environment, duration)}


def _compiling_s(run):
    """Seconds of a :func:`first_runs` result spent loading or compiling:
    the integrator's import and each first run beyond its second."""
    return run["integrator_s"] + sum(
        case["first_s"] - case["second_s"] for case in run.values()
        if isinstance(case, dict))


def format_compile_cost(result):
    lines = []
    for kind in ("cold", "warm"):
        run = result[kind]
        cases = ", ".join(f"{name} first {case['first_s']:.2f} s (then "
                          f"{case['second_s']:.3f} s)" for name, case
                          in run.items() if isinstance(case, dict))
        lines.append(
            f"  {kind}: compiled integrator {run['integrator_s']:.2f} s "
            f"({run['integrator_cache_hits']} cache hits); {cases}; "
            f"compiling or loading {_compiling_s(run):.1f} s, the process "
            f"{run['process_s']:.1f} s")
    return "\n".join(["compile cost (new processes, empty "
                      "$MRDAMPER_CACHE and NUMBA_CACHE_DIR, then the same "
                      "again):"] + lines)


# -- the quarter car -------------------------------------------------------------

def quarter_car_compiled(ride, diagram):
    """:func:`mrdamper.bench.suite.quarter_car_case` on the compiled backend:
    a first run (generating or loading the diagram's code), then the timed
    run, its located crossings and right-hand-side calls counted by
    :class:`SolveCounter`."""
    from mrdamper.studies.suspension import run_ride
    ride = ride.with_(backend="compiled")
    start = time.perf_counter()
    run_ride(ride, diagram=diagram)
    first = time.perf_counter() - start
    with SolveCounter() as counter:
        start = time.perf_counter()
        response = run_ride(ride, diagram=diagram)
        seconds = time.perf_counter() - start
    return {"wall_s": seconds, "first_run_s": first,
            "samples": len(response.time),
            "located_crossings": counter.events,
            "rhs_calls": counter.rhs_calls,
            "wall_us_per_rhs_call": seconds / counter.rhs_calls * 1e6}


def format_quarter_car_compiled(python, compiled):
    return (f"quarter_car compiled: {compiled['wall_s']:.2f} s (first run "
            f"{compiled['first_run_s']:.2f} s), {compiled['located_crossings']}"
            f" located crossings, {compiled['rhs_calls']} rhs calls, "
            f"{compiled['wall_us_per_rhs_call']:.2f} us of run time per call;"
            f" python/compiled {python['wall_s'] / compiled['wall_s']:.1f}")


# -- reproduce on both backends -----------------------------------------------------

def flat_numbers(value, path=""):
    """``{path: leaf}`` of a JSON value, paths as ``/a/b[2]``."""
    if isinstance(value, dict):
        return {k: v for key, item in value.items()
                for k, v in flat_numbers(item, f"{path}/{key}").items()}
    if isinstance(value, list):
        return {k: v for index, item in enumerate(value)
                for k, v in flat_numbers(item, f"{path}[{index}]").items()}
    return {path: value}


def printed(value):
    """``value`` as the report prints it (its ``num`` filter: integers
    plain, other numbers to 6 significant figures); other values as they
    are."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        from mrdamper.reports.report import environment
        return environment().filters["num"](value)
    return value


#: The entries of ``results.json`` that name the backend (which differ
#: between the backends by design).
BACKEND_ENTRIES = ("/solver/backend", "/solver/compiled_integrator")


def differing_numbers(ours, theirs, ignore=BACKEND_ENTRIES):
    """The paths of two ``results.json`` values whose leaves differ as the
    report prints them (:func:`printed`), or that only one holds, but for
    those in ``ignore``."""
    a, b = flat_numbers(ours), flat_numbers(theirs)
    return sorted(path for path in a.keys() | b.keys()
                  if path not in ignore and (
                      path not in a or path not in b
                      or printed(a[path]) != printed(b[path])))


def read_series(path, leaves):
    """``{entity path: (times, values)}`` of the scalar series of a Rerun
    recording whose entity's last part is one of ``leaves``."""
    from rerun.chunk import RrdReader
    parts = {}
    for chunk in RrdReader(path).stream():
        if chunk.is_static or chunk.entity_path.rsplit("/", 1)[-1] not in \
                leaves:
            continue
        batch = chunk.to_record_batch()
        if "Scalars:scalars" not in batch.schema.names:
            continue
        t = batch.column("time").cast("int64").to_numpy()
        values = np.array([v[0] for v in
                           batch.column("Scalars:scalars").to_pylist()])
        parts.setdefault(chunk.entity_path, []).append((t, values))
    series = {}
    for entity, pieces in parts.items():
        t = np.concatenate([piece[0] for piece in pieces])
        order = np.argsort(t, kind="stable")
        series[entity] = (t[order], np.concatenate(
            [piece[1] for piece in pieces])[order])
    return series


#: The traces compared (their unit N): force, desired force, tyre load.
FORCE_SIGNALS = ("F", "Fc", "tyre_load")


def trace_differences(ours, theirs, leaves=FORCE_SIGNALS):
    """Largest |difference| per trace of two ``traces.rrd`` files (None for
    a trace with other sample times, or in one file only)."""
    a, b = read_series(ours, leaves), read_series(theirs, leaves)
    return {entity: (float(np.max(np.abs(a[entity][1] - b[entity][1])))
                     if entity in a and entity in b
                     and np.array_equal(a[entity][0], b[entity][0])
                     else None)
            for entity in sorted(a.keys() | b.keys())}


def _reproduce(folder, backend, ride_duration, environment):
    """Seconds of ``mrdamper reproduce --out folder --backend backend`` in
    a new process."""
    command = [sys.executable, "-m", "mrdamper.cli", "reproduce", "--out",
               str(folder), "--backend", backend]
    if ride_duration is not None:
        command += ["--ride-duration", repr(ride_duration)]
    start = time.perf_counter()
    done = subprocess.run(command, env=environment, text=True,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    if done.returncode:
        raise RuntimeError(f"{' '.join(command)} failed:\n"
                           f"{done.stderr[-2000:]}")
    return time.perf_counter() - start


def reproduce_case(ride_duration=None, stream=None):
    """``mrdamper reproduce`` on the Python backend, then on the compiled
    backend cold and warm (see the module docstring), compared.

    Returns
    -------
    dict
        Seconds per run, python/compiled (warm and cold), the differing
        ``results.json`` paths and their values (python, compiled), the
        largest difference per trace and whether the targets are met.
    """
    from mrdamper.engine.codegen import CACHE_VARIABLE
    result = {"ride_duration_s": ride_duration, "seconds": {}}
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        environment = {**os.environ, CACHE_VARIABLE: str(work / "cache"),
                       "NUMBA_CACHE_DIR": str(work / "numba")}
        for run, backend in (("python", "python"), ("compiled_cold",
                                                    "compiled"),
                             ("compiled", "compiled")):
            result["seconds"][run] = _reproduce(work / run, backend,
                                                ride_duration, environment)
            if stream:
                print(f"reproduce --backend {backend} ({run}): "
                      f"{result['seconds'][run]:.1f} s", file=stream,
                      flush=True)
        results = {run: json.loads((work / run / "results.json").read_text())
                   for run in result["seconds"]}
        result["differing_results"] = differing_numbers(results["python"],
                                                        results["compiled"])
        flat = {run: flat_numbers(results[run]) for run in results}
        result["differing_values"] = {
            path: [flat["python"].get(path), flat["compiled"].get(path)]
            for path in result["differing_results"]}
        result["cold_equals_warm"] = (results["compiled_cold"]
                                      == results["compiled"])
        result["trace_difference_N"] = trace_differences(
            work / "python" / "traces.rrd", work / "compiled" / "traces.rrd")
    return _judged(result)


def _section(path):
    """The top-level key of a ``results.json`` path, or the first part of
    an entity path (``/table_4_1/current_2A/F``: ``table_4_1``)."""
    return path.lstrip("/").split("/")[0].split("[")[0]


def _judged(result):
    by_section = {}
    for path in result["differing_results"]:
        by_section[_section(path)] = by_section.get(_section(path), 0) + 1
    result["differing_by_section"] = by_section
    groups = {}
    for entity, value in result["trace_difference_N"].items():
        group = groups.setdefault(_section(entity), 0.0)
        groups[_section(entity)] = (None if value is None or group is None
                                    else max(group, value))
    result["max_trace_difference_by_group_N"] = groups
    s = result["seconds"]
    result["python_over_compiled"] = s["python"] / s["compiled"]
    result["python_over_compiled_cold"] = s["python"] / s["compiled_cold"]
    differences = result["trace_difference_N"].values()
    worst = (None if None in differences
             else max(differences, default=0.0))
    result["max_trace_difference_N"] = worst
    forces = [d for entity, d in result["trace_difference_N"].items()
              if entity.endswith("/F")]
    result["max_force_trace_difference_N"] = (
        None if None in forces else max(forces, default=0.0))
    result["meets_targets"] = bool(
        result["python_over_compiled"]
        >= TARGETS["reproduce_python_over_compiled_min"]
        and not result["differing_results"] and worst is not None
        and worst <= TARGETS["reproduce_trace_max_N"])
    return result


def _newtons(value):
    return "- (sample times differ)" if value is None else f"{value:.2e} N"


def format_reproduce(result):
    s, d = result["seconds"], result["trace_difference_N"]
    largest = sorted(d, key=lambda e: -np.inf if d[e] is None else -d[e])[:3]
    differing = result["differing_results"]
    return "\n".join([
        f"reproduce (ride duration "
        f"{result['ride_duration_s'] or 'default'}): python "
        f"{s['python']:.1f} s, compiled {s['compiled']:.1f} s (cold cache "
        f"{s['compiled_cold']:.1f} s)",
        f"  python/compiled {result['python_over_compiled']:.1f} (cold "
        f"{result['python_over_compiled_cold']:.1f}; target >= "
        f"{TARGETS['reproduce_python_over_compiled_min']:g})",
        "  results.json at the report's precision: "
        + ("equal" if not differing else
           f"{len(differing)} numbers differ ("
           + ", ".join(f"{k} {n}" for k, n in
                       result["differing_by_section"].items())
           + f"): {', '.join(differing[:6])}"
           + (" ..." if len(differing) > 6 else "")),
        f"  {len(d)} traces in N: largest difference "
        f"{_newtons(result['max_trace_difference_N'])}, forces F "
        f"{_newtons(result['max_force_trace_difference_N'])} (target <= "
        f"{TARGETS['reproduce_trace_max_N']:g} N); largest at "
        + ", ".join(f"{e} {_newtons(d[e])}" for e in largest),
        "  largest per group: " + ", ".join(
            f"{group} {_newtons(value)}" for group, value
            in result["max_trace_difference_by_group_N"].items()),
        f"  compiled cold == warm results.json: "
        f"{result['cold_equals_warm']}; targets "
        f"{'met' if result['meets_targets'] else 'missed'}",
    ])
