"""Parameter identification (``mrdamper identify``): the playback of
recorded signals, recovery of known parameter sets that are not Table 3.1's
from traces made by the independent flat equations of ``flat_models``, the
command line's handling of bad CSV and parameter files, and the JSON round
trip through ``mrdamper simulate --params``."""

import numpy as np
import pytest

from mrdamper.blocks.sources import (sampled_reversals, sampled_signals,
                                     sampled_steps)
from mrdamper.diagrams.recorded import recorded_damper
from flat_models import flat_force
from mrdamper.files.recordings import Recording
from mrdamper.engine.runs import DAMPERS
from mrdamper.engine.simulation import Scenario, discontinuities, simulate


# -- playback of recorded signals --------------------------------------------

def _play(block, times):
    """The block's outputs at ``times``, one scalar call each (as a solver
    makes them) and one vectorised call."""
    none = np.zeros(0)
    scalar = np.array([block.output(t, none, none) for t in times]).T
    many = np.zeros((0, len(times)))
    vector = block.block.outputs_at(block, times, many, many, {})
    return scalar, vector


def test_linear_playback_joins_the_samples_and_holds_the_ends():
    t = np.array([0.0, 0.5, 1.0, 2.0, 3.0])
    v = np.array([1.0, 3.0, -1.0, 0.0, 2.0])
    block = sampled_signals(t, [v], ["i"])
    query = [-1.0, 0.0, 0.25, 0.5, 0.75, 1.5, 2.999, 3.0, 7.0]
    expected = [1.0, 1.0, 2.0, 3.0, 1.0, -0.5, 1.998, 2.0, 2.0]
    scalar, vector = _play(block, query)
    assert np.allclose(scalar[0], expected, atol=1e-12)
    assert np.allclose(vector[0], expected, atol=1e-12)


def test_cubic_playback_reproduces_a_cubic_exactly():
    t = np.linspace(0.0, 2.0, 21)
    cubic = lambda s: 1.0 - 2.0 * s + 0.5 * s ** 2 + 0.3 * s ** 3
    block = sampled_signals(t, [cubic(t), 4.0 * np.ones_like(t)],
                            ["x", "i"], cubic=("x",))
    query = np.linspace(0.0, 2.0, 137)
    scalar, vector = _play(block, query)
    for out in (scalar, vector):
        assert np.allclose(out[0], cubic(query), rtol=0, atol=1e-12)
        assert np.allclose(out[1], 4.0, rtol=0, atol=1e-12)
    assert block.output_labels == ["x", "i"]


def test_reversals_are_the_zeros_of_the_played_velocity():
    t = np.linspace(0.0, 10.0, 10001)
    v = np.cos(1.3 * t)
    analytic = (np.pi / 2 + np.pi * np.arange(5)) / 1.3
    analytic = analytic[analytic < 10.0]
    assert np.allclose(sampled_reversals(t, v, cubic=True), analytic,
                       atol=1e-9)
    linear = sampled_reversals(t, v)
    assert np.allclose(linear, analytic, atol=1e-6)
    # the linear interpolant is exactly zero there
    assert np.allclose(np.interp(linear, t, v), 0.0, atol=1e-15)


@pytest.mark.parametrize("seed", range(4))
def test_the_roots_solved_where_they_can_be_are_scipys(seed):
    """:func:`spline_roots` against SciPy's ``roots`` of the whole
    spline: a noisy recorded-like velocity (a random walk on a slow
    sine, some samples exactly on the level) at levels across its range,
    at a sample's own value, and where it stays flat (no roots)."""
    from scipy.interpolate import CubicSpline
    from mrdamper.blocks.sources import spline_roots
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0.0, 5.0, 3000))
    v = np.sin(2.0 * t) + np.cumsum(rng.normal(0.0, 0.01, t.size))
    v[rng.integers(0, t.size, 50)] = 0.25
    v[:200] = 0.7                       # flat: the level 0.7 there
    for level in [*rng.uniform(v.min(), v.max(), 10), v[1234], 0.25, 0.7,
                  v.max() + 1.0]:
        spline = CubicSpline(t, v - level)
        expected = spline.roots(extrapolate=False)
        found = spline_roots(spline)
        assert np.array_equal(np.unique(found),
                              np.unique(expected[np.isfinite(expected)]))


