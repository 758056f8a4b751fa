"""The force-tracking loop of Fig 3.21 against an independent flat loop."""

import numpy as np
import pytest

from mrdamper.blocks.sources import desired_force, desired_force_edges
from mrdamper.diagrams.force_tracking import force_tracking_loop
from mrdamper.constants.thesis import TRACKING
from mrdamper.engine.runs import DAMPERS, diagram_for, run as run_tracking
from mrdamper.engine.simulation import discontinuities
from mrdamper.studies.tracking import score_run, tracking_scenario
from flat_models import PHASES, flat_tracking, flat_wave

CASES = [(w, TRACKING[w]["gain_b"], TRACKING[w]["gain_g"]) for w in TRACKING]
CASES += [("sine", 0.004, 0.2), ("sawtooth", 0.006, 0.5), ("square", 0.003, -0.1),
          # appendix square trial 7: after each zero crossing of F the law
          # commands Imin for a 5-10 ms window that a 0.01 s step can miss
          ("square", 60.0, -6.0), ("square", 100.0, -10.0)]


@pytest.mark.parametrize("waveform, B, G", CASES)
def test_loop_matches_flat_closed_loop(waveform, B, G):
    scenario = tracking_scenario(waveform, B, G, duration=8.0)
    r = run_tracking(scenario)
    Fc, F, i = flat_tracking(waveform, B, G, r.time)
    assert np.max(np.abs(r.outputs["Fc"] - Fc)) <= 1e-9 * 950
    assert np.max(np.abs(r.outputs["F"] - F)) <= 1e-6 * np.max(np.abs(F))


@pytest.mark.parametrize("waveform", ["square", "sawtooth"])
def test_edges_off_the_reversals_are_not_smeared(waveform):
    """A period of 3 s puts the jumps away from the velocity reversals; the
    response still matches a reference restarted at every jump."""
    scenario = tracking_scenario(waveform, 0.004, 0.2, duration=7.0, period=3.0)
    edges = desired_force_edges(waveform, 3.0, PHASES[waveform], 7.0)
    assert len(edges) >= 3
    assert all(abs(np.cos(t)) > 0.1 for t in edges)
    # the desired force block declares its jumps; the loop restarts there
    restarts = discontinuities(diagram_for("bw", waveform), scenario).times
    assert all(np.min(np.abs(restarts - t)) < 1e-12 for t in edges)
    r = run_tracking(scenario)
    Fc, F, i = flat_tracking(waveform, 0.004, 0.2, r.time, period=3.0)
    assert np.max(np.abs(r.outputs["F"] - F)) <= 1e-6 * np.max(np.abs(F))
    # and each declared edge is a jump of the desired force, from +1 to -1
    # (or back) times the amplitude
    for t in edges:
        before = flat_wave(waveform, 2 * np.pi * (t - 1e-7) / 3.0 + PHASES[waveform])
        after = flat_wave(waveform, 2 * np.pi * (t + 1e-7) / 3.0 + PHASES[waveform])
        assert abs(after - before) == pytest.approx(2.0, abs=1e-5)


@pytest.mark.parametrize("waveform", ["sine", "square", "sawtooth"])
def test_desired_force_sign_follows_the_velocity(waveform):
    block = desired_force(waveform)
    p = {"Fc_amplitude": 950.0, "Fc_period": 2 * np.pi,
         "Fc_phase": PHASES[waveform]}
    t = np.linspace(0.01, 12.5, 2000)
    t = t[np.abs(np.cos(t)) > 1e-6]
    Fc = np.array([block.output(s, [], [], params=p)[0] for s in t])
    assert np.all(np.sign(Fc) == np.sign(np.cos(t)))
    assert np.max(np.abs(Fc)) == pytest.approx(950.0, rel=1e-3)


def test_edges_of_the_desired_force():
    edges = desired_force_edges("square", 2 * np.pi, np.pi / 2, 10.0)
    assert edges == pytest.approx([np.pi / 2, 3 * np.pi / 2, 5 * np.pi / 2])
    assert desired_force_edges("sine", 1.0, 0.0, 10.0).size == 0
    saw = desired_force_edges("sawtooth", 2.0, 0.0, 7.0)
    assert saw == pytest.approx([2.0, 4.0, 6.0])


def test_loop_accepts_the_modified_model():
    loop = force_tracking_loop(DAMPERS["mbw"](), "sine")
    assert "y" in loop.output_labels
    scenario = tracking_scenario("sine", 0.004, 0.2, model="mbw", duration=7.0)
    _, score = score_run(scenario)
    assert 0 < score.rms_error_N < 950


def test_square_wave_gains_saturate_the_current():
    """Section 4.3's square-wave gains (B = -10, G = 100) command Imax nearly
    always, so Fig 4.8 shows the maximum-current force."""
    _, score = score_run(tracking_scenario("square"))
    assert score.time_at_imax > 0.95
    # the maximum-current peak of the open-loop model: alpha(5) z_max + c0(5)
    assert score.actual_peak_N == pytest.approx(1228.55, abs=0.1)


def test_score_window_and_errors():
    """An 8 s run is scored over [2 pi, 4 pi] (its second period, the run
    extended for it): the errors from the window's samples by numpy, the
    trapezoid rule over its uniform grid."""
    scenario = tracking_scenario("sine", 0.004, 0.2, duration=8.0)
    trace, s = score_run(scenario)
    assert trace.time[-1] == 8.0
    assert (s.window_start_s, s.window_end_s) == pytest.approx(
        (2 * np.pi, 4 * np.pi))
    n = 6284
    t = np.linspace(0, 4 * np.pi, 2 * n + 1)
    Fc, F, _ = flat_tracking("sine", 0.004, 0.2, t)
    weights = np.ones(n + 1)
    weights[[0, -1]] = 0.5
    mean = lambda v: np.sum(weights * v) / n
    err = F[n:] - Fc[n:]
    assert s.rms_error_N == pytest.approx(np.sqrt(mean(err ** 2)), rel=1e-6)
    assert s.relative_rms_error == pytest.approx(
        s.rms_error_N / np.sqrt(mean(Fc[n:] ** 2)), rel=1e-6)


@pytest.mark.parametrize("waveform", ["square", "sawtooth"])
def test_waveforms_are_scipy_signals(waveform):
    from scipy import signal
    from mrdamper.blocks.sources import WAVEFORMS
    theta = np.linspace(-20, 20, 4001)
    theta = theta[np.abs(np.mod(theta + 1e-9, np.pi)) > 1e-6]
    ours = np.array([WAVEFORMS[waveform](th) for th in theta])
    assert np.allclose(ours, getattr(signal, waveform)(theta), atol=1e-12)
