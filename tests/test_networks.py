"""The neural-network damper (mrdamper.blocks.networks,
mrdamper.diagrams.network,
mrdamper.studies.networks): its forward pass against scikit-learn's own
prediction, its lags against the first-order step response, and a network
trained on a simulated record that never reads the force it predicts."""

import warnings
from dataclasses import replace

import numpy as np
import pytest

from mrdamper.blocks.networks import FEATURES, network
from mrdamper.studies import networks


def fitted_regressor(seed=0):
    """A small scikit-learn network fitted to random data."""
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.neural_network import MLPRegressor
    rng = np.random.default_rng(seed)
    inputs = rng.normal(size=(200, len(FEATURES)))
    target = np.sin(inputs[:, 0]) + inputs[:, 1] * inputs[:, 2]
    regressor = MLPRegressor(hidden_layer_sizes=(5, 4), activation="tanh", solver="lbfgs",
                             max_iter=50, random_state=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        regressor.fit(inputs, target)
    return regressor, rng


def test_the_forward_pass_is_scikit_learns_prediction():
    regressor, rng = fitted_regressor()
    centre, scale = rng.normal(size=len(FEATURES)), rng.uniform(
        0.5, 2.0, len(FEATURES))
    weights = networks.from_regressor(regressor, centre, scale, 120.0, 35.0)
    block = network(weights)
    raw = rng.normal(size=(50, len(FEATURES))) * 3
    expected = 120.0 + 35.0 * regressor.predict((raw - centre) / scale)
    many = block.block.outputs_at(block, np.zeros(50), np.zeros((0, 50)),
                                  raw.T, {})[0]
    one = [block.block.output(*row, *block.block.constants) for row in raw]
    assert np.allclose(many, expected, rtol=1e-12, atol=1e-9)
    assert np.allclose(one, expected, rtol=1e-12, atol=1e-9)


def step_record(duration=0.3, rate=2000.0):
    """A record with the command stepping 0 -> 2 V at 0.1 s and a still
    piston (x = xdot = 0), force 0."""
    from mrdamper.files.measured import Measured
    t = np.arange(int(duration * rate) + 1) / rate
    command = np.where(t >= 0.1, 2.0, 0.0)
    zero = np.zeros_like(t)
    return Measured(t, zero, zero, command, "V", zero, np.ones_like(
        t, dtype=bool), "step", rate)


@pytest.mark.parametrize("backend", ["python", "compiled"])
def test_the_command_lags_follow_the_step_response(backend):
    """The command held between samples (a true step) through each lag:
    2 (1 - exp(-t / tau)) after it."""
    record = step_record()
    response = networks.run(networks.untrained(), record, backend,
                            hold="zoh")
    after = np.clip(record.t - 0.1, 0.0, None)
    for k, tau in enumerate(networks.COMMAND_LAGS_S, start=1):
        expected = np.where(record.t >= 0.1, 2.0 * (1 - np.exp(-after / tau)),
                            0.0)
        assert np.max(np.abs(response.outputs[f"i_lag{k}"] - expected)) \
            < 1e-7, tau


def test_a_network_learns_a_simulated_damper_from_its_inputs():
    """A record made by the Bouc-Wen model (Table 3.1, driven by a noisy
    stroke and a switching command): the network trained on its first
    part predicts the rest well below the force's spread (an untrained
    network's NRMSE is 1), and a
    scrambled force in the predicted part changes nothing it computes."""
    from mrdamper.files.measured import Measured
    from mrdamper.constants.thesis import BOUC_WEN
    from mrdamper.studies.validation import model_force, validate
    rate = 1000.0
    t = np.arange(6001) / rate
    rng = np.random.default_rng(4)
    x = 0.01 * np.sin(2 * np.pi * 1.3 * t) + 0.004 * np.sin(
        2 * np.pi * 4.1 * t + 1.0)
    xdot = 0.01 * 2 * np.pi * 1.3 * np.cos(2 * np.pi * 1.3 * t) + \
        0.004 * 2 * np.pi * 4.1 * np.cos(2 * np.pi * 4.1 * t + 1.0)
    command = np.repeat(rng.choice([0.0, 2.0], len(t) // 500 + 1), 500)[
        :len(t)]
    valid = np.ones_like(t, dtype=bool)
    record = Measured(t, x, xdot, command, "A", np.zeros_like(t), valid,
                      "simulated bw", rate)
    force = model_force("bw", dict(BOUC_WEN), record, backend="compiled")
    record = replace(record, F=force)
    training = record.window(None, 4.0)
    trained, info = networks.train(training, hidden=(8, 8),
                                   backend="compiled", max_iterations=300)
    assert info["samples"] == training.valid.sum()
    found, = validate("nn", trained, record, [(4.5, None)],
                      backend="compiled")
    assert found.score.nrmse < 0.5, found.score
    scrambled = replace(record, F=rng.permutation(record.F))
    again, = validate("nn", trained, scrambled, [(4.5, None)],
                      backend="compiled")
    assert np.array_equal(again.force, found.force)