def test_steps_are_the_kinks_of_a_stepped_current_only():
    t = np.arange(0, 101) / 100.0
    i = np.where(t < 0.305, 0.0, 2.0)
    assert list(sampled_steps(t, i)) == [0.30, 0.31]
    fine = np.arange(0, 1001) / 1000.0      # 1000 samples a period
    assert len(sampled_steps(fine, 2.5 + 2.5 * np.sin(2 * np.pi * fine))) == 0
    assert len(sampled_steps(t, np.full_like(t, 3.0))) == 0


@pytest.mark.parametrize("model", ["bw", "mbw"])
def test_recorded_damper_matches_the_flat_equations(model):
    """Samples of x = X sin(omega t) played into the damper give the force
    the flat equations give for the sine itself."""
    X, omega, current, duration = 0.02, 7.0, 2.0, 3.0
    t = np.linspace(0.0, duration, 3001)
    diagram = recorded_damper(DAMPERS[model](), Recording(t, {
        "i": np.full_like(t, current), "x": X * np.sin(omega * t),
        "xdot": X * omega * np.cos(omega * t)}))
    scenario = Scenario("recorded", duration=duration,
                        samples_per_second=1000)
    # the Bouc-Wen hysteresis is fed the played velocity, whose zeros the
    # playback declares; the modified model's is fed xdot - ydot, located
    found = discontinuities(diagram, scenario)
    if model == "bw":
        reversals = sampled_reversals(t, X * omega * np.cos(omega * t),
                                      cubic=True)
        np.testing.assert_array_equal(found.times, reversals)
        assert found.crossings == ()
    else:
        assert len(found.times) == 0
        assert [c.signal for c in found.crossings] == ["xdot_rel"]
    response = simulate(diagram, scenario)
    reference = flat_force(model, current, X, omega, t)
    assert np.allclose(response.outputs["F"], reference, rtol=0,
                       atol=1e-5 * np.abs(reference).max())
    assert np.allclose(response.outputs["x"], X * np.sin(omega * t),
                       atol=1e-12)


# -- traces from known parameter sets (not Table 3.1), by the flat equations --

import json
import subprocess
import sys

from scipy.optimize import brentq

from flat_models import flat_driven_force
from mrdamper.cli import main
from mrdamper.studies.identification import Trace, identify
from mrdamper.constants.thesis import TABLE_3_1

#: Two Bouc-Wen sets and a modified Bouc-Wen set, each far from Table 3.1's
#: column and from each other (P2 has beta > gamma; every coefficient moves
#: the force by a few N at least, so every one is identifiable).
P1 = dict(alpha_a=60.0, alpha_b=35.0, c0a=300.0, c0b=90.0, k0a=800.0,
          k0b=250.0, x0=0.0, gamma=300.0, beta=120.0, A=900.0, n=2.0,
          eta=45.0)
P2 = dict(alpha_a=15.0, alpha_b=45.0, c0a=150.0, c0b=200.0, k0a=300.0,
          k0b=500.0, x0=0.0, gamma=80.0, beta=200.0, A=3000.0, n=2.0,
          eta=150.0)
P3 = dict(alpha_a=80.0, alpha_b=60.0, c0a=200.0, c0b=150.0, c1a=3000.0,
          c1b=2500.0, k0=400.0, k1=300.0, x0=0.0, gamma=250.0, beta=150.0,
          A=700.0, n=2.0, eta=60.0)

#: The excitation: three sines in x (m, Hz, rad) and a current stepped
#: through these levels (A), each held 0.4 s, sampled at 1 kHz.
AMPLITUDES = np.array([0.015, 0.006, 0.002])
OMEGAS = 2 * np.pi * np.array([0.5, 1.7, 3.1])
PHASES = np.array([0.3, 1.1, 2.0])
LEVELS = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 0.5, 2.5, 4.5, 1.5, 3.5]
RATE = 1000


def motion(t):
    return (float(np.sum(AMPLITUDES * np.sin(OMEGAS * t + PHASES))),
            float(np.sum(AMPLITUDES * OMEGAS * np.cos(OMEGAS * t + PHASES))))


def held(t, i):
    """The current ``i`` sampled at ``t``, held from each sample to the
    next (as a DAC holds a command): a function of time."""
    return lambda s: i[max(np.searchsorted(t, s, side="right") - 1, 0)]


