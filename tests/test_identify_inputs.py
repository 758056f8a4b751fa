"""Identification from what users have (issue 11): a commanded current held
between samples, a trace that does not start from rest, a fit at one current
written as only what it determined, traces as spreadsheets write them, and
currents outside the damper's rating refused.

Every trace is made independently of the playback it tests: by the flat
equations of ``flat_models`` (through ``test_identify.make_trace``) or by the
project's damper driven by a step source (``mrdamper.blocks.sources.steps``),
never by
``mrdamper.diagrams.recorded``."""

import json

import numpy as np
import pytest

from mrdamper.blocks.sources import (sampled_signals, sampled_steps, steps,
                                     sum_of_sines_excitation)
from mrdamper.diagrams.recorded import driven_damper
from mrdamper.constants.choices import CURRENT_HOLDS
from mrdamper.cli import main
from mrdamper.cli.commands import identify as identify_command
from mrdamper.studies.identification import (Trace, TraceError, identify,
                                             read_trace, simulated_trace)
from mrdamper.studies.identification.fit import _undetermined
from mrdamper.studies.identification.search import INITIAL_STATES
from mrdamper.files.paramfiles import read_params, warn_outside_fit
from mrdamper.engine.runs import DAMPERS
from mrdamper.engine.simulation import Scenario, Solver, simulate
from mrdamper.constants.thesis import CURRENT_MAX_A
from test_identify import (AMPLITUDES, OMEGAS, PHASES, P1, _play,
                           make_trace)


def test_held_playback_holds_each_sample_and_jumps_at_the_next():
    t = np.array([0.0, 0.5, 1.0, 2.0, 3.0])
    i = np.array([1.0, 3.0, 3.0, 0.0, 2.0])
    block = sampled_signals(t, [i], ["i"], held=("i",))
    query = [-1.0, 0.0, 0.25, 0.5, 0.999, 1.5, 2.0, 2.999, 3.0, 7.0]
    expected = [1.0, 1.0, 1.0, 3.0, 3.0, 3.0, 0.0, 0.0, 2.0, 2.0]
    scalar, vector = _play(block, query)
    assert np.allclose(scalar[0], expected, atol=0)
    assert np.allclose(vector[0], expected, atol=0)
    # its jumps are the restarts: where a new value starts, not a ramp
    events = block.block.time_events({}, 3.0)
    assert list(events) == [0.5, 2.0, 3.0]
    assert list(sampled_steps(t, i, held=True)) == [0.5, 2.0, 3.0]


def test_the_command_line_choices_are_the_library_s():
    assert identify_command.INITIAL_STATES == INITIAL_STATES


def stepped_trace(duration=2.0, hold=0.5, levels=(1.0, 4.0, 2.0, 5.0)):
    """The project's Bouc-Wen damper with P1, driven by a step source (the
    current switching every ``hold`` s, on a sample) and the three-sine
    motion, sampled at 1 kHz: samples of t, x, xdot, i, F."""
    diagram = driven_damper(
        DAMPERS["bw"](P1), steps(np.arange(len(levels)) * hold, levels),
        sum_of_sines_excitation(list(AMPLITUDES), list(OMEGAS),
                                list(PHASES)))
    run = simulate(diagram, Scenario(
        "stepped", duration=duration, samples_per_second=1000,
        solver=Solver("LSODA", rtol=1e-10, atol=1e-10, max_step=0.01)))
    out = run.outputs
    return run.time, out["x"], out["xdot"], out["i"], out["F"]


def test_a_stepped_current_is_held_between_samples_so_eta_is_unbiased():
    """The steps of a commanded current start at their samples: held (the
    default), eta comes out as the truth's; joined linearly, every step
    moves half a sample early and eta is biased by about 2 %."""
    t, x, xdot, i, F = stepped_trace()
    eta = {}
    for hold in CURRENT_HOLDS:
        trace = Trace.from_arrays(t, x, i, F, xdot, "stepped",
                                  current_hold=hold)
        fit = identify(trace, "bw", budget_s=60, starts=1, global_points=16,
                       initial_state="rest")
        eta[hold] = fit.params["eta"]
        assert fit.current_hold == hold
        assert fit.as_json()["fit"]["current_hold"] == hold
    assert eta["zoh"] == pytest.approx(P1["eta"], rel=1e-4)
    assert abs(eta["linear"] / P1["eta"] - 1) > 0.01


