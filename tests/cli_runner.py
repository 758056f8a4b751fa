"""Run the ``mrdamper`` command line in a fresh process, as a user would,
and follow a running one by what it prints."""

import os
import queue
import select
import subprocess
import sys
import threading
import time


def mrdamper(*args, cwd=None, timeout=900):
    """``python -m mrdamper.cli ARGS``: the finished process, output text."""
    return subprocess.run([sys.executable, "-m", "mrdamper.cli", *args],
                          capture_output=True, text=True, cwd=cwd,
                          timeout=timeout)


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
