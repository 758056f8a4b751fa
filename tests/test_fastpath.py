"""The compiled diagrams of mrdamper.engine.fastpath against python-control's
own
interconnect: same outputs, same states, same parameters, loops refused."""

import pickle
from dataclasses import replace

import control as ct
import numpy as np
import pytest

from mrdamper.blocks.sources import sine_excitation
from mrdamper.diagrams.force_tracking import force_tracking_loop
from mrdamper.engine.runs import DAMPERS, MODELS, diagram_for, run
from mrdamper.studies import scenarios
from mrdamper.engine.fastpath import AlgebraicLoopError, flatten
from mrdamper.engine.simulation import Scenario, SimulationError, simulate
from mrdamper.studies.sweep import sweep
from mrdamper.constants.choices import BACKEND_VARIABLE


@pytest.fixture(autouse=True)
def python_backend(monkeypatch):
    """These checks compare the Python backend's flattened diagram with
    python-control's own interconnect (``fast=False``), at 1e-9: the
    default backend here, worker processes included, is the Python one
    (the compiled backend is checked against it in test_compiled.py)."""
    monkeypatch.setenv(BACKEND_VARIABLE, "python")

RELATIVE = 1e-9


def assert_same_response(fast, plain):
    """Every output and state of ``fast`` within 1e-9 of ``plain``, relative
    to that signal's largest magnitude (a signal that is zero throughout
    must be zero throughout); same times and labels."""
    assert np.array_equal(fast.time, plain.time)
    assert fast.output_labels == plain.output_labels
    assert fast.state_labels == plain.state_labels
    assert fast.input_labels == plain.input_labels
    for what in ("outputs", "states"):
        a, b = getattr(fast, what), getattr(plain, what)
        assert a.shape == b.shape
        scale = np.max(np.abs(b), axis=1)
        error = np.max(np.abs(a - b), axis=1)
        assert np.all(error <= RELATIVE * scale), (what, error, scale)


def nested_damper(model):
    """The damper-only diagram as a subsystem of an interconnect with the
    excitation, as the force-tracking loop nests it."""
    damper = DAMPERS[model]()
    outputs = ["F", "x", "xdot"] + [s for s in damper.output_labels if s != "F"]
    return ct.interconnect([sine_excitation(), damper], inplist=["i"],
                           inputs=["i"], outlist=outputs, outputs=outputs,
                           name=f"nested_{model}")


# -- every diagram and scenario of the project --------------------------------

#: Chapter 4's open-loop runs, at full length.
OPEN_LOOP = list(scenarios.BW_VS_MBW.values()) + list(
    scenarios.TABLE_4_1.values())

#: The tracking runs, shortened to 4 s: the first velocity reversal, the
#: force's first zero crossing (where Eq 3.1 switches) and the next half
#: period are inside.
TRACKING = [replace(s, duration=4.0) for s in
            list(scenarios.TRACKING_RUNS.values())
            + list(scenarios.SWAPPED_GAIN_RUNS.values())]

#: The appendix trials, shortened to 1.7 s (past the first reversal at
#: pi/2 s and the force's zero crossing just after it) and sampled at 100/s.
TRIALS = [replace(s, duration=1.7, samples_per_second=100)
          for runs in scenarios.TRIALS.values() for s in runs]


@pytest.mark.parametrize("scenario", OPEN_LOOP + TRACKING + TRIALS,
                         ids=lambda s: s.name)
def test_fast_path_agrees_with_the_interconnect(scenario):
    diagram = diagram_for(scenario.model, scenario.waveform)
    assert_same_response(simulate(diagram, scenario),
                         simulate(diagram, scenario, fast=False))


@pytest.mark.parametrize("model", ["bw", "mbw"])
def test_nested_damper_agrees_with_the_interconnect(model):
    diagram = nested_damper(model)
    scenario = Scenario("nested", model=model, inputs={"i": 2.0},
                        duration=4.0, params={"alpha_b": 40.0, "omega": 2.0})
    assert_same_response(simulate(diagram, scenario),
                         simulate(diagram, scenario, fast=False))


@pytest.mark.parametrize("waveform", ["sine", "square"])
def test_loop_around_the_modified_model_agrees(waveform):
    diagram = force_tracking_loop(DAMPERS["mbw"](), waveform)
    scenario = replace(scenarios.TRACKING_RUNS[waveform], model="mbw",
                       duration=2.0)
    assert_same_response(simulate(diagram, scenario),
                         simulate(diagram, scenario, fast=False))


