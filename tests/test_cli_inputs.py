"""Any input from the command line, and outputs that are right at every rate
and length: checked against the flat equations of ``flat_models``."""

import csv
import io
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cli_runner import mrdamper, mrdamper_here
from flat_models import flat_driven_force, flat_force_located
from test_traces import read_rrd


def read(text_or_path):
    """Header and rows of a CSV given as a path or as text."""
    if isinstance(text_or_path, str) and "\n" in text_or_path:
        rows = list(csv.reader(io.StringIO(text_or_path)))
    else:
        with open(text_or_path, newline="") as f:
            rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def column(header, data, name):
    return data[:, header.index(name)]


def stepped(pairs):
    """A current t -> A stepping at ``pairs`` ((time, value), ...)."""
    def current(t):
        value = pairs[0][1]
        for start, level in pairs:
            if t >= start:
                value = level
        return value
    return current


def test_sum_of_sines_and_current_steps(tmp_path):
    path = tmp_path / "run.csv"
    done = mrdamper("simulate", "--amplitude", "0.03,0.01", "--omega", "2,7",
                    "--current", "0@0,2@1.5,5@3", "--duration", "4",
                    "--csv", str(path))
    assert done.returncode == 0, done.stderr
    header, data = read(path)
    assert header == ["t", "x", "xdot", "i", "u", "z", "F"]
    t = column(header, data, "t")

    def motion(t):
        return (0.03 * np.sin(2 * t) + 0.01 * np.sin(7 * t),
                0.06 * np.cos(2 * t) + 0.07 * np.cos(7 * t))
    current = stepped([(0.0, 0.0), (1.5, 2.0), (3.0, 5.0)])
    assert np.allclose(column(header, data, "x"), motion(t)[0], atol=1e-9)
    assert np.array_equal(column(header, data, "i"),
                          [current(tk) for tk in t])
    reference, _ = flat_force_located("bw", t, motion, current, [1.5, 3.0])
    force = column(header, data, "F")
    assert np.max(np.abs(force - reference)) < 1e-6 * np.max(np.abs(reference))


def test_triangle_excitation(tmp_path):
    path = tmp_path / "run.csv"
    done = mrdamper("simulate", "--excitation", "triangle", "--amplitude",
                    "0.5", "--omega", "2", "--current", "1", "--duration",
                    "5", "--csv", str(path))
    assert done.returncode == 0, done.stderr
    header, data = read(path)
    t = column(header, data, "t")
    # the triangle written out: rising at 2 X omega / pi from 0, turning at
    # t = pi/4 + k pi/2 (omega = 2)
    speed = 2 * 0.5 * 2 / np.pi
    phase = np.mod(t + np.pi / 4, np.pi) - np.pi / 4     # in [-pi/4, 3pi/4)
    x = np.where(phase < np.pi / 4, speed * phase, speed * (np.pi / 2 - phase))
    assert np.allclose(column(header, data, "x"), x, atol=1e-9)

    def motion(t):
        p = np.mod(t + np.pi / 4, np.pi) - np.pi / 4
        return ((speed * p if p < np.pi / 4 else speed * (np.pi / 2 - p)),
                speed if p < np.pi / 4 else -speed)
    cuts = np.pi / 4 + np.pi / 2 * np.arange(4)
    reference = flat_driven_force("bw", t, motion, 1.0, cuts)
    force = column(header, data, "F")
    assert np.max(np.abs(force - reference)) < 1e-6 * np.max(np.abs(reference))


def write_trace(path, header, columns):
    np.savetxt(path, np.column_stack(columns), delimiter=",",
               header=header, comments="", fmt="%.17g")


