"""``mrdamper track`` and ``mrdamper tune`` as a user meets them."""

import csv

import numpy as np
import pytest

from flat_models import flat_tracking
from cli_runner import mrdamper, mrdamper_here




def test_track_writes_the_csv(tmp_path):
    path = tmp_path / "track.csv"
    done = mrdamper("track", "--waveform", "sawtooth", "--gain-b", "0.004",
                    "--gain-g", "0.2", "--duration", "7", "--csv", str(path))
    assert done.returncode == 0, done.stderr
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["t", "x", "xdot", "Fc", "F", "i", "u", "z"]
    data = np.array(rows[1:], dtype=float)
    assert len(data) >= 7000
    Fc, F, i = flat_tracking("sawtooth", 0.004, 0.2, data[:, 0])
    assert np.allclose(data[:, 3], Fc, atol=1e-6)
    assert np.allclose(data[:, 4], F, atol=1e-6 * np.abs(F).max())
    assert "RMS error" in done.stdout


def test_track_defaults_to_the_thesis_gains():
    done = mrdamper("track", "--waveform", "square")
    assert done.returncode == 0, done.stderr
    assert "B = -10" in done.stdout and "G = 100" in done.stdout


GAINS = [
    (["--waveform", "sine", "--gain-b", "nan"], "--gain-b"),
    (["--waveform", "sine", "--gain-g", "inf"], "--gain-g"),
    (["--waveform", "sine", "--gain-b", "x"], "--gain-b"),
]

BAD = [
    (["--waveform", "triangle"], "--waveform"),
    ([], "--waveform"),
    (["--waveform", "sine", "--i-min", "3", "--i-max", "1"], "--i-min"),
    (["--waveform", "sine", "--i-max", "nan"], "--i-max"),
    (["--waveform", "sine", "--force-amplitude", "0"], "--force-amplitude"),
    (["--waveform", "sine", "--force-amplitude", "-950"],
     "--force-amplitude"),
    (["--waveform", "sine", "--amplitude", "-0.1"], "--amplitude"),
    (["--waveform", "sine", "--omega", "0"], "--omega"),
    (["--waveform", "sine", "--period", "0"], "--period"),
    (["--waveform", "sine", "--period", "-6"], "--period"),
    (["--waveform", "sine", "--model", "lugre"], "--model"),
    (["--waveform", "sine", "--duration", "0"], "--duration"),
    (["--waveform", "sine", "--motion", "missing.csv"], "--period"),
]


@pytest.mark.parametrize("command, args, option",
                         [("track", a, o) for a, o in BAD + GAINS]
                         + [("tune", a, o) for a, o in BAD])
def test_bad_input_exits_2_naming_the_option(tmp_path, command, args, option):
    extra = ["--csv", str(tmp_path / "out.csv")] if command == "track" else []
    done = mrdamper_here(command, *args, *extra)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and option in lines[0], done.stderr
    assert list(tmp_path.iterdir()) == []


OTHER_BAD = [
    (["tune", "--waveform", "sine", "--global-points", "0"], "--global-points"),
    (["tune", "--waveform", "sine", "--local-evaluations", "-3"],
     "--local-evaluations"),
    (["tune", "--waveform", "sine", "--seed", "-1"], "--seed"),
    (["tune", "--waveform", "sine", "--seed", "1.5"], "--seed"),
    (["bench", "--repeat", "0"], "--repeat"),
    (["bench", "--duration", "-1"], "--duration"),
]


@pytest.mark.parametrize("args, option", OTHER_BAD)
def test_other_bad_options_exit_2(tmp_path, args, option):
    done = mrdamper_here(*args, cwd=tmp_path)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and option in lines[0], done.stderr
    assert list(tmp_path.iterdir()) == []


def test_reproduce_into_a_file_is_refused(tmp_path):
    target = tmp_path / "results.txt"
    target.write_text("not a folder\n")
    done = mrdamper("reproduce", "--out", str(target), timeout=120)
    assert done.returncode == 2 and "--out" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert target.read_text() == "not a folder\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.txt"]


def test_track_under_another_excitation(tmp_path):
    """``--amplitude`` and ``--omega`` are the excitation's: the desired
    force takes its period, pi s at 2 rad/s."""
    path = tmp_path / "track.csv"
    done = mrdamper("track", "--waveform", "sine", "--amplitude", "0.5",
                    "--omega", "2", "--gain-b", "0.004", "--gain-g", "0.5",
                    "--duration", "4", "--csv", str(path))
    assert done.returncode == 0, done.stderr
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    data = np.array(rows[1:], dtype=float)
    t = data[:, 0]
    assert np.allclose(data[:, 1], 0.5 * np.sin(2 * t), atol=1e-9)
    Fc, F, i = flat_tracking("sine", 0.004, 0.5, t, X=0.5, w=2.0,
                             period=np.pi)
    assert np.allclose(data[:, 3], Fc, atol=1e-6)
    assert np.allclose(data[:, 4], F, atol=1e-5 * np.abs(F).max())


def test_tune_writes_its_result(tmp_path):
    out = tmp_path / "tuned.json"
    done = mrdamper("tune", "--waveform", "sine", "--global-points", "3",
                    "--local-evaluations", "2", "--out", str(out),
                    timeout=600)
    assert done.returncode == 0, done.stderr
    import json
    result = json.loads(out.read_text())
    assert result["waveform"] == "sine" and result["evaluations"] == 5
    # the written score is the tuned gains' over whole periods, recomputed
    score = result["score"]
    t = np.linspace(score["window_start_s"], score["window_end_s"], 2001)
    Fc, F, _ = flat_tracking("sine", result["gain_b"], result["gain_g"], t)
    assert score["rms_error_N"] == pytest.approx(
        np.sqrt(np.trapezoid((F - Fc) ** 2, t) / (t[-1] - t[0])), rel=1e-3)
