"""Identification of the models of the Chapter 2 review and of the
offsets: known parameter sets (not the defaults) recovered from noisy
traces simulated by the project's diagram, the force offset with them;
the command's unit carried into the parameter file and read back."""

import json

import numpy as np
import pytest

from mrdamper.constants.zoo import DEFAULTS
from mrdamper.files.paramfiles import command_unit, read_params
from mrdamper.studies.identification import identify, simulated_trace
from mrdamper.studies.identification.excitation import rich_excitation

#: A 3 s excitation at 500 Hz, commands 0 to 2 (a driver's volts).
SIGNALS = rich_excitation(duration=3.0, rate=500, seed=4,
                          amplitudes_m=(0.01, 0.004, 0.001),
                          frequencies_hz=(0.7, 2.3, 5.1),
                          levels_A=(0.0, 0.5, 1.0, 1.5, 2.0), hold_s=0.3)
NOISE_N = 2.0

#: Known sets, away from the defaults; f0 the offset to recover.
TRUE = {
    "bingham": {"fca": 80.0, "fcb": 240.0, "c0a": 1500.0, "c0b": 700.0,
                "f0": -60.0, "eta": 120.0},
    "biviscous": {"c_pra": 1.5e4, "c_prb": 2.0e4, "c_poa": 1200.0,
                  "c_pob": 800.0, "vy": 0.015, "f0": -60.0, "eta": 120.0},
    "hysteretic_biviscous": {"c_pra": 1.5e4, "c_prb": 2.0e4,
                             "c_poa": 1200.0, "c_pob": 800.0, "vy": 0.015,
                             "vd": 0.004, "f0": -60.0, "eta": 120.0},
    "tanh": {"ca": 1500.0, "cb": 700.0, "k": 800.0, "alpha_a": 90.0,
             "alpha_b": 260.0, "tanh_beta": 60.0, "tanh_delta": 0.3,
             "f0": -60.0, "eta": 120.0},
}


def trace_of(model, params):
    return simulated_trace(model, SIGNALS, {**DEFAULTS[model], **params},
                           noise_N=NOISE_N, seed=2, backend="python")


@pytest.mark.parametrize("model", list(TRUE))
def test_known_parameters_are_recovered(model):
    truth = TRUE[model]
    fit = identify(trace_of(model, truth), model, budget_s=120, workers=1,
                   backend="python")
    assert fit.rms_error_N == pytest.approx(NOISE_N, rel=0.1)
    for name, value in truth.items():
        error = abs(fit.params[name] - value)
        assert error <= 5 * fit.std[name] + 1e-9, (name, fit.params[name])
        assert error <= 0.05 * abs(value), (name, fit.params[name])
    if model == "tanh":
        x0 = fit.invariants["x0 = -f0/k"]
        assert x0 == pytest.approx(-truth["f0"] / truth["k"], rel=0.05)


def test_polynomial_reproduces_its_force_and_offset():
    """28 coefficients: the fit reproduces the noise-free force to the
    noise, and the offset f0 is within its standard errors."""
    truth = {**DEFAULTS["polynomial"], "p1a": 1800.0, "p1b": 600.0,
             "p3a": -4.0e4, "q0a": 90.0, "q0b": 250.0, "q1a": 300.0,
             "f0": -60.0, "eta": 120.0}
    trace = trace_of("polynomial", truth)
    clean = simulated_trace("polynomial", SIGNALS, truth, backend="python")
    fit = identify(trace, "polynomial", budget_s=120, workers=1,
                   backend="python")
    again = simulated_trace("polynomial", SIGNALS, fit.params,
                            backend="python")
    assert np.sqrt(np.mean((again.F - clean.F) ** 2)) < 0.5 * NOISE_N
    assert abs(fit.params["f0"] - truth["f0"]) <= 5 * fit.std["f0"]
    assert fit.params["eta"] == pytest.approx(120.0, rel=0.05)


def test_bouc_wen_offset_is_recovered():
    """The Bouc-Wen model with its spring rest position away from 0:
    x0 searched (with the stiffness affine in the command, the offset
    k0(u) x0 depends on it) and f0 = -k0a x0 reported."""
    truth = {"alpha_a": 60.0, "alpha_b": 35.0, "c0a": 300.0, "c0b": 90.0,
             "k0a": 800.0, "k0b": 250.0, "x0": -0.05, "gamma": 300.0,
             "beta": 120.0, "A": 900.0, "n": 2.0, "eta": 45.0}
    signals = rich_excitation(duration=4.0, rate=500, seed=5,
                              amplitudes_m=(0.015, 0.006, 0.002),
                              frequencies_hz=(0.5, 1.7, 3.1),
                              levels_A=(0.0, 1.0, 2.0, 3.0), hold_s=0.4)
    trace = simulated_trace("bw", signals, truth, noise_N=0.5, seed=3,
                            backend="compiled")
    fit = identify(trace, "bw", budget_s=120, backend="compiled",
                   scale_A=truth["A"])
    assert abs(fit.params["x0"] - truth["x0"]) <= max(4 * fit.std["x0"],
                                                      1e-4)
    assert fit.params["x0"] == pytest.approx(truth["x0"], rel=0.02)
    assert fit.invariants["f0 = -k0a*x0"] == pytest.approx(
        -truth["k0a"] * truth["x0"], rel=0.03)
    assert "x0" in fit.written()


def test_the_command_unit_goes_into_the_file_and_back(tmp_path):
    truth = TRUE["bingham"]
    trace = trace_of("bingham", truth)
    from dataclasses import replace
    fit = identify(replace(trace, command_unit="V"), "bingham", budget_s=60,
                   workers=1, backend="python")
    assert any("driver voltage (V)" in line for line in fit.summary())
    assert any("N/V" in line for line in fit.summary())
    path = tmp_path / "fit.json"
    path.write_text(json.dumps(fit.as_json()))
    assert json.loads(path.read_text())["command"] == "V"
    assert command_unit(path) == "V"
    model, params = read_params(path)
    assert model == "bingham"
    assert params["fcb"] == pytest.approx(truth["fcb"], rel=0.05)
    data = fit.as_json()
    data["command"] = "mA"
    path.write_text(json.dumps(data))
    with pytest.raises(Exception, match="'command'"):
        read_params(path)
    del data["command"]
    assert command_unit(data) == "A"