@pytest.mark.parametrize("hold", ["zoh", "linear"])
def test_recorded_motion_and_current_profile(tmp_path, hold):
    t = np.arange(0, 3.0 + 5e-4, 1e-3)
    write_trace(tmp_path / "motion.csv", "t,x [mm],xdot",
                [t, 200 * np.sin(3 * t), 0.6 * np.cos(3 * t)])
    samples = np.arange(0, 3.01, 0.25)
    levels = np.round(2 + 2 * np.sin(samples), 3)
    write_trace(tmp_path / "current.csv", "t,i", [samples, levels])
    path = tmp_path / "run.csv"
    done = mrdamper("simulate", "--motion", str(tmp_path / "motion.csv"),
                    "--current-profile", str(tmp_path / "current.csv"),
                    "--current-hold", hold, "--csv", str(path))
    assert done.returncode == 0, done.stderr
    header, data = read(path)
    out_t = column(header, data, "t")
    assert out_t[-1] == pytest.approx(3.0)     # the recording's length
    if hold == "zoh":
        def current(tk):
            return levels[np.searchsorted(samples, tk, side="right") - 1]
        cuts = samples[1:-1]
    else:
        def current(tk):
            return np.interp(tk, samples, levels)
        cuts = samples[1:-1]
    assert np.allclose(column(header, data, "i"),
                       [current(tk) for tk in out_t], atol=1e-12)

    def motion(tk):
        return 0.2 * np.sin(3 * tk), 0.6 * np.cos(3 * tk)
    cuts = np.concatenate([cuts, np.pi / 6 + np.pi / 3 * np.arange(3)])
    reference = flat_driven_force("bw", out_t, motion, current, cuts)
    force = column(header, data, "F")
    # the motion is played back by a spline through 1 kHz samples
    assert np.max(np.abs(force - reference)) < 1e-5 * np.max(np.abs(reference))


def test_default_rate_resolves_a_fast_excitation(tmp_path):
    path = tmp_path / "fast.csv"
    done = mrdamper("simulate", "--omega", "600", "--amplitude", "0.01",
                    "--duration", "0.05", "--csv", str(path))
    assert done.returncode == 0, done.stderr
    header, data = read(path)
    t = column(header, data, "t")
    period = 2 * np.pi / 600
    assert np.max(np.diff(t)) <= period / 200 * (1 + 1e-9)
    # the peak read from the output against a 20-times finer run
    fine = tmp_path / "fine.csv"
    done = mrdamper("simulate", "--omega", "600", "--amplitude", "0.01",
                    "--duration", "0.05", "--samples-per-second",
                    str(20 * 200 * 600 / (2 * np.pi)), "--csv", str(fine))
    assert done.returncode == 0, done.stderr
    fine_header, fine_data = read(fine)
    true_peak = column(fine_header, fine_data, "F").max()
    assert abs(column(header, data, "F").max() - true_peak) < 1e-3 * true_peak
    # and an explicit rate is the rate
    done = mrdamper("simulate", "--duration", "2", "--samples-per-second",
                    "50", "--csv", str(path))
    _, data = read(path)
    assert len(data) == 101


