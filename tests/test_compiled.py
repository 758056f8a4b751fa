"""The compiled backend (mrdamper.engine.codegen, mrdamper.engine.integrator,
mrdamper.engine.backends) against the Python backend: the generated right-hand
side is the blocks' own, every diagram and scenario of the project gives
the Python backend's forces and states to 1e-6, the located switching stays
exact, failures are errors, and a machine without the engine runs the
Python backend and says so once."""

import warnings
from dataclasses import replace

import control as ct
import numpy as np
import pytest

from mrdamper.blocks import Block, leaf
from mrdamper.diagrams.force_tracking import force_tracking_loop
from mrdamper.diagrams.recorded import driven_damper
from mrdamper.engine import backends
from mrdamper.studies import scenarios
from mrdamper.engine.codegen import native_system
from mrdamper.engine.discontinuities import gather
from mrdamper.engine.fastpath import flatten
from mrdamper.files.inputs import Current, Excitation
from mrdamper.files.recordings import Recording
from mrdamper.engine.runs import DAMPERS, MODELS, diagram_for, scenario_diagram
from mrdamper.engine.simulation import (Scenario, SimulationError, Solver,
                                        bind, input_vector, simulate)

#: How closely the two backends must agree: N on the force, the state's
#: own unit on every state (the issue's 1e-6 N).
AGREEMENT = 1e-6


def assert_backends_agree(diagram, scenario, python_solver=None,
                          initial_state=None):
    """Both backends on one run: same times, forces and states within
    :data:`AGREEMENT`. ``python_solver`` replaces the Python backend's
    solver where its own default is not converged to 1e-6 N."""
    compiled = simulate(diagram, scenario, initial_state, backend="compiled")
    python = simulate(diagram, scenario if python_solver is None
                      else replace(scenario, solver=python_solver),
                      initial_state, backend="python")
    assert np.array_equal(compiled.time, python.time)
    assert compiled.output_labels == python.output_labels
    force = diagram.output_labels.index("F")
    assert np.max(np.abs(compiled.outputs[force] - python.outputs[force])) \
        <= AGREEMENT
    assert np.max(np.abs(compiled.states - python.states)) <= AGREEMENT
    return compiled, python


# -- the generated code is the blocks' code ------------------------------------

def _quarter_cars():
    from mrdamper.studies.roads import Road
    from mrdamper.studies.suspension import Ride
    from mrdamper.constants.vehicle import CONTROLLERS
    road = Road(kind="random", road_class="C", duration=2.0)
    return [Ride(road, controller=c).diagram() for c in CONTROLLERS] + [
        Ride(road, controller="passive", damper=d).diagram()
        for d in ("mbw", "linear")] + [
        Ride(Road(kind=kind, duration=2.0), controller="passive").diagram()
        for kind in ("bump", "sweep")]


def _recorded(samples=201):
    """The damper fed a recorded motion (cubic playback) and a recorded
    current (linear playback)."""
    times = np.linspace(0.0, 2.0, samples)
    motion = Excitation(kind="motion", recording=Recording(times, {
        "x": 0.01 * np.sin(3 * times), "xdot": 0.03 * np.cos(3 * times)}))
    current = Current(tuple(times[::20]), tuple(
        1.0 + np.sin(times[::20])), hold="linear")
    return [driven_damper(DAMPERS[m](), motion.source(), current.source())
            for m in DAMPERS]


def _diagrams():
    return ([MODELS[m]() for m in MODELS]
            + [force_tracking_loop(DAMPERS[m](), w)
               for w in ("sine", "square", "sawtooth") for m in MODELS]
            + _recorded() + _quarter_cars())


