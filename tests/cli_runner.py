"""Run the ``mrdamper`` command line in a process of its own, as a user
would, and follow a running one by what it prints."""

import atexit
import json
import os
import queue
import select
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

#: The forking server of :mod:`forked_cli`, started by the first command a
#: test process runs: (process, socket path).
_FORKER = []


def default_sigint():
    """SIGINT's default disposition, for a child the test stops by Ctrl-C
    (``preexec_fn``, or first thing in a forked child): a suite started
    with SIGINT ignored (``nohup``, a CI runner) passes the ignoring on to
    every child, and a command that ignores Ctrl-C cannot be tested on
    it; with the default, a Python child installs its KeyboardInterrupt
    handler again."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def fresh_mrdamper(*args, cwd=None, timeout=900):
    """``python -m mrdamper.cli ARGS`` in a new interpreter: the finished
    process, output text."""
    return subprocess.run([sys.executable, "-m", "mrdamper.cli", *args],
                          capture_output=True, text=True, cwd=cwd,
                          timeout=timeout)


def _forker():
    """The running :mod:`forked_cli` server's socket path, started on the
    first call (and again if it ended)."""
    if _FORKER and _FORKER[0][0].poll() is None:
        return _FORKER[0][1]
    _FORKER.clear()
    path = tempfile.mktemp(prefix="mrdamper-cli-", suffix=".sock",
                           dir="/tmp")
    process = subprocess.Popen(
        [sys.executable, str(Path(__file__).with_name("forked_cli.py")),
         path], stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, text=True)
    if process.stdout.readline().strip() != "ready":
        process.kill()
        raise RuntimeError("the forking command-line server did not start")
    atexit.register(process.kill)
    _FORKER.append((process, path))
    return path


def mrdamper(*args, cwd=None, timeout=900):
    """``mrdamper ARGS`` in a process of its own, forked from one that has
    the command line's modules imported (:mod:`forked_cli`; with
    ``MRDAMPER_TEST_FRESH=1``, a new interpreter, :func:`fresh_mrdamper`):
    the finished process, output text. Raises
    ``subprocess.TimeoutExpired`` (after killing it) as ``subprocess.run``
    does."""
    if os.environ.get("MRDAMPER_TEST_FRESH") == "1":
        return fresh_mrdamper(*args, cwd=cwd, timeout=timeout)
    args = [str(a) for a in args]
    command = ["mrdamper", *args]
    with tempfile.TemporaryDirectory(prefix="mrdamper-cli-") as folder:
        out, err = Path(folder, "stdout"), Path(folder, "stderr")
        out.touch()
        err.touch()
        request = {"args": args, "cwd": os.fspath(cwd or os.getcwd()),
                   "env": dict(os.environ), "stdout": str(out),
                   "stderr": str(err)}
        conn = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        conn.connect(_forker())
        conn.sendall(json.dumps(request).encode())
        conn.shutdown(socket.SHUT_WR)
        deadline = time.monotonic() + timeout
        pid, code, received = None, None, b""
        with conn:
            while code is None:
                conn.settimeout(max(deadline - time.monotonic(), 0.001))
                try:
                    chunk = conn.recv(4096)
                except socket.timeout:
                    if pid is not None:
                        try:
                            os.kill(pid, signal.SIGKILL)
                        except ProcessLookupError:
                            pass
                    raise subprocess.TimeoutExpired(
                        command, timeout, out.read_text(errors="replace"),
                        err.read_text(errors="replace")) from None
                if not chunk:
                    break
                received += chunk
                for line in received.decode().splitlines():
                    word, _, value = line.partition(" ")
                    if word == "pid":
                        pid = int(value)
                    elif word == "code":
                        code = int(value)
        stdout = out.read_text(errors="replace")
        stderr = err.read_text(errors="replace")
    if code is None:        # ended by a signal before it could say
        code = -signal.SIGKILL
    return subprocess.CompletedProcess(command, code, stdout, stderr)


def main_exit(argv):
    """``mrdamper.cli.main(argv)`` in this process: its exit status,
    argparse's exits included (for checks of bad input, which end before
    any work, without a process start each)."""
    from mrdamper.cli import main
    try:
        return main(argv)
    except SystemExit as stop:
        return stop.code


def mrdamper_here(*args, cwd=None):
    """:func:`mrdamper` run in this process (its main, as a new process
    runs it, its standard streams captured): for bad input, refused before
    any work, without a process start per case. Returns the same
    ``CompletedProcess``."""
    import contextlib
    import io
    out, err = io.StringIO(), io.StringIO()
    before = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main_exit([str(a) for a in args])
    finally:
        os.chdir(before)
    return subprocess.CompletedProcess(["mrdamper", *map(str, args)],
                                       code, out.getvalue(), err.getvalue())


class Lines:
    """The lines a running process writes on ``stream`` (a text pipe),
    read by a thread as they come, so that a test waits for what the
    process says instead of sleeping."""

    def __init__(self, stream):
        self.seen, self._queue = [], queue.Queue()
        threading.Thread(target=self._read, args=(stream,),
                         daemon=True).start()

    def _read(self, stream):
        for line in stream:
            self._queue.put(line)
        self._queue.put(None)

    def until(self, predicate, timeout=600):
        """Block until a line satisfies ``predicate``; return it. Fails if
        the stream ends first or ``timeout`` s pass."""
        deadline = time.monotonic() + timeout
        while True:
            try:
                line = self._queue.get(timeout=max(
                    deadline - time.monotonic(), 0.0))
            except queue.Empty:
                raise AssertionError(f"no such line within {timeout} s; "
                                     f"seen: {self.seen[-5:]}") from None
            if line is None:
                raise AssertionError(f"the stream ended first; seen: "
                                     f"{self.seen[-5:]}")
            self.seen.append(line)
            if predicate(line):
                return line


def exit_watch(pids):
    """Pidfds of ``pids`` (Linux), opened now, so that their exit can be
    waited for later without a reused pid being mistaken for them."""
    fds = {}
    for pid in pids:
        try:
            fds[pid] = os.pidfd_open(pid)
        except ProcessLookupError:
            pass
    return fds


def still_running_after(fds, timeout):
    """Wait up to ``timeout`` s for the processes of ``fds``
    (:func:`exit_watch`) to end; the pids that have not."""
    poller = select.poll()
    for fd in fds.values():
        poller.register(fd, select.POLLIN)
    pending = dict(fds)
    deadline = time.monotonic() + timeout
    while pending and time.monotonic() < deadline:
        for fd, _ in poller.poll(max(deadline - time.monotonic(), 0) * 1000):
            poller.unregister(fd)
            pending = {p: f for p, f in pending.items() if f != fd}
    for fd in fds.values():
        os.close(fd)
    return sorted(pending)