def test_csv_to_standard_output(tmp_path):
    done = mrdamper("simulate", "--current", "1", "--duration", "1",
                    "--csv", "-", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    file = tmp_path / "run.csv"
    mrdamper("simulate", "--current", "1", "--duration", "1", "--csv",
             str(file))
    assert read(done.stdout)[1].tolist() == read(file)[1].tolist()
    assert "peak force" in done.stderr and "peak force" not in done.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv"]


@pytest.mark.parametrize("where", ["folder", "inside a file", "no folder"])
def test_bad_output_path_refused_before_the_run(tmp_path, where):
    (tmp_path / "file.txt").write_text("x")
    target = {"folder": tmp_path,
              "inside a file": tmp_path / "file.txt" / "run.csv",
              "no folder": tmp_path / "missing" / "run.csv"}[where]
    for option in ("--csv", "--rrd"):
        # a run of 1e5 s would take minutes: the refusal comes first
        done = mrdamper("simulate", "--duration", "1e5", option, str(target),
                        timeout=60)
        assert done.returncode == 2
        assert done.stderr.count("\n") == 1 and option in done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt"]


def test_oversized_output_refused_up_front(tmp_path):
    path = tmp_path / "big.csv"
    done = mrdamper("simulate", "--duration", "1e6", "--csv", str(path),
                    timeout=60)
    assert done.returncode == 2
    # 1e9 rows of 7 values at about 10 bytes each
    assert "about 70,000 MB" in done.stderr, done.stderr
    assert not list(tmp_path.iterdir())


BAD = [
    (["simulate", "--current", "6"], "--current", "[0, 5]"),
    (["simulate", "--current", "0@0,6@1"], "--current", "[0, 5]"),
    (["simulate", "--current", "2@1,3@0.5"], "--current", "increase"),
    (["simulate", "--amplitude", "1.5"], "--amplitude", "stroke"),
    (["simulate", "--amplitude", "0.6,0.6", "--omega", "1,2"], "--amplitude",
     "stroke"),
    (["simulate", "--amplitude", "0.1,0.1", "--omega", "1,2,3"],
     "--amplitude", "as many"),
    (["simulate", "--excitation", "triangle", "--omega", "1,2"],
     "--excitation", "one"),
    (["track", "--waveform", "sine", "--i-min", "-1"], "--i-min", "[0, 5]"),
    (["track", "--waveform", "sine", "--i-max", "6"], "--i-max", "[0, 5]"),
    (["track", "--waveform", "sine", "--amplitude", "950"], "--amplitude",
     "stroke"),
    (["tune", "--waveform", "sine", "--i-max", "7"], "--i-max", "[0, 5]"),
]


@pytest.mark.parametrize("args, option, says", BAD,
                         ids=[" ".join(a) for a, _, _ in BAD])
def test_inputs_outside_the_damper_refused(tmp_path, args, option, says):
    done = mrdamper_here(*args, "--csv" if args[0] != "tune" else "--out",
                    str(tmp_path / "out"))
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1
    assert f"argument {option}" in done.stderr and says in done.stderr, \
        done.stderr
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("name, header, rows, says", [
    ("current.csv", "t,i", [[0, 1], [1, 7]], "rated current"),
    ("motion.csv", "t,x", [[0, 0], [1, 2.5], [2, 0], [3, 0]], "stroke"),
])
def test_recorded_inputs_outside_the_damper_refused(tmp_path, name, header,
                                                    rows, says):
    write_trace(tmp_path / name, header, np.array(rows, dtype=float).T)
    option = "--current-profile" if name == "current.csv" else "--motion"
    done = mrdamper("simulate", option, str(tmp_path / name), "--csv",
                    str(tmp_path / "out.csv"))
    assert done.returncode == 2
    assert says in done.stderr and "row 2" in done.stderr, done.stderr
    assert not (tmp_path / "out.csv").exists()


def test_streamed_rerun_file_holds_the_run(tmp_path):
    rrd, path = tmp_path / "run.rrd", tmp_path / "run.csv"
    done = mrdamper("simulate", "--current", "2", "--duration", "120",
                    "--csv", str(path), "--rrd", str(rrd))
    assert done.returncode == 0, done.stderr
    header, data = read(path)
    series, strips = read_rrd(rrd)
    logged = series["/simulate/F"]
    assert np.allclose(logged["time"], column(header, data, "t"), atol=1e-9)
    assert np.allclose(logged["scalars"], column(header, data, "F"),
                       rtol=1e-9)
    # the force-velocity curve in parts, which join into the whole run
    parts = sorted(p for p in strips if p.startswith("/simulate/F_vs_xdot/"))
    assert len(parts) > 1
    joined = np.vstack([strips[parts[0]]]
                       + [strips[p][1:] for p in parts[1:]])
    assert np.allclose(joined[:, 1], column(header, data, "F"), rtol=1e-6)
    verify = subprocess.run(["rerun", "rrd", "verify", str(rrd)],
                            capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr


def test_help_imports_no_numerical_library():
    code = ("import sys; from mrdamper.cli import build_parser; "
            "build_parser().format_help(); "
            "print(sorted(m for m in ('numpy', 'scipy', 'control', 'rerun') "
            "if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True,
                          text=True)
    assert done.stdout.strip() == "[]", done.stderr


@pytest.mark.parametrize("command", ["simulate", "track", "tune", "reproduce",
                                     "identify", "compare", "bench"])
def test_help_shows_defaults_and_an_example(command):
    done = mrdamper(command, "--help")
    assert done.returncode == 0
    assert "example" in done.stdout
    for markup in ("``", ":func:", ":class:", ":data:"):
        assert markup not in done.stdout
    if command in ("simulate", "track", "tune"):
        assert "(default" in done.stdout.split("--duration", 2)[-1]


def test_bare_command_prints_help_and_version():
    done = mrdamper()
    assert done.returncode == 0 and "simulate" in done.stdout
    done = mrdamper("--version")
    assert done.returncode == 0 and done.stdout.startswith("mrdamper ")


def test_python_api_example_runs(tmp_path):
    """The Python API example of docs/python-api.md, as a user pastes it,
    with the motion and current files it reads."""
    import re
    from pathlib import Path
    page = (Path(__file__).resolve().parents[1] / "docs" / "python-api.md"
            ).read_text(encoding="utf-8")
    section = page[page.index("## The thesis's diagrams with inputs"):]
    code = re.search(r"```python\n(.*?)```", section, flags=re.S).group(1)
    t = np.arange(0, 3.0005, 1e-3)
    write_trace(tmp_path / "motion.csv", "t,x", [t, 0.1 * np.sin(2 * t)])
    write_trace(tmp_path / "current.csv", "t,i", [[0, 1, 2], [0, 1, 3]])
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr


def test_recorded_diagram_simulates_with_the_defaults():
    """``simulate(recorded_damper(...), Scenario(name))``: no inputs left to
    give."""
    from mrdamper.diagrams.bouc_wen import bouc_wen_damper
    from mrdamper.diagrams.recorded import recorded_damper
    from mrdamper.files.recordings import Recording
    from mrdamper.engine.simulation import Scenario, simulate
    t = np.linspace(0, 2, 2001)
    recording = Recording(t, {"i": np.full_like(t, 1.0),
                              "x": 0.2 * np.sin(3 * t),
                              "xdot": 0.6 * np.cos(3 * t)}, "test", {})
    response = simulate(recorded_damper(bouc_wen_damper(), recording),
                        Scenario("recorded", duration=2.0))
    reference = flat_driven_force(
        "bw", response.time, lambda s: (0.2 * np.sin(3 * s),
                                        0.6 * np.cos(3 * s)), 1.0,
        np.pi / 6 + np.pi / 3 * np.arange(2))
    assert np.max(np.abs(response.outputs["F"] - reference)) < 1e-4 * \
        np.max(np.abs(reference))


def test_streamed_chunks_are_the_whole_run():
    from mrdamper.engine.runs import MODELS
    from mrdamper.engine.simulation import Scenario, chunks, simulate
    scenario = Scenario("chunks", inputs={"i": 1.5}, duration=7.0)
    whole = simulate(MODELS["mbw"](), scenario)
    parts = list(chunks(MODELS["mbw"](), scenario, rows=999))
    assert len(parts) >= 3      # whole solves between restarts each
    assert np.array_equal(np.concatenate([p.time for p in parts]), whole.time)
    assert np.array_equal(np.concatenate([p.outputs for p in parts], axis=1),
                          whole.outputs)


def peak_memory_mb(*args):
    """Peak resident memory (MB) of ``mrdamper ARGS`` in a process of its
    own."""
    code = ("import resource, subprocess, sys; "
            "subprocess.run([sys.executable, '-m', 'mrdamper.cli', "
            f"*{list(args)!r}], check=True, capture_output=True); "
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return int(done.stdout) / 1024


def test_long_run_memory_does_not_grow_with_the_duration(tmp_path):
    """Ten times the duration, the same peak memory within the 8 bytes per
    output time of the time grid: the run is written as it proceeds (held
    whole, 400 s would take over 100 MB more)."""
    short = peak_memory_mb("simulate", "--duration", "40", "--csv",
                           str(tmp_path / "short.csv"))
    long = peak_memory_mb("simulate", "--duration", "400", "--csv",
                          str(tmp_path / "long.csv"))
    assert long - short < 25, (short, long)


def test_params_file_gives_the_model_or_says_it_has_none(tmp_path):
    import json
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps({"params": {"c0a": 30.0}}))
    done = mrdamper("simulate", "--params", str(bare), "--duration", "1")
    assert done.returncode == 2 and "no key 'model'" in done.stderr
    # with --model, the file is taken to be for that model
    done = mrdamper("simulate", "--params", str(bare), "--model", "bw",
                    "--duration", "1")
    assert done.returncode == 0, done.stderr
    named = tmp_path / "mbw.json"
    named.write_text(json.dumps({"model": "mbw", "params": {"c0a": 30.0}}))
    out = tmp_path / "run.csv"
    done = mrdamper("simulate", "--params", str(named), "--duration", "1",
                    "--csv", str(out))
    assert done.returncode == 0, done.stderr
    assert "y" in read(out)[0]          # the file's model, without --model


def test_params_file_used_outside_its_fitted_currents_warns(tmp_path):
    """A fit at 0 A holds only the 0 A coefficients: at 2 A the slopes are
    Table 3.1's (the peak alpha(2) z_max + c0(2) at 1 m/s), with a
    warning."""
    import json
    from mrdamper.blocks.dynamics import hysteresis_bound
    from flat_models import BW
    path = tmp_path / "fit.json"
    path.write_text(json.dumps({"model": "bw", "params": {
        "alpha_a": BW["alpha_a"], "c0a": BW["c0a"]},
        "fit": {"currents_A": [0.0, 0.0]}}))
    done = mrdamper("simulate", "--params", str(path), "--current", "2")
    assert done.returncode == 0, done.stderr
    assert "2" in done.stderr and "fit" in done.stderr.lower()
    peak = float(done.stdout.split("peak force ")[1].split(" N")[0])
    expected = ((BW["alpha_a"] + 2 * BW["alpha_b"]) * hysteresis_bound(BW)
                + BW["c0a"] + 2 * BW["c0b"])
    assert peak == pytest.approx(expected, abs=0.01)
    done = mrdamper("simulate", "--params", str(path), "--current", "0")
    assert done.returncode == 0 and done.stderr == ""


def test_a_run_the_recorded_motion_does_not_cover_is_refused(tmp_path):
    t = np.arange(0, 3.0005, 1e-3)
    write_trace(tmp_path / "motion.csv", "t,x", [t, 0.1 * np.sin(2 * t)])
    write_trace(tmp_path / "late.csv", "t,x", [t + 5, 0.1 * np.sin(2 * t)])
    motion, late = str(tmp_path / "motion.csv"), str(tmp_path / "late.csv")
    for args, option in (
            (["simulate", "--motion", motion, "--duration", "5"],
             "--duration"),
            (["simulate", "--motion", late], "--motion"),
            (["track", "--waveform", "sine", "--motion", motion, "--period",
              str(np.pi)], "--period")):
        done = mrdamper_here(*args)
        assert done.returncode == 2 and f"argument {option}" in done.stderr
        assert done.stderr.count("\n") == 1, done.stderr


def test_track_under_a_recorded_motion(tmp_path):
    """The loop driven by a recorded x = 0.5 sin(t) is the loop under that
    sine: the same desired force and, within the spline's error, force."""
    t = np.arange(0, 13.0005, 1e-3)
    write_trace(tmp_path / "motion.csv", "t,x,xdot",
                [t, 0.5 * np.sin(t), 0.5 * np.cos(t)])
    recorded, sine = tmp_path / "recorded.csv", tmp_path / "sine.csv"
    done = mrdamper("track", "--waveform", "sine", "--motion",
                    str(tmp_path / "motion.csv"), "--period", str(2 * np.pi),
                    "--duration", "10", "--gain-b", "0.004", "--gain-g",
                    "0.5", "--csv", str(recorded))
    assert done.returncode == 0, done.stderr
    done = mrdamper("track", "--waveform", "sine", "--amplitude", "0.5",
                    "--duration", "10", "--gain-b", "0.004", "--gain-g",
                    "0.5", "--csv", str(sine))
    assert done.returncode == 0, done.stderr
    header, a = read(recorded)
    _, b = read(sine)
    assert np.allclose(a[:, header.index("Fc")], b[:, header.index("Fc")],
                       atol=1e-9)
    force = header.index("F")
    assert np.max(np.abs(a[:, force] - b[:, force])) < 1e-4 * np.max(
        np.abs(b[:, force]))


@pytest.mark.parametrize("args", [
    ["simulate", "--csv", "/proc/o.csv"],
    ["simulate", "--rrd", "/proc/o.rrd"],
    ["track", "--waveform", "sine", "--mat", "/proc/t.mat"],
    ["ride", "--json", "/proc/r.json"],
    ["compare", "--reference", "missing.mat", "--out", "/proc/x"],
    ["sweep", "--model", "bw", "--current", "0,1", "--frequency", "1",
     "--amplitude", "0.01", "--out", "/proc/swo"],
    ["identify", "--csv", "ranran_50", "--model", "bingham", "--out",
     "/proc/p.json"],
    ["validate", "--params", "spencer1997", "--csv", "ranran_50", "--json",
     "/proc/v.json"],
    ["reproduce", "--out", "/proc/rp"],
], ids=lambda a: a[0] + " " + a[-2])
def test_a_folder_that_takes_no_file_is_refused_before_the_run(args):
    """/proc takes no new file, whatever its permission bits say (and root
    passes them all): a probe file finds it out before any work, one line,
    exit 2."""
    done = mrdamper_here(*args)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert f"argument {args[-2]}: cannot write in folder /proc" in lines[0]


def capped(cap_bytes, *args):
    """``mrdamper ARGS`` in a process whose address space is capped at
    ``cap_bytes`` (``ulimit -v``), so that a request the check lets through
    fails there, not on the test machine."""
    import resource

    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (cap_bytes, cap_bytes))
    return subprocess.run([sys.executable, "-m", "mrdamper.cli", *args],
                          capture_output=True, text=True, timeout=300,
                          preexec_fn=cap)


#: The address-space cap of the memory tests: the project's imports take
#: about 2 GB of it (numba's and LLVM's reservations).
CAP_BYTES = 5 * 2 ** 30


@pytest.mark.parametrize("args", [
    ["simulate", "--duration", "10", "--samples-per-second", "2e7"],
    ["ride", "--road", "bump", "--samples-per-second", "4e7"],
    ["compare", "--reference",
     str(Path(__file__).parent / "fixtures" / "simulink" / "bw_steps_v7.mat"),
     "--model", "bw", "--duration", "5", "--samples-per-second", "4e6",
     "--out", "cmp"],
], ids=lambda a: a[0])
def test_a_run_beyond_the_memory_is_refused_before_it_starts(tmp_path,
                                                             args):
    """2 x 10^8 output times (2 x 10^7 for compare, which holds its run),
    some GB under a 5 GB address-space cap, where the machine has more:
    refused in one line naming
    --samples-per-second and the rate that fits, with or without an output
    file, where the run would otherwise end in a MemoryError."""
    done = capped(CAP_BYTES, *[str(tmp_path / a) if a == "cmp" else a
                               for a in args])
    assert done.returncode == 2, done.stderr[-2000:]
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr[-2000:]
    assert "argument --samples-per-second:" in lines[0]
    assert "MB available; at most" in lines[0]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, says", [
    (["--frequency", "1e-6"], "argument --frequency: 1e-06 Hz for --cycles "
                              "5 is 5e+06 s of simulated time a point"),
    (["--frequency", "1", "--cycles", "100000000"],
     "or at most 100000 --cycles"),
])
def test_a_sweep_that_would_take_days_is_refused(tmp_path, args, says):
    out = tmp_path / "out"
    done = mrdamper_here("sweep", "--model", "bw", "--current", "0",
                         "--amplitude", "0.01", *(["--frequency", "1"]
                                                  if "--frequency" not in args
                                                  else []), *args,
                         "--out", str(out))
    assert done.returncode == 2, done.stderr
    assert says in done.stderr and done.stderr.count("\n") == 1, done.stderr
    assert not out.exists()