@pytest.mark.parametrize("model", ["bw", "mbw"])
def test_damper_driven_by_a_recording_agrees_with_the_interconnect(model):
    """The identification's diagram: the damper fed recorded i, x, xdot
    (the playback block vectorises its output over many times)."""
    from mrdamper.diagrams.recorded import recorded_damper
    from mrdamper.files.recordings import Recording
    times = np.linspace(0.0, 2.0, 401)
    signals = {"x": 0.5 * np.sin(3 * times), "xdot": 1.5 * np.cos(3 * times),
               "i": np.where(times < 1.0, 0.0, 2.0)}
    diagram = recorded_damper(DAMPERS[model](), Recording(times, signals))
    scenario = Scenario("recorded", model=model, duration=2.0,
                        samples_per_second=200)
    assert_same_response(simulate(diagram, scenario),
                         simulate(diagram, scenario, fast=False))


def _diagrams():
    return ([MODELS[m]() for m in MODELS] + [DAMPERS[m]() for m in DAMPERS]
            + [nested_damper(m) for m in MODELS]
            + [force_tracking_loop(DAMPERS[m](), w)
               for w in ("sine", "square", "sawtooth") for m in MODELS])


@pytest.mark.parametrize("diagram", _diagrams(), ids=lambda d: d.name)
def test_rhs_and_outputs_match_python_control_at_random_points(diagram):
    """At random times, states and inputs, the compiled right-hand side and
    outputs equal python-control's public ``dynamics`` and ``output``."""
    rng = np.random.default_rng(5)
    compiled = flatten(diagram)
    assert compiled.input_labels == diagram.input_labels
    assert compiled.output_labels == diagram.output_labels
    assert compiled.state_labels == diagram.state_labels
    params = {"omega": 1.7}
    bound = compiled.bind(params)
    for _ in range(20):
        t = rng.uniform(0, 10)
        x = rng.uniform(-1, 1, diagram.nstates) * [
            5.0 if label.endswith("u") else 1.0 for label in diagram.state_labels]
        u = rng.uniform(0, 5, diagram.ninputs)
        expected_dx = diagram.dynamics(t, x, u, params)
        expected_y = diagram.output(t, x, u, params)
        np.testing.assert_allclose(bound.rhs(t, x, u), expected_dx,
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(bound.output(t, x, u), expected_y,
                                   rtol=1e-12, atol=1e-12)


def test_gains_and_outputs_taken_from_block_inputs_match_python_control():
    """Explicit wiring with gains (a subtraction, a scaled feedback), an
    output read from a block's input, a nested diagram fed a scaled
    signal: the compiled diagram equals python-control at random points."""
    lag = ct.nlsys(lambda t, x, u, p: -p["rate"] * x + u, None, inputs=["e"],
                   outputs=["y"], states=["y"], params={"rate": 2.0},
                   name="lag")
    square = ct.nlsys(None, lambda t, x, u, p: np.array([u[0] ** 2, 3 * u[0]]),
                      inputs=["v"], outputs=["q", "r"], name="square")
    inner = ct.interconnect([square], inplist=["square.v"], inputs=["v"],
                            outlist=["square.q", "square.v"],
                            outputs=["q", "v_seen"], name="inner",
                            ignore_outputs=["square.r"])
    diagram = ct.interconnect(
        [lag, inner],
        connections=[["lag.e", "-inner.q", (0, 0, 0.25)],
                     ["inner.v", ("lag", "y", 1.5)]],
        inplist=[["lag.e"]], inputs=["ref"],
        outlist=["lag.y", "-inner.v_seen", ("inner", "q", 2.0), "lag.e"],
        outputs=["y", "minus_v", "twice_q", "e"], name="gains")
    bound = flatten(diagram).bind()
    rng = np.random.default_rng(7)
    for _ in range(10):
        t, x, u = rng.uniform(0, 1), rng.normal(size=1), rng.normal(size=1)
        np.testing.assert_allclose(bound.rhs(t, x, u),
                                   diagram.dynamics(t, x, u), rtol=1e-14)
        np.testing.assert_allclose(bound.output(t, x, u),
                                   diagram.output(t, x, u), rtol=1e-14)


# -- structure ---------------------------------------------------------------------

def test_each_block_is_evaluated_once_per_call_in_dependency_order():
    """Count the calls: python-control's interconnect calls each output
    function many times per right-hand side, the compiled one once."""
    calls = []

    def counted(name, function):
        def wrapped(t, x, u, p):
            calls.append(name)
            return function(t, x, u, p)
        return wrapped

    diagram = force_tracking_loop(DAMPERS["bw"](), "sine")
    for sub in [diagram] + diagram.syslist + diagram.syslist[-1].syslist:
        if not isinstance(sub, ct.InterconnectedSystem) and sub.outfcn:
            sub.outfcn = counted(sub.name, sub.outfcn)
    bound = flatten(diagram).bind()
    calls.clear()
    bound.rhs(1.0, np.array([1.0, 0.5]))
    assert sorted(calls) == sorted(set(calls))          # once each
    order = {name: k for k, name in enumerate(calls)}
    for upstream, downstream in [("excitation", "force"), ("alpha_schedule",
                                 "force"), ("force", "controller"),
                                 ("desired_force", "controller")]:
        assert order[upstream] < order[downstream]
    calls.clear()
    diagram.dynamics(1.0, np.array([1.0, 0.5]), [], {})
    assert calls.count("force") > 1      # the fixed-point iteration


def test_rhs_evaluates_only_the_outputs_the_states_need():
    """In the open loop nothing downstream of the hysteresis and the filter
    feeds a state, so the scheduled coefficients and the force are left to
    the output evaluation."""
    compiled = flatten(MODELS["bw"]())
    names = lambda order: [compiled.leaves[k].path for k in order]
    assert names(compiled.rhs_order) == ["excitation"]
    assert set(names(compiled.order)) == {"excitation", "alpha_schedule",
                                          "k0_schedule", "c0_schedule", "force"}


def test_nested_paths_name_the_subsystem():
    paths = [leaf.path for leaf in flatten(
        force_tracking_loop(DAMPERS["bw"]())).leaves]
    assert "bouc_wen_damper.hysteresis" in paths and "controller" in paths


# -- algebraic loops -----------------------------------------------------------------

def _static(name, inputs, outputs, gain=0.5):
    return ct.nlsys(None, lambda t, x, u, p: gain * np.asarray(u),
                    inputs=inputs, outputs=outputs, name=name)


def test_an_algebraic_loop_is_refused_naming_its_blocks():
    adder = ct.nlsys(None, lambda t, x, u, p: np.array([u[0] + u[1]]),
                     inputs=["a", "b"], outputs=["a2"], name="sum")
    diagram = ct.interconnect(
        [_static("source", ["r"], ["a"]), _static("gain_one", ["a2"], ["b"]),
         adder], inplist=["r"], inputs=["r"], outlist=["b"], outputs=["b"])
    with pytest.raises(AlgebraicLoopError, match="gain_one") as err:
        flatten(diagram)
    assert err.value.loops == [["gain_one", "sum"]]
    assert "source" not in str(err.value)


def test_a_loop_through_a_nested_diagram_names_the_inner_block():
    plant = ct.interconnect([_static("direct", ["i"], ["F"])], inplist=["i"],
                            inputs=["i"], outlist=["F"], outputs=["F"],
                            name="plant")
    loop = ct.interconnect([plant, _static("controller", ["F"], ["i"])],
                           inplist=[], inputs=[], outlist=["F"], outputs=["F"])
    with pytest.raises(AlgebraicLoopError) as err:
        flatten(loop)
    assert err.value.loops == [["plant.direct", "controller"]]


def test_a_dynamic_block_closes_a_loop_only_where_its_output_reads_its_input():
    """The rule: a block with states feeds through where its output
    function reads its input (found by evaluating it); one whose output
    is its state, or whose output function reads the state only, does
    not."""
    def update(t, x, u, p):
        return -x + u

    def build(outfcn):
        lag = ct.nlsys(update, outfcn, inputs=["e"], outputs=["y"],
                       states=["y"], name="lag")
        return ct.interconnect([lag, _static("feedback", ["y"], ["e"])],
                               inplist=[], inputs=[], outlist=["y"],
                               outputs=["y"])

    with pytest.raises(AlgebraicLoopError, match="lag"):
        flatten(build(lambda t, x, u, p: x + 0.1 * u))
    for outfcn in (None, lambda t, x, u, p: x):
        compiled = flatten(build(outfcn))
        dx = compiled.bind().rhs(0.0, np.array([2.0]))
        assert dx == pytest.approx([-2.0 + 0.5 * 2.0])


# -- parameters ---------------------------------------------------------------------

def _reporting(name, params):
    """A static block that outputs the parameters it was given."""
    keys = sorted(params)
    return ct.nlsys(None, lambda t, x, u, p: np.array([p[k] for k in keys]),
                    inputs=0, outputs=[f"{name}_{k}" for k in keys],
                    params=params, name=name)


def test_parameters_follow_python_control_level_by_level():
    """leaf.params < inner interconnect's params < outer's < simulation's,
    and an interconnect built without params takes its blocks' (the last
    block's value wins, for every block)."""
    leaf = _reporting("leaf", {"a": 1.0, "b": 1.0, "c": 1.0, "d": 1.0})
    twin_1 = _reporting("twin_1", {"k": 1.0})
    twin_2 = _reporting("twin_2", {"k": 2.0})
    inner = ct.interconnect([leaf], inplist=[], outlist=leaf.output_labels,
                            outputs=leaf.output_labels, name="inner",
                            params={"b": 2.0, "c": 2.0, "d": 2.0})
    twins = ct.interconnect([twin_1, twin_2], inplist=[],
                            outlist=["twin_1_k", "twin_2_k"],
                            outputs=["twin_1_k", "twin_2_k"], name="twins")
    outer = ct.interconnect([inner, twins], inplist=[],
                            outlist=leaf.output_labels + ["twin_1_k",
                                                          "twin_2_k"],
                            outputs=leaf.output_labels + ["twin_1_k",
                                                          "twin_2_k"],
                            params={"c": 3.0, "d": 3.0}, name="outer")
    passed = {"d": 4.0}
    bound = flatten(outer).bind(passed)
    # By hand, from the rule.
    expected = [1.0, 2.0, 3.0, 4.0, 2.0, 2.0]
    assert list(bound.output(0.0, np.zeros(0))) == expected
    # python-control itself.
    assert list(outer.output(0.0, [], [], passed)) == expected
    outer._update_params(passed)
    current = [leaf._current_params, twin_1._current_params,
               twin_2._current_params]
    assert bound.params == current


def test_simulation_parameters_override_the_diagram_on_both_paths():
    diagram = MODELS["mbw"]()
    scenario = Scenario("override", model="mbw", inputs={"i": 1.0},
                        duration=3.0, params={"c1a": 4000.0, "eta": 30.0})
    fast = simulate(diagram, scenario)
    assert_same_response(fast, simulate(diagram, scenario, fast=False))
    default = simulate(diagram, replace(scenario, params={}))
    assert np.max(np.abs(fast.outputs["F"] - default.outputs["F"])) > 1.0


# -- outputs at many times --------------------------------------------------------------

def test_blocks_without_a_description_are_called_per_time():
    """Plain python-control blocks (no :class:`blocks.Block`): one that
    branches on its input, and one that would mix times if handed all of
    them at once, give their per-time values."""
    def branching(t, x, u, p):
        return np.array([u[0] if u[0] > 0 else 0.0])

    def normalising(t, x, u, p):       # per time: the sign of u
        return np.array([u[0] / np.max(np.abs(u[0]))])

    lag = ct.nlsys(lambda t, x, u, p: -x + np.sin(t), None, inputs=0,
                   outputs=["y"], states=["y"], name="lag")
    diagram = ct.interconnect(
        [lag, ct.nlsys(None, branching, inputs=["y"], outputs=["relu"],
                       name="relu"),
         ct.nlsys(None, normalising, inputs=["y"], outputs=["sign"],
                  name="sign")],
        inplist=[], outlist=["relu", "sign"], outputs=["relu", "sign"])
    bound = flatten(diagram).bind()
    times = np.linspace(0, 5, 11)
    states = np.sin(times)[None, :] - 0.3
    y = bound.outputs(times, states)
    np.testing.assert_array_equal(y[0], np.maximum(states[0], 0.0))
    np.testing.assert_array_equal(y[1], np.sign(states[0]))


# -- errors, pickling, sweeps ----------------------------------------------------------

@pytest.mark.parametrize("fast", [True, False])
def test_a_diverging_run_is_a_simulation_error_on_both_paths(fast):
    """The damper diagram fed a current that overflows, i = exp(800 t)."""
    source = ct.nlsys(None, lambda t, x, u, p: np.array([np.exp(800.0 * t)]),
                      inputs=0, outputs=["i"], name="blowup")
    diagram = ct.interconnect([source, MODELS["bw"]()], inplist=[], inputs=[],
                              outlist=["F"], outputs=["F"], name="runaway",
                              check_unused=False)
    scenario = Scenario("runaway", inputs={}, duration=2.0)
    with pytest.raises(SimulationError, match="runaway"):
        simulate(diagram, scenario, fast=fast)


def test_a_compiled_diagram_says_to_compile_in_the_worker():
    with pytest.raises(TypeError, match="worker"):
        pickle.dumps(flatten(MODELS["bw"]()))


def test_sweeps_over_processes_use_the_fast_path():
    runs = [scenarios.TABLE_4_1[1], replace(scenarios.TRACKING_RUNS["square"],
                                            duration=3.0)]
    parallel = sweep(run, runs, workers=2)
    for scenario, response in zip(runs, parallel):
        diagram = diagram_for(scenario.model, scenario.waveform)
        assert_same_response(response, simulate(diagram, scenario, fast=False))


def test_a_single_block_compiles_too():
    from mrdamper.blocks.dynamics import hysteresis
    from mrdamper.constants.thesis import BOUC_WEN
    block = hysteresis(params=dict(BOUC_WEN))
    bound = flatten(block).bind({"A": 1000.0})
    for z, v in [(0.5, 1.0), (-2.0, 0.3), (3.0, -1.0)]:
        np.testing.assert_allclose(
            bound.rhs(0.0, np.array([z]), np.array([v])),
            block.dynamics(0.0, [z], [v], {"A": 1000.0}), rtol=1e-15)
        assert bound.output(0.0, np.array([z]), np.array([v])) == [z]
