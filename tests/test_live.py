"""Runs streamed live to a Rerun viewer: ``--connect URL`` and ``--spawn``
on ``simulate``, ``track`` and ``ride``.

The viewer is the ``rerun`` executable itself, as a server that saves what
it receives (``rerun --port PORT --save FILE``): what a viewer received is
read back from that file and compared with the ``--rrd`` file the same
command wrote. ``--spawn`` is run with a ``rerun`` on ``PATH`` (where
:func:`rerun.spawn` looks for the viewer) that starts that server with the
arguments ``rerun.spawn`` gives, and, where ``xvfb-run`` is, with the real
viewer on a virtual display, whose own server a second client then reads
what the viewer received from (``rerun --connect URL --save FILE``).
"""

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
import rerun as rr
from rerun.chunk import RrdReader

from cli_runner import default_sigint
from mrdamper.reports import live
from test_traces import read_rrd

ROOT = Path(__file__).resolve().parents[1]


def _rerun_binary():
    """The viewer executable itself (not the pip wrapper script, whose
    child a signal would not reach)."""
    try:
        import rerun_cli
        path = Path(rerun_cli.__file__).with_name("rerun")
        if path.exists():
            return str(path)
    except ImportError:
        pass
    return shutil.which("rerun")


RERUN = _rerun_binary()

pytestmark = [
    pytest.mark.skipif(RERUN is None, reason="the rerun executable is missing"),
    # what a server saved of a stream has no footer: the reader says so
    pytest.mark.filterwarnings("ignore:RRD file has no footer")]


def quiet(stderr):
    """Whether ``stderr`` holds nothing but progress lines (no warning of
    the SDK, no line of the viewer's)."""
    return all(" s simulated (" in line for line in stderr.splitlines())


def free_port():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def gone(pid):
    """Whether process ``pid`` has ended (or is only a zombie)."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] == "Z"
    except FileNotFoundError:
        return True
    except OSError:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        return False


def stop(pid, seconds=30):
    """Ctrl-C to the saving server ``pid`` (it then completes its file)
    and wait for it to end; killed if it does not."""
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGINT)
    end = time.monotonic() + seconds
    while not gone(pid):
        if time.monotonic() > end:
            os.kill(pid, signal.SIGKILL)
            raise AssertionError(f"the server {pid} did not stop on Ctrl-C")
        time.sleep(0.1)


class Server:
    """``rerun --port PORT --save FILE``: a gRPC server that viewers and
    SDKs connect to, saving every message it receives."""

    def __init__(self, folder):
        self.port = free_port()
        self.url = live.port_url(self.port)
        Path(folder).mkdir(parents=True, exist_ok=True)
        self.saved = Path(folder) / "received.rrd"
        self.log = Path(folder) / "server.log"
        with open(self.log, "w", encoding="utf-8") as log:
            self.process = subprocess.Popen(
                [RERUN, "--port", str(self.port), "--save", str(self.saved)],
                stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                preexec_fn=default_sigint)
        end = time.monotonic() + 30
        while live.reachable(self.url, timeout=0.2) is not None:
            if self.process.poll() is not None or time.monotonic() > end:
                self.stop()
                raise AssertionError(f"the server did not start: "
                                     f"{self.log.read_text()[-2000:]}")
            time.sleep(0.1)

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
                raise AssertionError("the server did not stop on Ctrl-C")


@pytest.fixture
def server(tmp_path):
    running = Server(tmp_path / "server")
    try:
        yield running
    finally:
        running.stop()


def mrdamper(*args, cwd, env=None, timeout=600):
    """``mrdamper ARGS``, SIGINT at its default (the viewers it spawns are
    stopped by Ctrl-C: :func:`cli_runner.default_sigint`)."""
    return subprocess.run([sys.executable, "-m", "mrdamper.cli", *args],
                          capture_output=True, text=True, cwd=cwd, env=env,
                          timeout=timeout, preexec_fn=default_sigint)


def worktree_env(**extra):
    """The environment of a command run from outside the worktree."""
    path = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    return {**os.environ, "PYTHONPATH": path.rstrip(os.pathsep), **extra}


def blueprint_content(path):
    """Each blueprint of an ``.rrd`` file: its entities and their
    components' values (ids, row ids and times left out)."""
    reader = RrdReader(path)
    found = []
    for store in reader.blueprints():
        rows = []
        for chunk in reader.stream(store=store):
            batch = chunk.to_record_batch()
            values = {name: batch.column(name).to_pylist()
                      for name in batch.schema.names
                      if name not in ("rerun.controls.RowId", "log_time",
                                      "blueprint")}
            rows.append((chunk.entity_path, repr(sorted(values.items()))))
        found.append(sorted(rows))
    return sorted(found)


