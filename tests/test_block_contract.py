"""The block contract of ``blocks/__init__.py``, for every block: the
python-control system wraps module-level kernels of plain numbers; the
block's outputs at many times at once equal its one-time outputs; the
description names the builder and the equation the drawings show."""

import importlib
import inspect

import numpy as np
import pytest

from mrdamper.blocks import Block, block_of
from mrdamper.blocks.control import (clipped_optimal, clipped_optimal_switch,
                                     force_tracking_controller, groundhook,
                                     hybrid, skyhook, skyhook_on_off)
from mrdamper.blocks.dynamics import (current_filter, hysteresis,
                                      internal_displacement, quarter_car)
from mrdamper.blocks.friction import dahl_force, friction_state, lugre_force
from mrdamper.blocks.networks import FEATURES, lag, network
from mrdamper.blocks.roads import haversine_bump, periodic_signal, sine_sweep
from mrdamper.blocks.sources import (desired_force, sampled_signals,
                                     sine_excitation, steps,
                                     sum_of_sines_excitation,
                                     triangle_excitation)
from mrdamper.blocks.static_maps import (bouc_wen_force, optimal_force,
                                         ride_outputs, suspension_stroke,
                                         viscous_damper, relative_velocity,
                                         scheduled_coefficient, spencer_force)
from mrdamper.blocks.force_maps import (bingham_force, biviscous_force,
                                        hysteretic_biviscous_force,
                                        polynomial_force, tanh_force)
from mrdamper.constants.thesis import BOUC_WEN, MODIFIED_BOUC_WEN
from mrdamper.constants.zoo import DEFAULTS
from mrdamper.constants.vehicle import QUARTER_CAR

RNG = np.random.default_rng(3)
T = 64

_SAMPLE_T = np.linspace(0.0, 2.0, 41)


def _random_network():
    """Weights of a small network damper, drawn at random."""
    from mrdamper.studies.networks import Network
    n = len(FEATURES)
    return Network((0.002, 0.005, 0.015, 0.04), (0.003, 0.01, 0.03),
                   RNG.normal(size=n), RNG.uniform(0.5, 2, n),
                   RNG.normal(size=(4, n)), RNG.normal(size=4),
                   RNG.normal(size=(3, 4)), RNG.normal(size=3),
                   RNG.normal(size=3), 0.2, 10.0, 300.0)