def make_trace(model, params, duration, noise=0.0, seed=0, levels=LEVELS):
    """Samples of t, x, xdot, i and the flat equations' force (plus white
    noise of ``noise`` N RMS). Between samples the current is held, as a
    commanded current is (and as identify plays it back by default)."""
    t = np.arange(int(round(duration * RATE)) + 1) / RATE
    x, v = np.array([motion(s) for s in t]).T
    i = np.array([levels[int(k * 1000 // (400 * RATE)) % len(levels)]
                  for k in range(len(t))], dtype=float)
    reversals = [brentq(lambda s: motion(s)[1], t[k], t[k + 1], xtol=1e-14)
                 for k in np.flatnonzero(v[:-1] * v[1:] < 0)]
    jumps = np.flatnonzero(np.diff(i) != 0)
    cuts = np.concatenate([reversals, t[jumps + 1]])
    F = flat_driven_force(model, t, motion, held(t, i), cuts, params)
    F = F + np.random.default_rng(seed).normal(0.0, noise, len(t))
    return {"t": t, "x": x, "xdot": v, "i": i, "F": F}


def truth_invariants(p):
    """The scale-free combinations, written out from the true set."""
    z_max = (p["A"] / (p["beta"] + p["gamma"])) ** (1 / p["n"])
    return {"alpha_a*z_max": p["alpha_a"] * z_max,
            "alpha_b*z_max": p["alpha_b"] * z_max,
            "alpha_a*A": p["alpha_a"] * p["A"],
            "alpha_b*A": p["alpha_b"] * p["A"],
            "beta/gamma": p["beta"] / p["gamma"],
            "A^(n-1)*(beta+gamma)": p["A"] ** (p["n"] - 1) * (p["beta"]
                                                              + p["gamma"])}


#: Parameters that do not depend on the scale of z, by model.
SCALE_FREE = {"bw": ["c0a", "c0b", "k0a", "k0b", "eta"],
              "mbw": ["c0a", "c0b", "c1a", "c1b", "k0", "k1", "eta"]}


def assert_recovered(fit, truth, model, rel):
    """Every invariant combination and scale-free parameter within ``rel``
    of the truth, and the rescaled alpha, beta, gamma too."""
    expected = truth_invariants(truth)
    for name, value in expected.items():
        assert fit.invariants[name] == pytest.approx(value, rel=rel), name
    for name in SCALE_FREE[model]:
        assert fit.params[name] == pytest.approx(truth[name], rel=rel), name
    # Rescaled to the truth's A (z -> s z), the representative is the truth.
    s = truth["A"] / fit.params["A"]
    for name in ("alpha_a", "alpha_b"):
        assert fit.params[name] / s == pytest.approx(truth[name], rel=rel)
    for name in ("beta", "gamma"):
        assert fit.params[name] * s ** (1 - truth["n"]) == pytest.approx(
            truth[name], rel=rel)


def write_trace_csv(path, data, columns=("t", "x", "i", "F")):
    np.savetxt(path, np.column_stack([data[c] for c in columns]),
               delimiter=",", header=",".join(columns), comments="",
               fmt="%.12g")


def test_bw_noise_free_through_the_command_line(tmp_path):
    """identify --out on a noise-free trace of P1: every invariant and
    scale-free parameter within 2 %, A held at Table 3.1's value, no
    warning; the JSON simulates (simulate --params) to the true force."""
    data = make_trace("bw", P1, duration=6.0)
    csv_path, out = tmp_path / "p1.csv", tmp_path / "p1.json"
    write_trace_csv(csv_path, data)
    done = subprocess.run(
        [sys.executable, "-m", "mrdamper.cli", "identify", "--model", "bw",
         "--csv", str(csv_path), "--out", str(out), "--budget", "240"],
        capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "identify bw: global stage" in done.stderr      # progress
    assert "RMS error of the fit" in done.stdout
    assert "warnings: none" in done.stdout
    saved = json.loads(out.read_text())
    assert saved["model"] == "bw"
    # everything fitted, and A (the scale): not n, which is held; x0 too,
    # though the trace has no offset for it to give, since the fit ran
    # with it
    assert set(saved["params"]) == set(TABLE_3_1["bw"]) - {"n"}
    assert saved["params"]["A"] == TABLE_3_1["bw"]["A"]
    assert saved["fit"]["currents_A"] == [0.0, 5.0]
    assert saved["fit"]["current_hold"] == "zoh"
    assert "held between samples (zero-order hold)" in done.stdout
    assert "A is held at" in saved["fit"]["scale"]
    z_max = np.sqrt(saved["params"]["A"] / (saved["params"]["beta"]
                                            + saved["params"]["gamma"]))
    fitted = {**saved["params"]}
    expected = truth_invariants(P1)
    assert fitted["alpha_a"] * z_max == pytest.approx(
        expected["alpha_a*z_max"], rel=0.02)
    assert fitted["alpha_b"] * fitted["A"] == pytest.approx(
        expected["alpha_b*A"], rel=0.02)
    assert fitted["beta"] / fitted["gamma"] == pytest.approx(
        expected["beta/gamma"], rel=0.02)
    assert fitted["A"] * (fitted["beta"] + fitted["gamma"]) == pytest.approx(
        expected["A^(n-1)*(beta+gamma)"], rel=0.02)
    for name in SCALE_FREE["bw"]:
        assert fitted[name] == pytest.approx(P1[name], rel=0.02), name
    for name, value in saved["fit"]["invariants"].items():
        if name.startswith("f0"):
            # the trace has no offset (x0 = 0): the fitted one is nil
            assert abs(value) < 1e-2, (name, value)
            continue
        assert value == pytest.approx(expected[name], rel=0.02), name

    # The fitted set, rescaled, gives the true force under another motion.
    run = tmp_path / "run.csv"
    assert main(["simulate", "--params", str(out), "--current", "1.5",
                 "--amplitude", "0.02", "--omega", "5", "--duration", "2",
                 "--csv", str(run)]) == 0
    simulated = np.loadtxt(run, delimiter=",", skiprows=1)
    reference = flat_force("bw", 1.5, 0.02, 5.0, simulated[:, 0], P1)
    assert np.allclose(simulated[:, -1], reference, rtol=0,
                       atol=2e-3 * np.abs(reference).max())


def test_bw_with_noise_is_within_its_confidence():
    """P2 with 0.5 N of white noise: the RMS error is the noise's, and
    every invariant and scale-free parameter is within four standard errors
    (and 3 %) of the truth."""
    noise = 0.5
    data = make_trace("bw", P2, duration=6.0, noise=noise, seed=7)
    trace = Trace.from_arrays(data["t"], data["x"], data["i"], data["F"],
                              data["xdot"], "p2")
    fit = identify(trace, "bw", budget_s=240)
    assert fit.rms_error_N == pytest.approx(noise, rel=0.05)
    assert fit.warnings == []
    expected = truth_invariants(P2)
    for name, value in expected.items():
        error = abs(fit.invariants[name] - value)
        assert error <= 4 * fit.invariants_std[name], name
        assert error <= 0.03 * abs(value), name
    for name in SCALE_FREE["bw"]:
        error = abs(fit.params[name] - P2[name])
        assert error <= 4 * fit.std[name], name
        assert error <= 0.03 * abs(P2[name]), name


def test_mbw_noise_free(monkeypatch):
    """P3, noise-free: every invariant and scale-free parameter of the
    modified model within 2 % from a cold start (on the compiled backend,
    for the suite's time)."""
    monkeypatch.setenv("MRDAMPER_BACKEND", "compiled")
    data = make_trace("mbw", P3, duration=5.0)
    trace = Trace.from_arrays(data["t"], data["x"], data["i"], data["F"],
                              data["xdot"], "p3")
    fit = identify(trace, "mbw", budget_s=400, scale_A=P3["A"])
    assert fit.params["A"] == P3["A"]
    assert_recovered(fit, P3, "mbw", rel=0.02)
    assert fit.warnings == []
    assert fit.rms_error_N < 1e-3 * fit.rms_force_N


def test_fit_n(monkeypatch):
    """With --fit-n the exponent is fitted too: P1 with n = 1.5 (on the
    compiled backend, for the suite's time)."""
    monkeypatch.setenv("MRDAMPER_BACKEND", "compiled")
    truth = {**P1, "n": 1.5}
    data = make_trace("bw", truth, duration=4.0)
    trace = Trace.from_arrays(data["t"], data["x"], data["i"], data["F"],
                              data["xdot"], "n")
    fit = identify(trace, "bw", fit_n=True, budget_s=240, starts=1,
                   global_points=32)
    assert "n" in fit.fitted
    assert fit.params["n"] == pytest.approx(1.5, rel=0.02)
    assert_recovered(fit, truth, "bw", rel=0.02)


def test_one_constant_current_determines_the_coefficients_at_it():
    """At 2 A throughout, only the start-up transient of the current filter
    separates alpha_a from alpha_b (c0a from c0b, k0a from k0b): a warning
    says so, and the coefficients at 2 A are reported and recovered."""
    data = make_trace("bw", P1, duration=3.0, levels=[2.0])
    trace = Trace.from_arrays(data["t"], data["x"], data["i"], data["F"],
                              data["xdot"], "constant")
    fit = identify(trace, "bw", budget_s=240, starts=1)
    assert any("alpha_a + alpha_b * 2" in w and "2 A throughout" in w
               for w in fit.warnings), fit.warnings
    expected = truth_invariants(P1)
    assert fit.invariants["(alpha_a+alpha_b*2)*z_max"] == pytest.approx(
        expected["alpha_a*z_max"] + 2 * expected["alpha_b*z_max"], rel=0.02)
    for offset, slope in (("c0a", "c0b"), ("k0a", "k0b")):
        assert fit.invariants[f"{offset}+{slope}*2"] == pytest.approx(
            P1[offset] + 2 * P1[slope], rel=0.02)


def test_zero_current_holds_the_slopes_and_eta():
    data = make_trace("bw", P1, duration=2.0, levels=[0.0])
    trace = Trace.from_arrays(data["t"], data["x"], data["i"], data["F"],
                              data["xdot"], "zero")
    fit = identify(trace, "bw", budget_s=240, starts=1, global_points=8)
    assert {"alpha_b", "c0b", "k0b", "eta"} <= set(fit.held)
    assert fit.params["alpha_b"] == fit.params["c0b"] == 0.0
    assert fit.params["eta"] == TABLE_3_1["bw"]["eta"]
    assert any("current is 0 throughout" in w for w in fit.warnings)
    assert fit.invariants["alpha_a*z_max"] == pytest.approx(
        truth_invariants(P1)["alpha_a*z_max"], rel=0.02)
    assert fit.params["c0a"] == pytest.approx(P1["c0a"], rel=0.02)


def test_the_budget_bounds_the_run_time():
    data = make_trace("bw", P2, duration=3.0)
    trace = Trace.from_arrays(data["t"], data["x"], data["i"], data["F"],
                              data["xdot"], "budget")
    lines = []
    fit = identify(trace, "bw", budget_s=1.0, progress=lines.append)
    assert not fit.converged
    assert any("budget" in w for w in fit.warnings)
    assert any("stopped by the budget" in line for line in lines)
    assert fit.elapsed_s < 6.0


def test_the_budget_counts_from_after_compilation(monkeypatch):
    """The diagrams' compilation (stood in for by 3 s of sleep) is done
    before the budget's clock starts: a 2 s budget still runs the global
    stage's first starts and the local fit, and says what it was given."""
    import time
    from mrdamper.studies.identification import search
    monkeypatch.setattr(search, "_compile",
                        lambda problem: time.sleep(3.0) or 3.0)
    data = make_trace("bw", P2, duration=3.0)
    trace = Trace.from_arrays(data["t"], data["x"], data["i"], data["F"],
                              data["xdot"], "budget")
    lines = []
    fit = identify(trace, "bw", budget_s=2.0, progress=lines.append,
                   workers=1)
    assert "compiled in 3.0 s, before the budget's clock started" in lines[0]
    assert all(line.endswith("of the 2 s budget]") for line in lines)
    assert any("local fit 1, evaluation" in line for line in lines)
    assert fit.elapsed_s < 3.0 + 1.0


@pytest.mark.parametrize("fitted", ["bw", "mbw"])
def test_the_diagrams_are_compiled_without_a_run(monkeypatch, fitted):
    """Before the budget's clock, the fit's diagrams (the whole trace's and
    its head's, and for the modified model its Bouc-Wen stage's head) are
    compiled and none is integrated: the first run after it integrates
    without compiling."""
    import time
    from mrdamper.engine import backends
    from mrdamper.studies.identification import model, search
    from mrdamper.studies.identification.model import Problem, cost
    if backends.chosen(None) != "compiled":
        pytest.skip("the Python backend compiles nothing")
    data = make_trace("bw", P2, duration=6.0)
    trace = Trace.from_arrays(data["t"], data["x"], data["i"], data["F"],
                              data["xdot"], "prepared")
    problem = Problem(fitted, trace,
                      fixed=search._held(trace, fitted, False)[0])
    runs, prepared = [], []
    real_simulate, real_prepare = model.simulate, model.prepare
    monkeypatch.setattr(model, "simulate",
                        lambda *a, **k: runs.append(1) or real_simulate(*a, **k))
    monkeypatch.setattr(model, "prepare", lambda d, s: prepared.append(
        len(s.sample_times)) or real_prepare(d, s))
    assert search._compile(problem) is not None
    assert runs == []
    head = trace.head(search.SEED_DURATION_S)
    assert sorted(prepared) == sorted([len(trace.t), len(head.t)]
                                      + [len(head.t)] * (fitted == "mbw"))
    low, high = problem.bounds()
    begun = time.perf_counter()
    rms, _ = cost((problem, tuple((low + high) / 2)))
    assert runs == [1] and np.isfinite(rms)
    assert time.perf_counter() - begun < 5.0   # no compilation left


# -- bad input on the command line --------------------------------------------

def good_rows(count=200):
    t = np.arange(count) / 1000.0
    return [["t", "x", "i", "F"]] + [
        [f"{s:.4f}", f"{0.01 * np.sin(6 * s):.6f}", "1", f"{50 * s:.4f}"]
        for s in t]


def write_rows(path, rows):
    path.write_text("\n".join(",".join(r) for r in rows) + "\n")


def _changed(row, column, value):
    def change(rows):
        rows[row][["t", "x", "i", "F"].index(column)] = value
        return rows
    return change


@pytest.mark.parametrize("change, words", [
    (lambda rows: [r[:2] + r[3:] for r in rows], ["column 'i'"]),
    (_changed(5, "x", "abc"), ["row 5", "column 'x'", "'abc'"]),
    (_changed(10, "t", "0.0080"), ["row 10", "column 't'"]),
    (_changed(7, "F", "nan"), ["row 7", "column 'F'"]),
    (_changed(3, "i", ""), ["row 3", "column 'i'"]),
    (lambda rows: rows[:11], ["10 data rows"]),
    (_changed(20, "t", "0.0195"), ["row 20", "column 't'", "uniformly"]),
    (lambda rows: rows[:1], ["0 data rows"]),
    (lambda rows: [], ["empty"]),
])
def test_bad_csv_exits_2_naming_the_row_or_column(tmp_path, capsys, change,
                                                  words):
    path, out = tmp_path / "bad.csv", tmp_path / "fit.json"
    write_rows(path, change(good_rows()))
    assert main(["identify", "--model", "bw", "--csv", str(path), "--out",
                 str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert str(path) in err
    for word in words:
        assert word in err, (word, err)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [path]


def test_bad_options_exit_2(tmp_path, capsys):
    path = tmp_path / "trace.csv"
    write_rows(path, good_rows())
    for args in (["--model", "xyz"], ["--model", "bw", "--budget", "0"],
                 ["--model", "bw", "--budget", "-5"],
                 ["--model", "bw", "--budget", "1e9"]):
        with pytest.raises(SystemExit) as exit_:
            main(["identify", "--csv", str(path), *args])
        assert exit_.value.code == 2
        assert len(capsys.readouterr().err.strip().splitlines()) == 1


# -- parameter files ------------------------------------------------------------

@pytest.mark.parametrize("content, key", [
    ({"model": "bw", "params": {"k0a": -1.0}}, "params.k0a"),
    ({"model": "bw", "params": {"c1a": 5.0}}, "params.c1a"),
    ({"model": "bw", "params": {"eta": "fast"}}, "params.eta"),
    ({"model": "bw", "params": {"beta": -200.0}}, "params"),
    ({"model": "xyz", "params": {}}, "'model'"),
    ({"model": "bw", "params": [1, 2]}, "'params'"),
    ({"model": "mbw", "params": {}}, "'model'"),     # simulate --model bw
    ("{not json", "not valid JSON"),
    ([1, 2, 3], "'model'"),
])
def test_bad_params_file_exits_2_naming_the_file_and_key(tmp_path, capsys,
                                                         content, key):
    path, run = tmp_path / "params.json", tmp_path / "run.csv"
    path.write_text(content if isinstance(content, str)
                    else json.dumps(content))
    assert main(["simulate", "--model", "bw", "--params", str(path),
                 "--duration", "0.5", "--csv", str(run)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert str(path) in err and key in err, err
    assert not run.exists()


def test_params_file_takes_the_model_and_partial_sets(tmp_path, capsys):
    """A file naming only some parameters keeps Table 3.1's others; without
    --model, simulate uses the file's model."""
    path, run = tmp_path / "params.json", tmp_path / "run.csv"
    changed = {"c0a": 250.0, "c1a": 4000.0}
    path.write_text(json.dumps({"model": "mbw", "params": changed}))
    assert main(["simulate", "--params", str(path), "--current", "1",
                 "--amplitude", "0.5", "--omega", "2", "--duration", "2",
                 "--csv", str(run)]) == 0
    with open(run) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(run, delimiter=",", skiprows=1)
    assert "y" in header                                        # mbw columns
    reference = flat_force("mbw", 1.0, 0.5, 2.0, data[:, 0], changed)
    assert np.allclose(data[:, header.index("F")], reference, rtol=0,
                       atol=1e-6 * np.abs(reference).max())


def test_track_reads_a_params_file(tmp_path):
    """track --params simulates the loop of Fig 3.21 around the file's
    damper (against the flat closed loop with the same parameters)."""
    from flat_models import flat_tracking
    path, run = tmp_path / "p1.json", tmp_path / "track.csv"
    path.write_text(json.dumps({"model": "bw", "params": P1}))
    assert main(["track", "--waveform", "sine", "--params", str(path),
                 "--duration", "7", "--force-amplitude", "300", "--csv",
                 str(run)]) == 0
    with open(run) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(run, delimiter=",", skiprows=1)
    Fc, F, i = flat_tracking("sine", 0.0009, -0.173, data[:, 0],
                             amplitude=300.0, params=P1)
    assert np.allclose(data[:, header.index("F")], F, rtol=0,
                       atol=1e-4 * np.abs(F).max())


# -- the report's section -------------------------------------------------------

def test_reproduce_reports_identification(reproduced):
    """results.json's identification: Table 3.1's Bouc-Wen column (retyped
    in flat_models, not imported) recovered from a noisy trace, the
    spring rates it cannot see flagged, and the Bouc-Wen model fitted to
    the modified model's output, checked against the flat equations."""
    from flat_models import BW
    out, results, _ = reproduced
    ident = results["identification"]
    rec = ident["bw_from_table_3_1"]
    rows = {r["parameter"]: r for r in rec["parameters"]}
    # x0 too: every model fits its offset (here the trace has none)
    assert set(rows) == set(BW)
    for name, row in rows.items():
        assert row["true"] == BW[name], name
    for name in ("alpha_a", "alpha_b", "c0a", "c0b", "gamma", "beta", "eta"):
        assert rows[name]["determined"] is True, name
        assert rows[name]["recovered"] == pytest.approx(BW[name], rel=0.02)
    # k0a, k0b (0.0014 and 0.001 N/m) move the force by micro-newtons.
    assert rows["k0a"]["determined"] is False
    assert rows["k0b"]["determined"] is False
    for row in rec["invariants"]:
        truth = truth_invariants(BW)[row["parameter"]]
        assert row["true"] == pytest.approx(truth, rel=1e-12)
        assert row["recovered"] == pytest.approx(truth, rel=0.02)
    assert rec["rms_error_N"] == pytest.approx(rec["noise_N"], rel=0.1)

    close = ident["bw_fitted_to_mbw"]
    fitted = {r["parameter"]: r["fitted"] for r in close["parameters"]}
    t = np.linspace(0.0, 10.0, 10001)
    difference = (flat_force("bw", 0.0, 1.0, 1.0, t, fitted)
                  - flat_force("mbw", 0.0, 1.0, 1.0, t))
    assert close["sine_0A_fitted_rms_difference_N"] == pytest.approx(
        np.sqrt(np.mean(difference ** 2)), abs=1e-3)
    table = flat_force("bw", 0.0, 1.0, 1.0, t) - flat_force("mbw", 0.0, 1.0,
                                                            1.0, t)
    assert close["sine_0A_table_columns_rms_difference_N"] == pytest.approx(
        np.sqrt(np.mean(table ** 2)), abs=1e-3)
    assert close["rms_error_N"] < 0.1 * close["table_columns_rms_difference_N"]
    assert 'id="identification-bw"' in (out / "report.html").read_text()
