"""Determinism and interrupted runs of ``mrdamper reproduce``."""

import hashlib
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from cli_runner import Lines, default_sigint, exit_watch, still_running_after
from conftest import reproduce_command


@pytest.fixture
def reproduce(reproduced_references, session_cache):
    """Start ``mrdamper reproduce`` as the session's (the short
    quarter-car study, the default backend, the same references), every
    section run again (``--fresh``, whatever the session cached),
    SIGINT at its default (:func:`cli_runner.default_sigint`)."""
    def start(out):
        return subprocess.Popen(
            reproduce_command(out, reproduced_references) + ["--fresh"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env=session_cache, preexec_fn=default_sigint)
    return start


def children(pid):
    """Process ids whose parent is ``pid`` (Linux's /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def digest(folder):
    """Every file below ``folder`` with the SHA-256 of its bytes."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_two_runs_give_byte_identical_results(reproduced, reproduce,
                                               tmp_path):
    first, results, _ = reproduced
    again = reproduce(tmp_path / "out")
    _, err = again.communicate(timeout=1800)
    assert again.returncode == 0, err
    a = (first / "results.json").read_bytes()
    b = (tmp_path / "out" / "results.json").read_bytes()
    assert a == b
    assert str(tmp_path) not in b.decode() and str(first) not in a.decode()


@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGINT,
                                 signal.SIGTERM],
                         ids=["killed", "interrupted", "terminated"])
def test_stopped_run_leaves_the_previous_output_intact(reproduced, reproduce,
                                                       tmp_path, how):
    """A reproduce killed (no clean-up possible) or interrupted (Ctrl-C)
    midway, while it simulates, leaves the earlier output as it was; an
    interrupted one also removes its staging folder."""
    previous, _, _ = reproduced
    out = tmp_path / "out"
    shutil.copytree(previous, out)
    before = digest(out)
    run = reproduce(out)
    # stopped once it says its worker processes are running
    Lines(run.stderr).until(lambda line: line.startswith("workers: "))
    assert run.poll() is None, "reproduce finished before it could be stopped"
    workers = children(run.pid)
    assert workers, "reproduce had no worker processes when it was stopped"
    watch = exit_watch(workers)
    run.send_signal(how)
    run.wait(timeout=60)
    assert run.returncode != 0
    assert digest(out) == before
    # and its worker processes do not outlive it
    assert still_running_after(watch, timeout=10) == []
    if how != signal.SIGKILL:
        # cleaned up: no staging folder left beside the output
        assert [p.name for p in tmp_path.iterdir()] == ["out"]