@pytest.mark.parametrize("diagram", _diagrams(), ids=lambda d: d.name)
def test_generated_rhs_probe_and_outputs_are_the_python_backends(diagram):
    """At random states and times the compiled rhs, the located signals and
    the outputs equal the Python backend's (the same kernels, the same
    wiring; only the rounding of numba's and NumPy's sin and pow may
    differ)."""
    rng = np.random.default_rng(7)
    compiled = flatten(diagram)
    scenario = Scenario("random points", inputs={
        label: 1.5 for label in diagram.input_labels})
    bound = bind(compiled, scenario)
    found = gather(compiled, bound.params, 2.0)
    inputs = input_vector(diagram, scenario)
    native = native_system(compiled, [c.combo for c in found.crossings],
                           bound.params, inputs)
    p = native.pack(bound.params, inputs)
    probe = bound.probe([c.combo for c in found.crossings])
    times = rng.uniform(0.0, 2.0, 12)
    states = rng.normal(size=(diagram.nstates, 12)) * 0.05
    for t, x in zip(times, states.T):
        dx = np.empty(diagram.nstates)
        native.rhs_values(t, np.ascontiguousarray(x), p, dx)
        np.testing.assert_allclose(dx, bound.rhs(t, x), rtol=1e-12,
                                   atol=1e-9)
        g = np.empty(len(found.crossings))
        native.probe_values(t, np.ascontiguousarray(x), p, g)
        np.testing.assert_allclose(g, probe(t, x), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(native.outputs(times, states, p),
                               bound.outputs(times, states), rtol=1e-12,
                               atol=1e-9)


def test_the_probe_runs_the_steps_of_its_signals_alone():
    """``probe`` runs the output steps its located signals depend on, in
    the outputs' order, and none where nothing is located (it compiled
    every output step before: 13 of a first ``reproduce``'s 43 diagrams
    probe nothing). Each step it runs writes a signal that a probed sum or
    a later step of it reads; its values are the Python backend's
    (:func:`test_generated_rhs_probe_and_outputs_are_the_python_backends`)."""
    from mrdamper.engine.schedules import function_steps
    pruned = 0
    for diagram in _diagrams():
        compiled = flatten(diagram)
        bound = bind(compiled, Scenario("steps", inputs={
            label: 1.5 for label in diagram.input_labels}))
        combos = [c.combo for c in gather(compiled, bound.params,
                                          2.0).crossings]
        steps = function_steps(compiled, combos)
        probe, output = list(steps["probe"]), list(steps["output"])
        assert probe == [s for s in output if s in probe], diagram.name
        if not combos:
            assert probe == [], diagram.name
        read = {i for c in combos for i in c}
        for step in reversed(probe):
            written = set(compiled.leaves[step.leaf].outputs)
            assert written & read, (diagram.name, step)
            read |= {i for c in compiled.input_combos[step.leaf] for i in c}
        pruned += 0 < len(probe) < len(output)
    assert pruned > 0
    car = flatten(_quarter_cars()[0])          # nothing located
    source = native_system(car, [], bind(car, Scenario("none")).params,
                           np.zeros(0)).source
    body = source.split("def probe(t, x, p, g):\n", 1)[1].split("\n\n", 1)[0]
    assert body.strip() == "return", body


def test_a_diagram_compiles_once_for_all_its_parameters():
    """Parameters and inputs are data (the vector p), not code: another
    current or another Table 3.1 gives the same module; another wiring a
    new one."""
    def module(diagram, params):
        compiled = flatten(diagram)
        resolved = compiled.resolve_params(params)
        return native_system(compiled, [], resolved,
                             np.ones(diagram.ninputs)).path
    bw = module(MODELS["bw"](), {})
    assert module(MODELS["bw"](), {"alpha_a": 50.0, "omega": 3.0}) == bw
    assert module(MODELS["mbw"](), {}) != bw
    assert not list(bw.parent.glob("*.tmp"))


# -- every scenario of the project ------------------------------------------------

@pytest.mark.parametrize("scenario", list(scenarios.by_name().values()),
                         ids=lambda s: s.name)
def test_every_thesis_scenario_agrees_with_the_python_backend(scenario):
    """Chapter 4's runs in full (Table 4.1, Figs 4.1-4.3, Section 4.3's
    tracking runs and the appendix's 42 trials), each backend at its
    default."""
    assert_backends_agree(scenario_diagram(scenario), scenario)


INPUTS = [
    Scenario("triangle", model="bw", inputs={"i": 2.0}, duration=4.0,
             excitation=Excitation(kind="triangle", amplitudes=(0.01,),
                                   omegas=(3.0,))),
    Scenario("sum of sines", model="mbw", duration=3.0,
             excitation=Excitation(kind="sine", amplitudes=(0.01, 0.004),
                                   omegas=(2.0, 7.0)),
             current=Current.from_steps([(0.0, 0.0), (1.0, 3.0)])),
]


@pytest.mark.parametrize("scenario", INPUTS, ids=lambda s: s.name)
def test_user_motions_and_currents_agree(scenario):
    assert_backends_agree(scenario_diagram(scenario), scenario)


def test_a_recorded_run_agrees():
    """The damper fed a recorded motion and a recorded current."""
    diagram = _recorded()[1]
    assert_backends_agree(diagram, Scenario("recorded", model="mbw",
                                            duration=2.0))


def test_records_of_any_length_share_one_module():
    """A record's samples are data after every number in p, read through
    their descriptor: records of 201 and 343 samples give one module
    (the same source), and each run agrees with the Python backend."""
    paths = []
    for samples in (201, 343):
        diagram = _recorded(samples)[1]
        compiled = flatten(diagram)
        paths.append(native_system(compiled, [], compiled.resolve_params(),
                                   np.ones(diagram.ninputs)).path)
        assert_backends_agree(diagram, Scenario("recorded", model="mbw",
                                                duration=2.0))
    assert paths[0] == paths[1]


@pytest.mark.parametrize("items", [
    [0.5, 2, -3.0], (1, 2), [], [True, 1.5], [np.float64(1.0), 2],
    [np.int32(3), 0.25], [np.bool_(True), 1.0], [1.0, "a"], [[1.0], [2.0]],
    (1.0, None), [np.array(1.0), 2.0], [1.0, 2 ** 80]],
    ids=lambda items: repr(items)[:24])
def test_a_list_is_one_array_exactly_when_it_holds_numbers_alone(items):
    """The packer's fast test (the set of the items' types) gives what
    the test of every item does: an array where each is an int, a float
    or a numpy number, else each item packed on its own."""
    from mrdamper.engine.codegen import _numbers
    assert _numbers(items) == all(isinstance(v, (int, float, np.number))
                                  for v in items)


#: The Python backend's default (LSODA, rtol = atol = 1e-10) is itself
#: about 1e-5 N from converged on the quarter car, and 2e-6 N at 1e-12 on
#: the bump (against LSODA at 1e-13 and the compiled backend at RK45
#: 1e-14, which agree to 1e-7 N), so the quarter car is compared with the
#: Python backend at 1e-13.
QUARTER_CAR_PYTHON = Solver("LSODA", 1e-13, 1e-13, 0.01)


def _rides():
    from mrdamper.studies.roads import Road
    from mrdamper.studies.suspension import Ride
    from mrdamper.constants.vehicle import CONTROLLERS
    road = Road(kind="random", road_class="C", duration=1.0)
    rides = [Ride(road, controller=c) for c in CONTROLLERS]
    rides += [Ride(road, controller="passive", damper="mbw", current=2.0),
              Ride(road, controller="passive", damper="linear")]
    rides += [Ride(Road(kind=kind, duration=1.5), controller=c)
              for kind in ("bump", "sweep") for c in ("passive", "skyhook")]
    return rides


@pytest.mark.parametrize("ride", _rides(), ids=lambda r: r.name)
def test_quarter_car_rides_agree(ride):
    """Every controller on road C, the other dampers, the bump and the
    sweep (short runs)."""
    from mrdamper.studies.suspension import initial_state
    diagram = ride.diagram()
    assert_backends_agree(diagram, ride.scenario(), QUARTER_CAR_PYTHON,
                          initial_state(diagram, ride.road))


# -- located switching, failures --------------------------------------------------

@pytest.mark.parametrize("number", range(7, 12))
def test_located_switching_matches_fine_steps_in_trials_7_to_11(number):
    """The square-wave trials whose Imin windows (5.5-9.6 ms) a solver
    stepping 10 ms steps over: located, they agree with steps of at most
    20 us that locate nothing."""
    trial = scenarios.TRIALS["square"][number - 1]
    diagram = scenario_diagram(trial)
    located = simulate(diagram, trial, backend="compiled")
    fine = simulate(diagram, replace(trial, locate_crossings=False,
                                     solver=Solver("RK45", 1e-12, 1e-12,
                                                   2e-5)),
                    backend="compiled")
    assert np.max(np.abs(located.outputs["F"] - fine.outputs["F"])) <= 1e-6


def growth(x):
    """dx/dt = x^2: from x = 1 it blows up at t = 1."""
    return x * x


def test_a_diverging_run_is_an_error_naming_the_scenario():
    blowup = leaf(Block("tests.test_compiled.growth", ("dx/dt = x^2",),
                        update=growth), inputs=[], outputs=["x"],
                  states=["x"], name="blowup")
    with pytest.raises(SimulationError, match="runaway.*compiled solver"):
        simulate(blowup, Scenario("runaway", duration=2.0), [1.0],
                 backend="compiled")


def test_the_stiff_method_gives_the_same_forces():
    """Rodas4, the compiled stiff method, on Table 4.1's 5 A run and the
    modified model: the forces of RK45."""
    for scenario in (scenarios.TABLE_4_1[5],
                     scenarios.BW_VS_MBW["mbw"]):
        diagram = scenario_diagram(scenario)
        stiff = simulate(diagram, replace(scenario, solver=Solver(
            "Rodas4", 1e-10, 1e-10, 0.01)), backend="compiled")
        explicit = simulate(diagram, scenario, backend="compiled")
        assert np.max(np.abs(stiff.outputs["F"] - explicit.outputs["F"])) \
            <= AGREEMENT


# -- choosing the backend, falling back -------------------------------------------

def test_without_the_engine_the_python_backend_runs_and_says_why_once(
        monkeypatch):
    monkeypatch.setattr(backends, "compiled_engine",
                        lambda: "numba cannot be imported: a test")
    monkeypatch.setattr(backends, "_EXPLAINED", set())
    scenario = replace(scenarios.TABLE_4_1[1], duration=2.0)
    diagram = scenario_diagram(scenario)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        first = simulate(diagram, scenario, backend="compiled")
        simulate(diagram, scenario, backend="compiled")
    said = [w for w in caught if issubclass(w.category,
                                            backends.BackendUnavailable)]
    assert len(said) == 1
    assert "numba cannot be imported" in str(said[0].message)
    python = simulate(diagram, scenario, backend="python")
    assert np.array_equal(first.outputs, python.outputs)


def _user_current(t, x, u, params):
    return np.array([1.0 + 0.0 * t])


def _user_current_in_python(t, x, u, params):
    import math                     # numba compiles no import
    return np.array([math.cos(0.0) + 0.0 * t])


@pytest.mark.parametrize("output, in_python", [
    (_user_current, False), (_user_current_in_python, True)])
def test_a_leaf_that_is_not_a_block_is_compiled_or_named(monkeypatch, output,
                                                         in_python):
    """A python-control system of the user's (no block kernels) is
    compiled from its own function; one numba cannot compile runs in
    Python inside the compiled run, named once in one line. Either way
    the run is the Python backend's."""
    from mrdamper.engine.userleaves import PythonLeaf
    source = ct.nlsys(None, output, inputs=0, outputs=["i"],
                      name="user_current")
    diagram = ct.interconnect([source, MODELS["bw"]()], inplist=[],
                              inputs=[], outlist=["F"], outputs=["F"],
                              name="with_user_block", check_unused=False)
    scenario = Scenario("user block", inputs={}, duration=1.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        compiled = simulate(diagram, scenario, backend="compiled")
    said = [str(w.message) for w in caught
            if issubclass(w.category, (PythonLeaf,
                                       backends.BackendUnavailable))]
    assert compiled.backend == "compiled"
    if in_python:
        assert len(said) == 1 and "user_current" in said[0]
    else:
        assert said == []
    python = simulate(diagram, scenario, backend="python")
    assert np.max(np.abs(compiled.outputs - python.outputs)) < 1e-6 * \
        np.max(np.abs(python.outputs))


def test_the_default_backend_is_compiled_where_numba_imports(monkeypatch):
    """The environment variable sets the default only; an explicit name
    always wins; without numba the default is the Python backend."""
    monkeypatch.delenv(backends.BACKEND_VARIABLE, raising=False)
    assert backends.chosen() == "compiled"
    monkeypatch.setenv(backends.BACKEND_VARIABLE, "python")
    assert backends.chosen() == "python"
    assert backends.chosen("compiled") == "compiled"
    monkeypatch.delenv(backends.BACKEND_VARIABLE)
    monkeypatch.setattr(backends, "compiled_engine",
                        lambda: "numba cannot be imported: (test)")
    assert backends.chosen() == "python"
    assert backends.chosen("compiled") == "compiled"
    with pytest.raises(ValueError, match="compiled, python"):
        backends.chosen("fortran")


def test_a_scenario_carries_its_backend(monkeypatch):
    """A scenario's backend decides where no argument does: the compiled
    backend's generated code runs (counted by its compiled solve) for a
    compiled scenario, never for a Python one."""
    from mrdamper.engine import integrator
    calls = []
    solve = integrator.run_segment

    def counted(*args):
        calls.append(1)
        return solve(*args)
    monkeypatch.setattr(integrator, "run_segment", counted)
    scenario = Scenario("carried", model="bw", inputs={"i": 1.0},
                        duration=1.0)
    diagram = MODELS["bw"]()
    python = simulate(diagram, replace(scenario, backend="python"))
    assert not calls
    compiled = simulate(diagram, replace(scenario, backend="compiled"))
    assert calls
    np.testing.assert_allclose(compiled.outputs, python.outputs, rtol=0,
                               atol=1e-5)


def test_the_command_line_takes_the_backend(tmp_path, capsys):
    """``simulate --backend compiled`` writes the Python backend's table
    (at the CSV's printed precision); a wrong name exits 2 naming the
    choices."""
    from mrdamper import cli
    paths = {b: tmp_path / f"{b}.csv" for b in backends.BACKENDS}
    for backend, path in paths.items():
        assert cli.main(["simulate", "--current", "2", "--duration", "3",
                         "--backend", backend, "--csv", str(path)]) == 0
    python = np.loadtxt(paths["python"], delimiter=",", skiprows=1)
    compiled = np.loadtxt(paths["compiled"], delimiter=",", skiprows=1)
    np.testing.assert_allclose(compiled, python, rtol=0, atol=1e-5)
    with pytest.raises(SystemExit) as exit:
        cli.main(["simulate", "--backend", "fortran"])
    assert exit.value.code == 2
    assert "python" in capsys.readouterr().err
    # the command line passes the backend down; it writes no environment
    assert backends.BACKEND_VARIABLE not in __import__("os").environ


def test_tracking_loop_diagram_compiles_from_its_wiring():
    """The generated module names every block it calls, in the Python
    backend's order."""
    compiled = flatten(diagram_for("bw", "sine"))
    native = native_system(compiled, [], compiled.resolve_params(),
                           np.zeros(0))
    rhs = native.source.split("def rhs")[1].split("def probe")[0]
    paths = [compiled.leaves[k].path for k in compiled.rhs_order]
    positions = [rhs.index(f"# {path}\n") for path in paths]
    assert positions == sorted(positions)


def test_the_command_line_says_once_that_the_engine_is_missing(
        monkeypatch, tmp_path, capsys):
    """Without numba, ``--backend compiled`` says why in one line and runs
    the Python backend (its worker processes told so through the
    environment): the same table as ``--backend python``."""
    from mrdamper import cli
    monkeypatch.setattr(backends, "compiled_engine",
                        lambda: "numba cannot be imported: a test")
    out = {b: tmp_path / f"{b}.csv" for b in backends.BACKENDS}
    for backend, path in out.items():
        assert cli.main(["simulate", "--duration", "1", "--backend",
                         backend, "--csv", str(path)]) == 0
    said = [line for line in capsys.readouterr().err.splitlines()
            if "not available" in line]
    assert said == ["mrdamper simulate: the compiled backend is not "
                    "available (numba cannot be imported: a test); running "
                    "the Python backend"]
    assert out["compiled"].read_bytes() == out["python"].read_bytes()


def test_a_dask_cluster_runs_the_backend_the_command_names(tmp_path):
    """Local worker processes inherit ``--backend`` through the
    environment; a cluster's workers are told it when the command
    connects, and its sweep equals the local compiled one."""
    import subprocess
    import sys
    distributed = pytest.importorskip("distributed")
    grid = ["--current", "0,2", "--frequency", "1", "--amplitude", "0.01",
            "--cycles", "2", "--backend", "compiled"]

    def sweep(out, *more):
        done = subprocess.run([sys.executable, "-m", "mrdamper.cli", "sweep",
                               *grid, "--out", str(out), *more],
                              capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr
        return (out / "sweep.csv").read_bytes()

    local = sweep(tmp_path / "local")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1,
                                  processes=True, dashboard_address=None
                                  ) as cluster:
        remote = sweep(tmp_path / "dask", "--scheduler",
                       cluster.scheduler_address)
        with distributed.Client(cluster.scheduler_address) as client:
            # backends.chosen reads the worker's own environment
            told = client.run(backends.chosen)
    assert set(told.values()) == {"compiled"}
    assert remote == local


def test_every_reversal_is_a_restart_when_crossings_coincide(monkeypatch):
    """Skyhook's desired force jumps across Eq 3.1's limits where the
    stroke rate reverses, so two watched signals cross at one instant; the
    compiled backend restarts on the far side of the first, past the
    other's crossing by a few ulps. Every reversal of the stroke rate must
    still be a restart (none stepped over, none left watched the wrong
    way), and the force the converged Python backend's."""
    from mrdamper.engine import restarts
    from mrdamper.studies.roads import Road
    from mrdamper.studies.suspension import Ride, initial_state
    times = []
    crossed = restarts.Watched.crossed

    def recording(self, j, t, before=None):
        times.append(t)
        return crossed(self, j, t, before)

    monkeypatch.setattr(restarts.Watched, "crossed", recording)
    ride = Ride(Road(kind="random", road_class="C", duration=4.0),
                controller="skyhook")
    diagram = ride.diagram()
    scenario = ride.scenario()
    start = initial_state(diagram, ride.road)
    run = simulate(diagram, scenario, start, backend="compiled")
    xdot = run.outputs["xdot"]
    changes = np.nonzero(np.sign(xdot[1:]) * np.sign(xdot[:-1]) < 0)[0]
    assert len(changes) > 20
    restarts_at = np.sort(times)
    for k in changes:
        a, b = run.time[k], run.time[k + 1]
        assert np.any((restarts_at >= a) & (restarts_at <= b)), (a, b)
    converged = simulate(diagram, replace(scenario, solver=QUARTER_CAR_PYTHON),
                         start, backend="python")
    assert np.max(np.abs(run.outputs["F"] - converged.outputs["F"])) <= \
        AGREEMENT


#: Two quarter cars of different structure prepared in a process of its
#: own: how many modules it generated, how many classes their roads'
#: records are, how many forms of the road's kernel it compiled.
ONE_RECORD_CLASS = """
import json, sys
from mrdamper.blocks.roads import periodic_quintic
from mrdamper.engine import codegen
from mrdamper.studies.roads import Road
from mrdamper.studies.suspension import Ride, prepare_ride
for controller in ("passive", "skyhook"):
    assert prepare_ride(Ride(Road(kind="random", road_class="C",
                                  duration=1.0), controller=controller))
modules = [m for n, m in sys.modules.items() if n.startswith("mrdamper_native")]
classes = {id(v) for m in modules for v in vars(m).values()
           if isinstance(v, type) and issubclass(v, tuple)
           and v.__name__ == "PeriodicQuintic"}
print(json.dumps([len(modules), len(classes),
                  len(codegen.kernel(periodic_quintic).overloads)]))
"""


def test_diagrams_that_read_one_kind_of_record_compile_its_kernel_once(
        tmp_path):
    """Two quarter cars of different structure, generated afresh (an empty
    cache, a process of their own), each pack the road (a
    ``PeriodicQuintic``) into a record: the two modules' record classes
    are one class, so the road's kernel is compiled for it once, not once
    a module (numba types a named tuple by its class)."""
    import json
    import os
    import subprocess
    import sys
    from mrdamper.engine import codegen
    done = subprocess.run(
        [sys.executable, "-c", ONE_RECORD_CLASS], capture_output=True,
        text=True, timeout=600,
        env={**os.environ, codegen.CACHE_VARIABLE: str(tmp_path)})
    assert done.returncode == 0, done.stderr
    modules, classes, forms = json.loads(done.stdout.strip().splitlines()[-1])
    assert (modules, classes, forms) == (2, 1, 1)


PLAIN_RHS_UNUSED = """
import json, sys
from mrdamper.studies.roads import Road
from mrdamper.studies.suspension import Ride, ride_statistics, run_ride
ride = Ride(Road(kind="random", road_class="C", duration=0.5))
diagram = ride.diagram()
statistics = ride_statistics(ride, diagram)
run_ride(ride, diagram=diagram, statistics=statistics)
carried = statistics.quadrature is not None
def forms(prefix):
    return sorted(len(m.rhs.overloads) for n, m in sys.modules.items()
                  if n.startswith(prefix))
with_integrals = [forms("mrdamper_native"), forms("mrdamper_quadrature")]
run_ride(ride, diagram=diagram)
print(json.dumps([carried, with_integrals, forms("mrdamper_native")]))
"""


def test_a_ride_with_its_integrals_carried_compiles_no_plain_rhs(tmp_path):
    """A compiled RK45 ride whose metrics ride along as states (a process
    of its own, an empty cache) compiles its diagram's rhs with the
    integrals alone; the plain rhs is compiled when a run without them
    first takes it (a first ``reproduce`` compiled 28 plain ones, 13
    CPU-s, that it never called)."""
    import json
    import os
    import subprocess
    import sys
    from mrdamper.engine import codegen
    done = subprocess.run(
        [sys.executable, "-c", PLAIN_RHS_UNUSED], capture_output=True,
        text=True, timeout=600,
        env={**os.environ, codegen.CACHE_VARIABLE: str(tmp_path)})
    assert done.returncode == 0, done.stderr
    carried, with_integrals, plain = json.loads(
        done.stdout.strip().splitlines()[-1])
    assert carried
    assert with_integrals == [[0], [1]]
    assert plain == [1]


#: A quarter car whose module is new to an empty cache.
NEW_MODULE = """
import numpy as np
from mrdamper.engine.codegen import native_system
from mrdamper.engine.fastpath import flatten
from mrdamper.engine.simulation import Scenario, bind
from mrdamper.studies.roads import Road
from mrdamper.studies.suspension import Ride
car = flatten(Ride(Road(kind="bump", duration=1.0),
                   controller="skyhook").diagram())
params = bind(car, Scenario("none")).params
"""


def test_processes_taking_one_new_module_at_once_compile_it_once(tmp_path):
    """Two processes released together (a barrier) generate the same new
    module on an empty cache and take its compiled ``output``: one
    compiles it, the other waits on the module's lock and loads it from
    numba's disk cache (without the lock both compile it: no cache
    hit)."""
    import os
    from mrdamper.engine import codegen
    from together import cache_hits_of_two_at_once
    assert cache_hits_of_two_at_once(
        NEW_MODULE, "native_system(car, [], params, np.zeros(0))"
        ".output_values",
        env={**os.environ, codegen.CACHE_VARIABLE: str(tmp_path)}) == [0, 1]
