"""Determinism and interrupted runs of ``mrdamper reproduce``."""

import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest


def reproduce(out, **kwargs):
    return subprocess.Popen([sys.executable, "-m", "mrdamper.cli", "reproduce",
                             "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kwargs)


def digest(folder):
    """Every file below ``folder`` with the SHA-256 of its bytes."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_two_runs_give_byte_identical_results(reproduced, tmp_path):
    first, results, _ = reproduced
    again = reproduce(tmp_path / "out")
    _, err = again.communicate(timeout=1800)
    assert again.returncode == 0, err
    a = (first / "results.json").read_bytes()
    b = (tmp_path / "out" / "results.json").read_bytes()
    assert a == b
    assert str(tmp_path) not in b.decode() and str(first) not in a.decode()


def test_killed_run_leaves_the_previous_output_intact(reproduced, tmp_path):
    previous, _, _ = reproduced
    out = tmp_path / "out"
    shutil.copytree(previous, out)
    before = digest(out)
    run = reproduce(out)
    time.sleep(4.0)                       # midway: simulations, no writing yet
    assert run.poll() is None, "reproduce finished before it could be killed"
    run.send_signal(signal.SIGKILL)
    run.wait(timeout=60)
    assert digest(out) == before


def test_interrupted_run_leaves_the_previous_output_intact(reproduced, tmp_path):
    previous, _, _ = reproduced
    out = tmp_path / "out"
    shutil.copytree(previous, out)
    before = digest(out)
    run = reproduce(out)
    time.sleep(4.0)
    run.send_signal(signal.SIGINT)        # Ctrl-C
    run.wait(timeout=60)
    assert run.returncode != 0
    assert digest(out) == before
    leftovers = [p for p in tmp_path.iterdir() if p.name != "out"]
    assert leftovers == []