def cut(data, start):
    """The samples of ``data`` from index ``start`` on, as a Trace."""
    return Trace.from_arrays(*(data[k][start:] for k in ("t", "x", "i", "F",
                                                         "xdot")), "cut")


def test_a_trace_cut_from_a_running_test_has_its_initial_state_estimated():
    """A flat-equation trace from rest, with its first second cut off: the
    state at the new first sample (u = 2 A, z saturated) is not rest. A fit
    from rest misses by newtons; the default estimates u0 and z0, says so,
    and recovers P1."""
    data = make_trace("bw", P1, duration=2.0)
    trace = cut(data, 600)
    # the truth itself, from rest at the cut, misses by newtons
    signals = {"t": trace.t, "x": trace.x, "xdot": trace.xdot, "i": trace.i}
    from_rest = simulated_trace("bw", signals, P1).F - trace.F
    assert np.sqrt(np.mean(from_rest ** 2)) > 1.0
    fit = identify(trace, "bw", budget_s=60, starts=1, global_points=16)
    assert fit.rms_error_N < 1e-3
    assert any("does not start from rest" in w for w in fit.warnings)
    assert fit.initial_state["u0"] == pytest.approx(data["i"][599], abs=1e-3)
    assert abs(fit.initial_state["z0/z_max"]) > 0.5
    for name in ("eta", "c0a", "c0b", "k0a", "k0b"):
        assert fit.params[name] == pytest.approx(P1[name], rel=1e-3), name
    assert fit.as_json()["fit"]["initial_state"]["u0"] == pytest.approx(
        fit.initial_state["u0"])


def test_a_fit_at_zero_current_writes_only_what_it_determined(tmp_path):
    """At 0 A the slopes and eta have no effect: the file leaves them out
    (read back, they are Table 3.1's, not 0), records the currents it was
    fitted on, and a run at 2 A is warned of. x0, fitted though the offset
    it gives is not determined, is written: the file's model is the
    fit's."""
    data = make_trace("bw", P1, duration=1.5, levels=[0.0])
    trace = Trace.from_arrays(data["t"], data["x"], data["i"], data["F"],
                              data["xdot"], "zero")
    fit = identify(trace, "bw", budget_s=60, starts=1, global_points=8,
                   initial_state="rest")
    path = tmp_path / "fit.json"
    path.write_text(json.dumps(fit.as_json()))
    model, params = read_params(path)
    assert model == "bw"
    assert not {"alpha_b", "c0b", "k0b", "eta", "n"} & set(params)
    assert {"alpha_a", "c0a", "k0a", "A", "x0"} <= set(params)
    assert params["x0"] == fit.params["x0"]
    assert json.loads(path.read_text())["fit"]["currents_A"] == [0.0, 0.0]
    lines = []
    assert warn_outside_fit(path, 0.0, warn=lines.append) == []
    assert warn_outside_fit(path, [0.0, 2.0], warn=lines.append) == lines
    assert len(lines) == 1 and str(path) in lines[0] and "2 A" in lines[0]
    assert "0 A" in lines[0]
    # a file written by hand has no fitted range: nothing to warn of
    assert warn_outside_fit({"model": "bw", "params": {}}, 5.0) == []


def test_a_zero_value_is_not_called_10_percent_of_itself():
    zero = _undetermined("k0b", 0.0, 36.8)
    assert "% of the value" not in zero and "bound 0" in zero
    assert "10 % of the value" in _undetermined("c0b", 50.0, 8.0)
    assert "does not depend on it" in _undetermined("k0a", 1.0, np.inf)