def test_a_sweep_beyond_the_memory_is_refused(tmp_path):
    """10^5 cycles of 1000 samples at 100 Hz a point, held by each
    worker: refused under a 5 GB cap with the cycles that fit."""
    done = capped(CAP_BYTES, "sweep", "--model", "bw", "--current", "0,1",
                  "--frequency", "100", "--amplitude", "0.01", "--cycles",
                  "100000", "--out", str(tmp_path / "out"))
    assert done.returncode == 2, done.stderr[-2000:]
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "argument --cycles:" in lines[0], done.stderr
    assert "at most" in lines[0]
    assert not (tmp_path / "out").exists()


def test_a_grid_beyond_the_memory_is_refused_before_it_is_built(tmp_path):
    """50,000 points at the measured 93 kB each (and a fifth), 5.6 GB,
    under a 5 GB cap: refused in one line naming the grid and the points
    that fit, before any point is built (20,000 points, 2.2 GB, ran to
    the end under the same cap)."""
    done = capped(CAP_BYTES, "sweep", "--current", "0:5:100", "--frequency",
                  "1:4:100", "--amplitude", "0.01:0.05:5", "--out",
                  str(tmp_path / "out"))
    assert done.returncode == 2, done.stderr[-2000:]
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr[-2000:]
    assert "argument --current: a grid of 50,000 points (100 currents x " \
           "100 frequencies x 5 amplitudes)" in lines[0]
    assert "MB available; at most" in lines[0]
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("args, says", [
    (["sweep", "--current", "0:5:10", "--frequency", "0.1:0.2:10",
      "--amplitude", "0.01", "--cycles", "1000000"],
     "beyond 1e+10 for a sweep"),
    (["tune", "--waveform", "sine", "--global-points", "100000000"],
     "argument --global-points: 100000000 is outside the allowed range"),
    (["tune", "--waveform", "sine", "--local-evaluations", "2000000"],
     "argument --local-evaluations: 2000000 is outside the allowed range"),
])
def test_a_request_of_days_is_refused(tmp_path, args, says):
    done = mrdamper_here(*args, "--out", str(tmp_path / "out"))
    assert done.returncode == 2, done.stderr
    assert says in done.stderr and done.stderr.count("\n") == 1, done.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("vehicle, says", [
    ({"ms": 1e9, "mu": 40, "ks": 20000, "kt": 200000},
     "ms + mu = 1e+09 kg is outside the allowed range: at most 5750 kg"),
    ({"ms": 300, "mu": 60, "ks": 16000, "kt": 1e9},
     "the wheel-hop mode of mu, ks, kt is at 650 Hz"),
    ({"ms": 300, "mu": 60, "ks": 1, "kt": 190000},
     "the body mode of ms, ks, kt is at 0.00919 Hz"),
])
def test_a_vehicle_no_road_vehicle_is_refused(tmp_path, vehicle, says):
    """The modes checked independently: the wheel on kt = 1e9 N/m with
    mu = 60 kg is sqrt(1e9 / 60) / 2 pi = 650 Hz; the body on 1 N/m in
    series with 190 kN/m, 300 kg, 0.00919 Hz."""
    import json
    assert np.sqrt((16000 + 1e9) / 60) / (2 * np.pi) == \
        pytest.approx(650, rel=1e-3)
    path = tmp_path / "car.json"
    path.write_text(json.dumps(vehicle))
    done = mrdamper_here("ride", "--vehicle", str(path), "--road", "bump")
    assert done.returncode == 2, done.stderr
    assert says in done.stderr and done.stderr.count("\n") == 1, done.stderr


def test_a_heavy_truck_corner_is_a_road_vehicle(tmp_path):
    import json
    from mrdamper.studies.suspension import check_vehicle
    truck = {"ms": 4000, "mu": 700, "ks": 400000, "kt": 2000000}
    assert check_vehicle(truck, complete=True) == {
        k: float(v) for k, v in truck.items()}
