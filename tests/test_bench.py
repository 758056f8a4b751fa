"""``mrdamper bench``: it runs, reports what it promises, its flat and
compiled reference right-hand sides are right, and its comparison of two
``reproduce`` outputs sees a difference. (No timing is asserted: speed is
what the benchmark shows, not what a test checks.)"""

import json
import re
from pathlib import Path

import numpy as np
import pytest

import mrdamper.bench.suite as bench

import mrdamper.bench.compiled as bench_compiled

import mrdamper.bench.reference as bench_reference
from mrdamper.bench import evidence
from flat_models import flat_force, flat_tracking
from cli_runner import mrdamper, mrdamper_here

ROOT = Path(__file__).resolve().parents[1]


#: The cases' duration of the bench the tests run (s; the quarter car's
#: ride is ``mrdamper.bench.suite.QUARTER_CAR_SCALE`` times longer): the tests check what
#: it prints and writes, not its timings.
DURATION_S = 0.6


def test_bench_prints_and_writes_every_case(tmp_path):
    path = tmp_path / "bench.json"
    page = tmp_path / "evidence.md"
    original = (ROOT / "docs" / "evidence.md").read_text(encoding="utf-8")
    page.write_text(original, encoding="utf-8")
    done = mrdamper("bench", "--repeat", "1", "--duration", str(DURATION_S),
                    "--no-compile-cost", "--json", str(path),
                    "--evidence", str(page))
    assert done.returncode == 0, done.stderr
    # the page's measured block is what the bench printed, the rest kept
    written = page.read_text(encoding="utf-8")
    head, rest = written.split(evidence.BEGIN)
    block, tail = rest.split(evidence.END)
    assert head + tail == "".join(
        part for k, part in enumerate(re.split(
            f"({re.escape(evidence.BEGIN)}.*?{re.escape(evidence.END)})",
            original, flags=re.S)) if k % 2 == 0)
    printed = done.stdout.split(f"wrote {page}")[0]
    for line in printed.strip().splitlines():
        assert line in block
    assert "--evidence" in block.splitlines()[1]
    results = json.loads(path.read_text())
    assert set(results["cases"]) == {"open_loop", "closed_loop"}
    for name, case in results["cases"].items():
        assert name in done.stdout
        assert set(case["median_s"]) == {"plain", "fast", "flat", "compiled",
                                         "reference"}
        assert all(len(runs) == 1 for runs in case["runs_s"].values())
        # timings are measurements: present and positive, nothing more
        assert set(case["ratios"]) == {"fast_over_flat", "plain_over_fast",
                                       "compiled_over_reference",
                                       "python_over_compiled"}
        assert all(np.isfinite(v) and v > 0 for v in
                   [*case["median_s"].values(), *case["ratios"].values()])
        # the same integrator, settings and restarts: the same steps
        calls = case["rhs_calls"]
        assert calls["compiled"] == calls["reference"] > 1000
        assert np.isfinite(list(case["per_rhs_call_us"].values())).all()
        assert case["samples"] == round(1000 * DURATION_S) + 1
        # The ways integrate the same equations with the same solver (the
        # compiled ones with theirs).
        assert max(case["max_abs_force_difference_N"].values()) < 1e-6
    assert "fast/flat" in done.stdout and "plain/fast" in done.stdout
    assert "compiled/reference" in done.stdout
    assert "python/compiled" in done.stdout
    ride = results["quarter_car"]
    # 20 samples per period of the road's fastest harmonic (ISO 8608's
    # band to 2.83 cycles/m at 20 m/s, on the spectral lines of a road this
    # long)
    from mrdamper.studies.roads import Road
    ride_s = bench.QUARTER_CAR_SCALE * DURATION_S
    fastest_hz = Road(kind="random", road_class="C",
                      duration=ride_s).fastest_hz()
    assert fastest_hz == pytest.approx(2.83 * 20.0, rel=0.01)
    assert ride["simulated_s"] == pytest.approx(ride_s)
    assert ride["samples"] == round(ride_s * 20 * fastest_hz) + 1
    assert ride["wall_s"] > 0 and ride["compiled"]["wall_s"] > 0
    assert ride["located_crossings"] > 100     # reversals and switchings
    assert ride["compiled"]["located_crossings"] > 100
    assert ride["compiled"]["samples"] == ride["samples"]
    assert "quarter_car:" in done.stdout
    assert "quarter_car compiled:" in done.stdout
    swept = results["sweep"]
    assert swept["points"] == 12
    assert swept["local"]["points_per_s"] > 0
    assert swept["dask"]["points_per_s"] > 0 and swept["same_table"]
    assert "points/s" in done.stdout