def view_names(path):
    """The names of every view and container of the last blueprint."""
    reader = RrdReader(path)
    names = set()
    for chunk in reader.stream(store=reader.blueprints()[-1]):
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if name.endswith(":display_name") or name.endswith(":name"):
                names.update(v[0] for v in batch.column(name).to_pylist()
                             if v)
    return names


def assert_same_recording(received, written):
    """What the viewer received is what the file holds: every series and
    curve, value for value, and the same blueprints."""
    with warnings.catch_warnings():
        # a stream saved by the server has no footer
        warnings.simplefilter("ignore")
        got, want = read_rrd(received), read_rrd(written)
        assert sorted(got[0]) == sorted(want[0]) and want[0]
        for path, series in want[0].items():
            np.testing.assert_array_equal(got[0][path]["time"],
                                          series["time"])
            np.testing.assert_array_equal(got[0][path]["scalars"],
                                          series["scalars"])
        assert sorted(got[1]) == sorted(want[1]) and want[1]
        for path, strip in want[1].items():
            np.testing.assert_array_equal(got[1][path], strip)
        assert blueprint_content(received) == blueprint_content(written)
        assert len(RrdReader(received).recordings()) == 1


# -- the form of --connect's URL ---------------------------------------------

URLS = ["rerun+http://127.0.0.1:9876/proxy", "rerun+https://example.com/proxy",
        "rerun://example.com:1234/proxy", "rerun+http://localhost/proxy",
        "rerun+http://[::1]:9876/proxy", "rerun+http://127.0.0.1:9876/proxy/",
        "rerun+http://127.0.0.1:9876/proxy?x=1",
        "RERUN+HTTP://127.0.0.1:9876/proxy", "http://127.0.0.1:9876/proxy",
        "rerun+http://127.0.0.1:9876", "rerun+http://127.0.0.1:9876/",
        "rerun+http://127.0.0.1:99999/proxy", "rerun+http://:9876/proxy",
        "rerun+http://127.0.0.1:abc/proxy", "rerun+http:/127.0.0.1:9876/proxy",
        "rerun+http://127.0.0.1:9876/other", "rerun+grpc://h/proxy",
        " rerun+http://127.0.0.1:9876/proxy", "127.0.0.1:9876", "9876", ""]


def _sdk_takes(url):
    try:
        rr.GrpcSink(url)
    except (RuntimeError, ValueError):
        return False
    return True


@pytest.mark.parametrize("url", URLS)
def test_the_url_check_takes_what_the_sdk_takes(url):
    try:
        live.check_url(url)
        ours = True
    except ValueError:
        ours = False
    assert ours == _sdk_takes(url)


def test_the_url_check_refuses_port_0_which_nothing_listens_on():
    assert _sdk_takes("rerun+http://127.0.0.1:0/proxy")
    with pytest.raises(ValueError, match="port 0"):
        live.check_url("rerun+http://127.0.0.1:0/proxy")


def test_the_address_of_a_url_has_the_sdk_default_ports():
    assert live.address(live.DEFAULT_URL) == ("127.0.0.1", 9876)
    assert live.address("rerun+http://h/proxy") == ("h", 9876)
    assert live.address("rerun://h/proxy") == ("h", 443)
    assert live.address("rerun+https://[::1]:7/proxy") == ("::1", 7)


# -- bad --connect and --spawn: one line, before the run ---------------------

def one_line_error(done, option):
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and option in lines[0], done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize("url", ["http://127.0.0.1:9876/proxy",
                                 "rerun+http://127.0.0.1:9876",
                                 "rerun+http://127.0.0.1:70000/proxy",
                                 "127.0.0.1:9876"])
def test_a_bad_url_is_refused_before_anything_runs(tmp_path, url):
    done = mrdamper("simulate", "--connect", url, "--rrd", "run.rrd",
                    "--csv", "run.csv", cwd=tmp_path,
                    env=worktree_env())
    one_line_error(done, "--connect")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", [["simulate"], ["track", "--waveform",
                                                    "sine"], ["ride"]])
def test_no_viewer_at_the_url_is_one_line_before_the_run(tmp_path, command):
    url = live.port_url(free_port())
    started = time.monotonic()
    done = mrdamper(*command, "--connect", url, "--rrd", "run.rrd",
                    cwd=tmp_path, env=worktree_env())
    one_line_error(done, "--connect")
    assert "nothing listens" in done.stderr
    assert time.monotonic() - started < 60
    assert list(tmp_path.iterdir()) == []