#: (block, its parameters, a function of T giving (x, u) samples).
CASES = [
    (current_filter(), BOUC_WEN,
     lambda: (RNG.uniform(0, 5, (1, T)), RNG.uniform(0, 5, (1, T)))),
    (hysteresis(), BOUC_WEN,
     lambda: (RNG.uniform(-3, 3, (1, T)), RNG.uniform(-2, 2, (1, T)))),
    (hysteresis("xdot_rel"), MODIFIED_BOUC_WEN,
     lambda: (RNG.uniform(-2, 2, (1, T)), RNG.uniform(-2, 2, (1, T)))),
    (internal_displacement(), MODIFIED_BOUC_WEN,
     lambda: (RNG.uniform(-1, 1, (1, T)),
              np.vstack([RNG.uniform(-2, 2, (3, T)),
                         RNG.uniform(40, 300, (1, T)),
                         RNG.uniform(100, 700, (1, T)),
                         RNG.uniform(8000, 50000, (1, T))]))),
    (scheduled_coefficient("alpha", "alpha_a", "alpha_b"), BOUC_WEN,
     lambda: (np.zeros((0, T)), RNG.uniform(0, 5, (1, T)))),
    (relative_velocity(), {},
     lambda: (np.zeros((0, T)), RNG.normal(size=(2, T)))),
    (bouc_wen_force(), BOUC_WEN,
     lambda: (np.zeros((0, T)), RNG.normal(size=(6, T)) * 50)),
    (spencer_force(), MODIFIED_BOUC_WEN,
     lambda: (np.zeros((0, T)), RNG.normal(size=(3, T)) * 50)),
    (force_tracking_controller(),
     {"gain_b": 0.004, "gain_g": 0.3, "i_min": 0.0, "i_max": 5.0},
     lambda: (np.zeros((0, T)), np.vstack([RNG.uniform(-950, 950, (1, T)),
                                           RNG.uniform(-1500, 1500,
                                                       (1, T))]))),
    (lag(0.01, "xdot", "xdot_lag1"), {},
     lambda: (RNG.normal(size=(1, T)), RNG.normal(size=(1, T)))),
    (network(_random_network()), {},
     lambda: (np.zeros((0, T)), RNG.normal(size=(len(FEATURES), T)))),
    (quarter_car(), QUARTER_CAR,
     lambda: (RNG.normal(size=(4, T)) * 0.05,
              np.vstack([RNG.uniform(-900, 900, (1, T)),
                         RNG.normal(size=(1, T)) * 0.02]))),
    (suspension_stroke(), {},
     lambda: (np.zeros((0, T)), RNG.normal(size=(4, T)) * 0.05)),
    (ride_outputs(), QUARTER_CAR,
     lambda: (np.zeros((0, T)), RNG.normal(size=(4, T))
              * [[0.05], [0.05], [500.0], [0.02]])),
    (bingham_force(), DEFAULTS["bingham"],
     lambda: (np.zeros((0, T)), RNG.normal(size=(2, T)))),
    (biviscous_force(), DEFAULTS["biviscous"],
     lambda: (np.zeros((0, T)), RNG.normal(size=(2, T)) * 0.05)),
    (hysteretic_biviscous_force(), DEFAULTS["hysteretic_biviscous"],
     lambda: (np.zeros((0, T)), RNG.normal(size=(3, T)) * 0.05)),
    (polynomial_force(), DEFAULTS["polynomial"],
     lambda: (np.zeros((0, T)), RNG.normal(size=(3, T)) * 0.2)),
    (tanh_force(), DEFAULTS["tanh"],
     lambda: (np.zeros((0, T)), RNG.normal(size=(3, T)) * 0.02)),
    (friction_state(), DEFAULTS["dahl"],
     lambda: (RNG.uniform(-1, 1, (1, T)), RNG.normal(size=(1, T)) * 0.1)),
    (lugre_force(), DEFAULTS["lugre"],
     lambda: (np.zeros((0, T)), np.vstack([RNG.uniform(0, 2, (1, T)),
                                            RNG.normal(size=(1, T)) * 0.1,
                                            RNG.uniform(-1, 1, (1, T))]))),
    (dahl_force(), DEFAULTS["dahl"],
     lambda: (np.zeros((0, T)), np.vstack([RNG.uniform(0, 2, (1, T)),
                                            RNG.normal(size=(1, T)) * 0.1,
                                            RNG.uniform(-1, 1, (1, T))]))),
    (viscous_damper(), {"c": 1000.0},
     lambda: (np.zeros((0, T)), RNG.normal(size=(1, T)))),
    (optimal_force(), {"k_travel": 8600.0, "k_body": -1900.0,
                       "k_tyre": 7500.0, "k_wheel": 940.0},
     lambda: (np.zeros((0, T)), RNG.normal(size=(5, T)) * 0.05)),
    (skyhook(), {"c_sky": 2000.0},
     lambda: (np.zeros((0, T)), RNG.normal(size=(2, T)))),
    (groundhook(), {"c_ground": 2000.0},
     lambda: (np.zeros((0, T)), RNG.normal(size=(2, T)))),
    (hybrid(), {"c_sky": 2000.0, "c_ground": 1500.0, "hybrid_weight": 0.3},
     lambda: (np.zeros((0, T)), RNG.normal(size=(3, T)))),
    (skyhook_on_off(), {"i_min": 0.5, "i_max": 4.0},
     lambda: (np.zeros((0, T)), RNG.normal(size=(2, T)))),
    (clipped_optimal(), {"i_min": 0.5, "i_max": 4.0, "force_band": 10.0},
     lambda: (np.zeros((0, T)), RNG.normal(size=(2, T)) * 300)),
    (clipped_optimal_switch(), {"i_min": 0.5, "i_max": 4.0},
     lambda: (RNG.integers(0, 2, (1, T)).astype(float),
              RNG.normal(size=(2, T)) * 300)),
    (sine_excitation(), {"X": 0.3, "omega": 2.5}, None),
    (triangle_excitation(), {"X": 0.3, "omega": 2.5}, None),
    (sum_of_sines_excitation([0.1, 0.02], [1.0, 7.0], [0.3, 1.0]), {}, None),
    (steps([0.0, 0.7, 1.1], [1.0, 4.0, 2.5]), {}, None),
] + [
    (desired_force(w), {"Fc_amplitude": 950.0, "Fc_period": 3.0,
                        "Fc_phase": 0.4}, None)
    for w in ("sine", "square", "sawtooth")
] + [
    (sampled_signals(_SAMPLE_T, [np.sin(_SAMPLE_T), np.cos(3 * _SAMPLE_T),
                                 (_SAMPLE_T > 1).astype(float)],
                     ["x", "xdot", "i"], cubic=("x", "xdot")), {}, None),
    (sampled_signals(_SAMPLE_T, [_SAMPLE_T ** 2], ["i"]), {}, None),
    (periodic_signal(2.0, np.sin(np.pi * _SAMPLE_T[:40])
                     + 0.3 * np.cos(3 * np.pi * _SAMPLE_T[:40])), {}, None),
    (haversine_bump(), {"height": 0.05, "length": 5.0, "start": 10.0,
                        "speed": 20.0}, None),
    (sine_sweep(), {"amplitude": 0.005, "f_start": 0.5, "f_stop": 25.0,
                    "duration": 3.0}, None),
]


