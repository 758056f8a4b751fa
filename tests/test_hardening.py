"""Determinism and interrupted runs of ``mrdamper reproduce``."""

import hashlib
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


@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGINT],
                         ids=["killed", "interrupted"])
def test_stopped_run_leaves_the_previous_output_intact(reproduced, tmp_path,
                                                       how):
    """A reproduce killed (no clean-up possible) or interrupted (Ctrl-C)
    midway, while it simulates, leaves the earlier output as it was; an
    interrupted one also removes its staging folder."""
    previous, _, _ = reproduced
    out = tmp_path / "out"
    shutil.copytree(previous, out)
    before = digest(out)
    run = reproduce(out)
    time.sleep(4.0)
    assert run.poll() is None, "reproduce finished before it could be stopped"
    run.send_signal(how)
    run.wait(timeout=60)
    assert run.returncode != 0
    assert digest(out) == before
    if how == signal.SIGINT:
        assert [p.name for p in tmp_path.iterdir()] == ["out"]