def test_a_viewer_that_does_not_start_is_one_line(tmp_path):
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / "rerun"
    fake.write_text("#!/bin/sh\necho 'Error: no display for the viewer' >&2"
                    "\nexit 1\n")
    fake.chmod(0o755)
    work = tmp_path / "work"
    work.mkdir()
    done = mrdamper("simulate", "--spawn", str(free_port()), "--rrd",
                    "run.rrd", cwd=work, env=worktree_env(
                        PATH=f"{bin_dir}{os.pathsep}{os.environ['PATH']}"))
    one_line_error(done, "--spawn")
    assert "no display for the viewer" in done.stderr
    assert list(work.iterdir()) == []


def test_no_viewer_executable_is_one_line(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    done = mrdamper("ride", "--road", "bump", "--spawn", str(free_port()),
                    cwd=tmp_path, env=worktree_env(PATH=str(empty)))
    one_line_error(done, "--spawn")
    assert "Rerun Viewer executable" in done.stderr


# -- what a viewer receives ---------------------------------------------------

def test_a_chunk_reaches_the_viewer_before_the_run_ends(server):
    """Live: the first chunk of a run is in the viewer while the run is
    still going."""
    from mrdamper.engine.runs import scenario_diagram
    from mrdamper.engine.simulation import Scenario, chunks
    from mrdamper.reports.traces.stream import RunStream
    scenario = Scenario("live/bw_1A", model="bw", inputs={"i": 1.0},
                        duration=3.0)
    arrived = None
    with RunStream(None, scenario.name, urls=[server.url]) as stream:
        pieces = chunks(scenario_diagram(scenario), scenario, rows=1000)
        first = next(pieces)
        stream.log(first)
        stream.rec.flush()
        end = time.monotonic() + 30
        while arrived is None and time.monotonic() < end:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                try:
                    arrived = read_rrd(server.saved)[0].get("/live/bw_1A/F")
                except (OSError, ValueError, RuntimeError):
                    pass
            time.sleep(0.1)
        for piece in pieces:
            stream.log(piece)
    assert stream.lost is None
    assert arrived is not None, "nothing arrived while the run went on"
    np.testing.assert_array_equal(arrived["scalars"], first.outputs["F"])


@pytest.mark.parametrize("command, name", [
    # 60 s at 1000 samples/s: two chunks (50,000 rows each at most)
    (["simulate", "--model", "mbw", "--current", "2", "--duration", "60"],
     "simulate"),
    (["track", "--waveform", "square", "--duration", "6"], "track/square"),
    (["ride", "--road", "bump", "--controller", "skyhook"], "ride")])
def test_connect_streams_what_the_file_holds(tmp_path, server, command,
                                             name):
    done = mrdamper(*command, "--connect", server.url, "--rrd", "run.rrd",
                    cwd=tmp_path, env=worktree_env())
    assert done.returncode == 0, done.stderr
    assert f"streamed the run to the Rerun viewer at {server.url}" in \
        done.stdout
    assert quiet(done.stderr), done.stderr
    server.stop()
    assert_same_recording(server.saved, tmp_path / "run.rrd")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        series, _ = read_rrd(server.saved)
    assert f"/{name}/F" in series and f"/{name}/x" in series
    # the blueprint of the file: the command's views
    names = view_names(server.saved)
    assert "about" in names and any(n.startswith("F:") for n in names)
    if command[0] == "simulate":
        # two chunks: the views of the first chunk while the run streamed,
        # then the final ones
        assert len(RrdReader(server.saved).blueprints()) == 2
        assert f"/{name}/F_vs_xdot/part_00001" in read_rrd(server.saved)[1]


def test_spawn_starts_the_viewer_on_path_and_streams_to_it(tmp_path):
    """``--spawn PORT``: ``rerun`` found on PATH, started with rerun.spawn's
    arguments on PORT, detached (the command's output closes when it
    ends), fed the run; without --rrd, what it received is what
    ``--rrd`` writes."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    pid_file, args_file = tmp_path / "viewer.pid", tmp_path / "viewer.args"
    received = tmp_path / "received.rrd"
    wrapper = bin_dir / "rerun"
    wrapper.write_text(f"#!/bin/sh\necho $$ > '{pid_file}'\n"
                       f"echo \"$@\" > '{args_file}'\n"
                       f"exec '{RERUN}' \"$@\" --save '{received}'\n")
    wrapper.chmod(0o755)
    port = free_port()
    options = ["simulate", "--current", "3", "--duration", "5"]
    env = worktree_env(PATH=f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    try:
        done = mrdamper(*options, "--spawn", str(port), cwd=tmp_path,
                        env=env, timeout=300)
        assert done.returncode == 0, done.stderr
        assert f"streamed the run to the Rerun viewer at " \
               f"rerun+http://127.0.0.1:{port}/proxy" in done.stdout
        assert quiet(done.stderr), done.stderr
        arguments = args_file.read_text().split()
        assert f"--port={port}" in arguments
        assert "--expect-data-soon" in arguments
    finally:
        if pid_file.exists():
            stop(int(pid_file.read_text()))
    written = mrdamper(*options, "--rrd", "run.rrd", cwd=tmp_path, env=env)
    assert written.returncode == 0, written.stderr
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        got, want = read_rrd(received), read_rrd(tmp_path / "run.rrd")
    assert sorted(got[0]) == sorted(want[0])
    for path, series in want[0].items():
        np.testing.assert_array_equal(got[0][path]["scalars"],
                                      series["scalars"])
    for path, strip in want[1].items():
        np.testing.assert_array_equal(got[1][path], strip)
    assert view_names(received) == view_names(tmp_path / "run.rrd")


def test_spawn_uses_a_viewer_already_listening(tmp_path, server):
    """As rerun.spawn does: a viewer on the port is used, none started
    (there is no rerun on PATH here)."""
    empty = tmp_path / "empty"
    empty.mkdir()
    done = mrdamper("ride", "--road", "bump", "--spawn", str(server.port),
                    cwd=tmp_path, env=worktree_env(PATH=str(empty)))
    assert done.returncode == 0, done.stderr
    server.stop()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert "/ride/zs" in read_rrd(server.saved)[0]


def test_a_viewer_lost_during_the_run_is_one_line_and_the_files_stay(
        tmp_path, server):
    """The viewer ends while a long run streams: exit status 1, one line
    naming it, and the --rrd and --csv files complete."""
    process = subprocess.Popen(
        [sys.executable, "-m", "mrdamper.cli", "simulate", "--duration",
         "200", "--connect", server.url, "--rrd", "run.rrd", "--csv",
         "run.csv"], cwd=tmp_path, env=worktree_env(),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        end = time.monotonic() + 300
        while True:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                try:
                    if "/simulate/F" in read_rrd(server.saved)[0]:
                        break
                except (OSError, ValueError, RuntimeError):
                    pass
            assert process.poll() is None, "the run ended before the test"
            assert time.monotonic() < end
            time.sleep(0.05)
        server.process.kill()
        server.process.wait()
        out, err = process.communicate(timeout=600)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    if process.returncode == 0:
        pytest.skip("the run was sent whole before the server ended")
    assert process.returncode == 1, err
    lines = [line for line in err.splitlines() if not quiet(line)]
    assert len(lines) == 1 and "did not receive the whole run" in lines[0], err
    assert server.url in lines[0] and "Traceback" not in err
    series, _ = read_rrd(tmp_path / "run.rrd")
    assert len(series["/simulate/F"]["time"]) == 200_001
    assert len((tmp_path / "run.csv").read_text().splitlines()) == 200_002


def test_track_in_chunks_is_the_whole_run(monkeypatch):
    """``track`` with a viewer or --rrd runs the loop chunk by chunk: the
    chunks join into the run of the whole, and the score is the same."""
    import functools
    from mrdamper.engine import simulation
    from mrdamper.studies.tracking import score_run, tracking_scenario
    scenario = tracking_scenario("square", duration=4.0)
    whole, score = score_run(scenario)
    monkeypatch.setattr(simulation, "chunks",
                        functools.partial(simulation.chunks, rows=1))
    parts = []
    trace, chunked_score = score_run(scenario, on_chunk=parts.append)
    assert len(parts) > 2
    assert chunked_score == score
    np.testing.assert_array_equal(
        np.concatenate([p.time for p in parts]), whole.time)
    for name in ("Fc", "F", "i", "x"):
        np.testing.assert_array_equal(
            np.concatenate([p.outputs[name] for p in parts]),
            whole.outputs[name])
        np.testing.assert_array_equal(trace.outputs[name], whole.outputs[name])


def _quoted(start):
    """The message of docs/bad-input.md's table that starts with
    ``start``."""
    from documented import quoted_answers
    found = [q for q in quoted_answers() if q.startswith(start)]
    assert len(found) == 1, start
    return found[0]


def test_the_bad_input_table_quotes_the_viewer_messages(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    port = free_port()
    cases = [
        (["--connect", "http://127.0.0.1:9876/proxy"], {},
         _quoted("argument --connect: 'http")),
        (["--connect", live.port_url(port)], {},
         _quoted("argument --connect: no Rerun viewer").replace(
             "9876", str(port))),
        (["--spawn", str(port)], {"PATH": str(empty)},
         _quoted("argument --spawn: cannot start"))]
    for options, env, message in cases:
        done = mrdamper("simulate", *options, cwd=tmp_path,
                        env=worktree_env(**env))
        assert done.returncode == 2
        assert done.stderr == f"mrdamper simulate: error: {message}\n"


XVFB_RUN = shutil.which("xvfb-run")

#: Run under xvfb-run by the test below: ``mrdamper ... --spawn PORT`` (a
#: real viewer window, on the virtual display), then a copy of what that
#: viewer's own server received, read back through it as a second viewer
#: would (``rerun --connect URL --save FILE``), then the viewer closed.
DRIVER = r'''
import json, os, signal, subprocess, sys, time
signal.signal(signal.SIGINT, signal.SIG_DFL)   # the copy is stopped by Ctrl-C
work, rerun, port, command = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
done = subprocess.run([sys.executable, "-m", "mrdamper.cli", *command,
                       "--spawn", port], capture_output=True, text=True,
                      cwd=work, timeout=600)
result = {"returncode": done.returncode, "stdout": done.stdout,
          "stderr": done.stderr, "viewer_alive": False}
pid_file = os.path.join(work, "viewer.pid")
copied = os.path.join(work, "copy.rrd")
try:
    if done.returncode == 0:
        copy = subprocess.Popen(
            [rerun, "--connect", f"rerun+http://127.0.0.1:{port}/proxy",
             "--port", "0", "--save", copied],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True)
        # until the copy has stopped growing for 2 s
        sizes, end = [], time.monotonic() + 120
        while time.monotonic() < end and not (
                len(sizes) > 4 and sizes[-1] > 0 and len(set(sizes[-5:])) == 1):
            time.sleep(0.5)
            sizes.append(os.path.getsize(copied)
                         if os.path.exists(copied) else 0)
        copy.send_signal(signal.SIGINT)
        result["copy"] = copy.wait(timeout=60)
finally:
    if os.path.exists(pid_file):
        try:
            os.kill(int(open(pid_file).read()), signal.SIGTERM)
            result["viewer_alive"] = True
        except ProcessLookupError:
            pass
print(json.dumps(result))
'''


@pytest.mark.skipif(XVFB_RUN is None, reason="xvfb-run is missing (Debian "
                    "package xvfb, see .ci/setup): a viewer window needs an "
                    "X display")
def test_spawn_opens_a_real_viewer_that_receives_the_run(tmp_path):
    """The real Rerun viewer, spawned by ``--spawn`` on a virtual display:
    the command ends (exit 0) with the viewer still open, and what the
    viewer received, read back from its own server, is the --rrd file."""
    import json
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    pid_file = tmp_path / "viewer.pid"
    wrapper = bin_dir / "rerun"
    # records the viewer's pid (to close it), then is the viewer
    wrapper.write_text(f"#!/bin/sh\necho $$ > '{pid_file}'\n"
                       f"exec '{RERUN}' \"$@\"\n")
    wrapper.chmod(0o755)
    driver = tmp_path / "driver.py"
    driver.write_text(DRIVER)
    home = tmp_path / "home"
    home.mkdir(mode=0o700)
    env = worktree_env(PATH=f"{bin_dir}{os.pathsep}{os.environ['PATH']}",
                       HOME=str(home), XDG_RUNTIME_DIR=str(home),
                       XDG_DATA_HOME=str(home / "data"),
                       XDG_CONFIG_HOME=str(home / "config"))
    port = free_port()
    done = subprocess.run(
        [XVFB_RUN, "-a", "-s", "-screen 0 1280x800x24", sys.executable,
         str(driver), str(tmp_path), RERUN, str(port), "simulate",
         "--current", "2", "--duration", "60", "--rrd", "run.rrd"],
        capture_output=True, text=True, env=env, cwd=tmp_path, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert result["returncode"] == 0, result["stderr"]
    assert "streamed the run to the Rerun viewer" in result["stdout"]
    assert quiet(result["stderr"]), result["stderr"]
    assert result["viewer_alive"], "the viewer closed with the command"
    assert_same_recording(tmp_path / "copy.rrd", tmp_path / "run.rrd")