def builders():
    """Every block builder of the :mod:`mrdamper.blocks` package, found in its
    source: the module-level functions that call :func:`mrdamper.blocks.leaf`
    themselves, by dotted name."""
    import ast
    from pathlib import Path
    import mrdamper.blocks
    found = set()
    for path in sorted(Path(mrdamper.blocks.__file__).parent.glob("*.py")):
        module = ("mrdamper.blocks" if path.stem == "__init__"
                  else f"mrdamper.blocks.{path.stem}")
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.FunctionDef) and any(
                    isinstance(n, ast.Call) and getattr(n.func, "id", None)
                    == "leaf" for n in ast.walk(node)):
                found.add(f"{module}.{node.name}")
    return found


def test_every_builder_of_the_blocks_package_is_in_the_contract_list():
    """The list above is checked against the builders themselves: a new
    block without a case fails here, naming it."""
    found = builders()
    assert len(found) >= 20
    listed = {block_of(case[0]).builder for case in CASES}
    assert sorted(found - listed) == []
    assert sorted(listed - found) == []


def ids(case):
    return case[0].name + "/" + block_of(case[0]).builder.rsplit(".", 1)[1]


def samples(case):
    system, params, draw = case
    times = np.sort(RNG.uniform(-0.5, 3.0, T))
    if draw is None:
        x, u = np.zeros((system.nstates, T)), np.zeros((0, T))
    else:
        x, u = draw()
    return system, {**system.params, **params}, times, x, u


@pytest.mark.parametrize("case", CASES, ids=ids)
def test_the_description_names_its_builder_and_module_level_kernels(case):
    system = case[0]
    block = block_of(system)
    assert isinstance(block, Block)
    module, name = block.builder.rsplit(".", 1)
    builder = getattr(importlib.import_module(module), name)
    assert callable(builder) and builder.__module__ == module
    assert block.equation and all(isinstance(line, str) and line
                                  for line in block.equation)
    for kernel in (block.update, block.output, block.array_output):
        if kernel is not None:
            assert "<locals>" not in kernel.__qualname__, kernel
            assert getattr(inspect.getmodule(kernel), kernel.__name__) \
                is kernel
    assert set(block.params) <= set(system.params) | set(case[1])


@pytest.mark.parametrize("case", CASES, ids=ids)
def test_one_time_is_the_kernel_of_plain_numbers(case):
    """python-control's public ``dynamics`` and ``output`` equal the kernel
    called with Python floats in the declared order."""
    system, params, times, x, u = samples(case)
    block = block_of(system)
    for k in range(0, T, 7):
        t = float(times[k])
        args = (([t] if block.time else []) + x[:, k].tolist()
                + u[:, k].tolist() + [params[p] for p in block.params]
                + list(block.constants))
        if block.update is not None:
            expected = np.atleast_1d(block.update(*args))
            assert np.array_equal(system.dynamics(t, x[:, k], u[:, k],
                                                  params), expected)
        if block.output is not None:
            expected = np.atleast_1d(block.output(*args)).ravel()
            assert np.array_equal(system.output(t, x[:, k], u[:, k], params),
                                  expected)
        else:
            assert np.array_equal(system.output(t, x[:, k], u[:, k], params),
                                  x[:, k])


@pytest.mark.parametrize("case", CASES, ids=ids)
def test_many_times_at_once_are_the_one_time_values(case):
    system, params, times, x, u = samples(case)
    block = block_of(system)
    many = block.outputs_at(system, times, x, u, params)
    assert many.shape == (system.noutputs, T)
    one = np.column_stack([system.output(t, x[:, k], u[:, k], params)
                           for k, t in enumerate(times)])
    scale = np.maximum(np.max(np.abs(one), axis=1, keepdims=True), 1.0)
    assert np.all(np.abs(many - one) <= 1e-12 * scale)


def test_vectorized_blocks_are_called_once_for_all_times(monkeypatch):
    """A vectorized block's kernel sees arrays; another is called per time."""
    seen = []
    system = scheduled_coefficient("c0", "c0a", "c0b")
    block = block_of(system)
    kernel = block.output

    def spy(*args):
        seen.append(type(args[0]))
        return kernel(*args)
    object.__setattr__(block, "output", spy)
    try:
        block.outputs_at(system, np.arange(5.0), np.zeros((0, 5)),
                         np.ones((1, 5)), BOUC_WEN)
    finally:
        object.__setattr__(block, "output", kernel)
    assert seen == [np.ndarray]
    assert block_of(force_tracking_controller()).vectorized is False
