"""``mrdamper bench``: it runs, reports what it promises, and its flat
reference right-hand sides are right. (No timing is asserted: speed is
what the benchmark shows, not what a test checks.)"""

import json

import numpy as np
import pytest

from mrdamper import bench
from flat_models import flat_force, flat_tracking
from cli_runner import mrdamper




def test_bench_prints_and_writes_every_case(tmp_path):
    path = tmp_path / "bench.json"
    done = mrdamper("bench", "--repeat", "1", "--duration", "1.5",
                    "--json", str(path))
    assert done.returncode == 0, done.stderr
    results = json.loads(path.read_text())
    assert set(results["cases"]) == {"open_loop", "closed_loop"}
    for name, case in results["cases"].items():
        assert name in done.stdout
        assert set(case["median_s"]) == {"plain", "fast", "flat"}
        assert all(len(runs) == 1 for runs in case["runs_s"].values())
        assert case["ratios"]["fast_over_flat"] == pytest.approx(
            case["median_s"]["fast"] / case["median_s"]["flat"])
        assert case["ratios"]["plain_over_fast"] == pytest.approx(
            case["median_s"]["plain"] / case["median_s"]["fast"])
        assert case["samples"] == 1501
        # The three ways integrate the same equations with the same solver.
        assert max(case["max_abs_force_difference_N"].values()) < 1e-6
    assert "fast/flat" in done.stdout and "plain/fast" in done.stdout
    ride = results["quarter_car"]
    # 20 samples per period of the road's fastest harmonic, ISO 8608's
    # 2.83 cycles/m at 20 m/s
    assert ride["simulated_s"] == 15.0
    assert ride["samples"] == round(15.0 * 20 * 2.83 * 20.0) + 1
    assert ride["wall_over_simulated"] == pytest.approx(
        ride["wall_s"] / ride["simulated_s"])
    assert ride["located_crossings"] > 100     # reversals and switchings
    assert "quarter_car:" in done.stdout
    swept = results["sweep"]
    assert swept["points"] == 12
    assert swept["local"]["points_per_s"] == pytest.approx(
        12 / swept["local"]["s"])
    assert swept["dask"]["points_per_s"] > 0 and swept["same_table"]
    assert "points/s" in done.stdout


@pytest.mark.parametrize("value", ["0", "-1", "2.5", "many"])
def test_bench_refuses_a_bad_repeat_count(value):
    done = mrdamper("bench", "--repeat", value)
    assert done.returncode == 2
    assert "--repeat" in done.stderr


def test_flat_open_loop_reference_matches_the_independent_flat_model():
    """The benchmark's flat function against tests/flat_models.py (written
    separately, integrated with DOP853 at 1e-12)."""
    description, build, scenario, flat = bench.cases(4.0)["open_loop"]
    diagram = build()
    params = {**diagram.params, **scenario.params}
    rhs, force = flat(params)
    t, s, _ = bench.integrate_flat(rhs, diagram, scenario, 2)
    reference = flat_force("bw", 1.0, 1.0, 1.0, t)
    assert np.max(np.abs(force(t, s[0], s[1]) - reference)) < 1e-3


def test_flat_closed_loop_reference_matches_the_independent_flat_loop():
    description, build, scenario, flat = bench.cases(4.0)["closed_loop"]
    diagram = build()
    params = {**diagram.params, **scenario.params}
    rhs, force = flat(params)
    t, s, _ = bench.integrate_flat(rhs, diagram, scenario, 2)
    reference = flat_tracking("sine", params["gain_b"], params["gain_g"], t)
    assert np.max(np.abs(force(t, s[0], s[1]) - reference[1])) < 1e-3