@pytest.mark.parametrize("text, message", [
    ("# page\n<!-- mrdamper bench: begin -->\n", "unpaired"),
    (None, "not a Markdown file")])
def test_bench_refuses_an_evidence_page_it_cannot_fill(tmp_path, text,
                                                       message):
    page = tmp_path / ("evidence.md" if text else "evidence.txt")
    if text:
        page.write_text(text)
    done = mrdamper("bench", "--evidence", str(page))
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "argument --evidence" in lines[0] \
        and message in lines[0]
    assert done.stdout == ""
    assert page.read_text() == text if text else not page.exists()


@pytest.mark.parametrize("value", ["0", "-1", "2.5", "many"])
def test_bench_refuses_a_bad_repeat_count(value):
    done = mrdamper_here("bench", "--repeat", value)
    assert done.returncode == 2
    assert "--repeat" in done.stderr


def test_bench_refuses_a_ride_duration_without_reproduce():
    done = mrdamper_here("bench", "--ride-duration", "4")
    assert done.returncode == 2
    assert "--ride-duration" in done.stderr


def test_flat_open_loop_reference_matches_the_independent_flat_model():
    """The benchmark's flat function against tests/flat_models.py (written
    separately, integrated with DOP853 at 1e-12)."""
    description, build, scenario, flat, _ = bench.cases(4.0)["open_loop"]
    diagram = build()
    params = {**diagram.params, **scenario.params}
    rhs, force = flat(params)
    t, s, _ = bench.integrate_flat(rhs, diagram, scenario, 2)
    reference = flat_force("bw", 1.0, 1.0, 1.0, t)
    assert np.max(np.abs(force(t, s[0], s[1]) - reference)) < 1e-3


def test_flat_closed_loop_reference_matches_the_independent_flat_loop():
    description, build, scenario, flat, _ = bench.cases(4.0)["closed_loop"]
    diagram = build()
    params = {**diagram.params, **scenario.params}
    rhs, force = flat(params)
    t, s, _ = bench.integrate_flat(rhs, diagram, scenario, 2)
    reference = flat_tracking("sine", params["gain_b"], params["gain_g"], t)
    assert np.max(np.abs(force(t, s[0], s[1]) - reference[1])) < 1e-3


@pytest.mark.parametrize("name", ["open_loop", "closed_loop"])
def test_compiled_reference_matches_the_independent_flat_models(name):
    """The hand-written numba functions, on the compiled integrator,
    against tests/flat_models.py."""
    description, build, scenario, flat, reference = bench.cases(4.0)[name]
    diagram = build()
    params = {**diagram.params, **scenario.params}
    rhs, p = reference(params, scenario)
    t, s, calls = bench_reference.integrate_reference(rhs, p, diagram,
                                                      scenario, 2)
    force = flat(params)[1](t, s[0], s[1])
    expected = (flat_force("bw", 1.0, 1.0, 1.0, t) if name == "open_loop"
                else flat_tracking("sine", params["gain_b"], params["gain_g"],
                                   t)[1])
    assert calls > 0 and np.array_equal(t, scenario.times())
    assert np.max(np.abs(force - expected)) < 1e-3