def spreadsheet(path, header, rows, sep=";", decimal=",", bom=True):
    text = sep.join(header) + "\n" + "\n".join(
        sep.join(f"{v:.9f}".replace(".", decimal) for v in row)
        for row in rows) + "\n"
    path.write_bytes(("\ufeff" if bom else "").encode() + text.encode())


def test_a_spreadsheet_trace_is_read(tmp_path):
    """Excel's UTF-8 with a byte-order mark, ';' separators, decimal
    commas, units in the headers and a few microseconds of sampling
    jitter: read as the arrays written, on their recorded times."""
    rng = np.random.default_rng(3)
    t = np.arange(200) / 1000.0 + rng.uniform(-4e-6, 4e-6, 200)
    x, F = 0.01 * np.sin(6 * t), 50.0 * np.cos(6 * t)
    i = np.where(t < 0.1, 0.0, 2.5)
    path = tmp_path / "excel.csv"
    spreadsheet(path, ["t [s]", "x (mm)", "i [A]", "F (N)"],
                np.column_stack([t, 1e3 * x, i, F]))
    trace = read_trace(path)
    np.testing.assert_allclose(trace.t, t, atol=1e-9)
    np.testing.assert_allclose(trace.x, x, atol=1e-9)
    np.testing.assert_allclose(trace.F, F, atol=1e-8)
    np.testing.assert_array_equal(trace.i, i)
    # the fit's runs report on the recorded times themselves
    np.testing.assert_array_equal(trace.scenario().times(),
                                  trace.t - trace.t[0])


def test_simulate_s_own_output_is_read_with_the_column_named(tmp_path,
                                                            capsys):
    """simulate's CSV (t,x,xdot,u,z,F, no i): the message says which
    option to use; --current-column u and --current A both read it."""
    t = np.arange(100) / 1000.0
    rows = np.column_stack([t, np.sin(t), np.cos(t), 1 - np.exp(-t),
                            0 * t, 3 * t])
    path = tmp_path / "run.csv"
    np.savetxt(path, rows, delimiter=",", header="t,x,xdot,u,z,F",
               comments="")
    with pytest.raises(TraceError) as err:
        read_trace(path)
    assert "missing column 'i'" in str(err.value)
    assert "--current-column" in str(err.value) and "--current " in str(
        err.value)
    np.testing.assert_allclose(read_trace(path, current_column="u").i,
                               1 - np.exp(-t))
    np.testing.assert_array_equal(read_trace(path, current=2.0).i, 2.0)
    out = tmp_path / "fit.json"
    assert main(["identify", "--model", "bw", "--csv", str(path), "--out",
                 str(out)]) == 2
    line = capsys.readouterr().err.strip()
    assert len(line.splitlines()) == 1 and "--current-column" in line
    assert not out.exists()


@pytest.mark.parametrize("value, unit", [("-0.5", ""), ("5.5", ""),
                                         ("6000", "mA")])
def test_a_current_outside_the_rating_is_refused(tmp_path, capsys, value,
                                                 unit):
    t = np.arange(100) / 1000.0
    head = "i" + (f" [{unit}]" if unit else "")
    lines = [f"t,x,{head},F"] + [f"{s:.3f},{np.sin(s):.6f},1,{s:.3f}"
                                 for s in t]
    lines[8] = lines[8].replace(",1,", f",{value},")
    path, out = tmp_path / "bad.csv", tmp_path / "fit.json"
    path.write_text("\n".join(lines) + "\n")
    assert main(["identify", "--model", "bw", "--csv", str(path), "--out",
                 str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    for word in (str(path), "row 8 (line 9)", "column 'i'",
                 f"0 to {CURRENT_MAX_A:g} A"):
        assert word in err, (word, err)
    assert not out.exists()
    with pytest.raises(SystemExit) as exit_:
        main(["identify", "--model", "bw", "--csv", str(path), "--current",
              "7"])
    assert exit_.value.code == 2
    assert "argument --current" in capsys.readouterr().err
    with pytest.raises(TraceError, match="outside the damper's rated"):
        Trace.from_arrays(t, np.sin(t), np.full_like(t, -1.0), t)