def test_results_are_compared_at_the_printed_precision():
    """Equal to 6 significant figures (the report's): equal; a changed
    number, a changed string, a missing key: each path named."""
    ours = {"peak": 1234.5671, "runs": [{"rms": 0.1, "name": "a"}],
            "count": 3, "ok": True}
    same = {"peak": 1234.5674, "runs": [{"rms": 0.1000001, "name": "a"}],
            "count": 3, "ok": True}
    assert bench_compiled.differing_numbers(ours, same) == []
    other = {"peak": 1234.58, "runs": [{"rms": 0.1, "name": "b"}],
             "count": 3}
    assert bench_compiled.differing_numbers(ours, other) == [
        "/ok", "/peak", "/runs[0]/name"]
    # which backend ran is no result
    assert bench_compiled.differing_numbers(
        {"solver": {"backend": "python"}},
        {"solver": {"backend": "compiled", "compiled_integrator": "RK45"}}
    ) == []


def test_traces_are_compared_sample_by_sample(tmp_path):
    """The largest difference per force trace of two recordings; other
    signals left out; other sample times flagged."""
    import rerun as rr

    def recording(name, force, times=np.arange(5) * 0.1):
        path = tmp_path / name
        rec = rr.RecordingStream("test")
        rec.save(path)
        for leaf, values in (("F", force), ("x", force + 1.0)):
            rec.send_columns(f"/run/{leaf}",
                             indexes=[rr.TimeColumn("time", duration=times)],
                             columns=rr.Scalars.columns(scalars=values))
        rec.flush()
        rec.disconnect()
        return path

    force = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    ours = recording("ours.rrd", force)
    theirs = recording("theirs.rrd", force + np.array([0, 0, 2e-6, 0, 0]))
    shifted = recording("shifted.rrd", force, np.arange(5) * 0.2)
    found = bench_compiled.trace_differences(ours, theirs)
    assert list(found) == ["/run/F"]
    assert found["/run/F"] == pytest.approx(2e-6)
    assert bench_compiled.trace_differences(ours, ours) == {"/run/F": 0.0}
    assert bench_compiled.trace_differences(ours, shifted) == {"/run/F": None}


def test_the_outputs_section_prints_rates_and_fractions():
    """``bench --outputs``' text from a made-up result (no timing here):
    the rates in MB/s, the byte-for-byte answer, each fraction in %."""
    from mrdamper.bench.outputs import format_outputs
    rate = {"seconds": 0.5, "mb": 20.0, "mb_per_s": 40.0}
    result = {
        "writing": {"csv": {**rate, "mb_per_s": 66.84}, "sdi_csv": rate,
                    "rrd": {**rate, "mb_per_s": 150.0},
                    "savetxt": {**rate, "mb_per_s": 19.6},
                    "csv_equals_savetxt": False},
        "scoring": {"sine": {"run_s": 0.3, "score_s": 0.007,
                             "trace_s": 0.011, "fraction": 0.06}},
        "ride_metrics": {"duration_s": 20.0, "plain_s": 0.5,
                         "observed_s": 0.6, "fraction": 0.2,
                         "stepwise_s": 0.9, "stepwise_fraction": 0.8,
                         "sampled": 0.0123, "difference": 3.2e-13},
        "sweep_point": {"run_s": 0.0063, "figures_s": 3.3e-5,
                        "fraction": 0.0052},
        "command_line": {
            "compiled": {"startup_s": 2.5, "none": 0.002, "csv": 0.0035},
            "python": {"startup_s": 2.2, "none": 0.025, "csv": 0.028},
            "integration": {"reference": 0.001, "simulate": 0.0016}}}
    text = format_outputs(result)
    assert ("compiled no output    2.00 ( 2.00x the reference), --csv    "
            "3.50 ( 3.50x); start-up (--duration 1) 2.50 s") in text
    assert "python over compiled, --csv: 8.0x" in text
    assert "--csv (%.10g)               66.8 MB/s (0.500 s)" in text
    assert "numpy.savetxt (%.10g)       19.6 MB/s" in text
    assert "byte for byte: NO" in text
    assert "--rrd (Rerun)              150.0 MB/s" in text
    assert "18.0 ms for a 0.300 s run: 6.0 %" in text
    assert ("0.600 s with the integrals carried as states, 0.500 s plain: "
            "20 % more (1.2 % of the steps sampled); every step sampled "
            "0.900 s, 80 % more; the two agree to 3.2e-13") in text
    assert "0.03 ms for a 6.3 ms run: 0.5 %" in text
