"""Ctrl-C and SIGTERM as a user gives them: typed into a pseudo-terminal
(the terminal sends SIGINT to the whole foreground process group, the
command's worker processes included), or sent by ``kill``. Each command
ends with one line, exit 130 (143 for SIGTERM), no traceback, and no
partial output."""

import os
import pty
import re
import select
import signal
import sys
import time

import pytest

from cli_runner import default_sigint


def run_on_a_terminal(args, when, cwd, send=b"\x03", timeout=120):
    """``mrdamper ARGS`` on a new pseudo-terminal; once its output holds
    ``when``, ``send`` is typed (Ctrl-C by default) or, for an int, that
    signal is sent to it. Returns (exit status, everything it wrote)."""
    pid, fd = pty.fork()
    if pid == 0:                                    # the child: the command
        default_sigint()
        os.chdir(cwd)
        os.execv(sys.executable, [sys.executable, "-m", "mrdamper.cli",
                                  *args])
    seen, sent = b"", False
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline:
            ready, _, _ = select.select([fd], [], [], 0.5)
            if ready:
                try:
                    chunk = os.read(fd, 65536)
                except OSError:                     # the child is gone
                    break
                if not chunk:
                    break
                seen += chunk
            if not sent and when.encode() in seen:
                if isinstance(send, int):
                    os.kill(pid, send)
                else:
                    os.write(fd, send)
                sent = True
        else:
            os.kill(pid, signal.SIGKILL)
            raise AssertionError(f"no end within {timeout} s: {seen[-500:]!r}")
    finally:
        _, status = os.waitpid(pid, 0)
        os.close(fd)
    assert sent, f"never saw {when!r}: {seen[-500:]!r}"
    return os.waitstatus_to_exitcode(status), seen.decode(errors="replace")


#: A terminal's colour and style codes, which show nothing.
ESCAPES = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


def lines_after_the_stop(text, when):
    """The visible lines written after the one holding ``when`` (the
    progress up to the stop is the command's own), echoed ^C and the
    terminal's style codes left out."""
    after = ESCAPES.sub("", text[text.index(when):]).splitlines()[1:]
    return [line for line in after if line.strip() and line.strip() != "^C"]


@pytest.mark.parametrize("how, code, word", [
    (b"\x03", 130, "interrupted"),
    (signal.SIGTERM, 143, "terminated"),
], ids=["ctrl-c", "sigterm"])
def test_a_sweep_stopped_is_one_line(tmp_path, how, code, word):
    out = tmp_path / "out"
    status, text = run_on_a_terminal(
        # 605 points, about 20 s: it cannot end before the stop comes,
        # however late a loaded machine lets this test read its output
        ["sweep", "--model", "bw", "--current", "0:5:11", "--frequency",
         "0.5:4:11", "--amplitude", "0.01,0.02,0.03,0.04,0.05", "--out",
         str(out)],
        when="points", cwd=tmp_path, send=how)
    assert status == code, text[-2000:]
    assert "Traceback" not in text and "KeyboardInterrupt" not in text, \
        text[-3000:]
    after = [line for line in lines_after_the_stop(text, "points")
             if not line.startswith("sweep: [")]
    assert len(after) == 1 and word in after[0], after
    # the points done so far stay for a resume; nothing else is written
    assert not out.exists() or sorted(p.name for p in out.iterdir()) in (
        [], ["points"])


@pytest.mark.parametrize("how, code, word", [
    (b"\x03", 130, "interrupted"),
    (signal.SIGTERM, 143, "terminated"),
], ids=["ctrl-c", "sigterm"])
def test_a_long_simulate_stopped_is_one_line_and_no_file(tmp_path, how,
                                                         code, word):
    status, text = run_on_a_terminal(
        ["simulate", "--duration", "10000", "--csv", "run.csv"],
        when="simulate: [", cwd=tmp_path, send=how)
    assert status == code, text[-2000:]
    assert "Traceback" not in text, text[-3000:]
    after = [line for line in lines_after_the_stop(text, "simulate: [")
             if not line.startswith("simulate: [")]
    assert len(after) == 1 and word in after[0], after
    assert list(tmp_path.iterdir()) == []


def test_a_stop_numba_turned_into_another_error_still_stops_the_command():
    """A Ctrl-C that lands while numba unboxes a compiled call's arguments
    can come out as a TypeError ("_get_jit_address() missing 1 required
    positional argument", seen once in CI): the stop the handler raised
    stands for it; without one, the error is an error; a stop in the
    error's cause chain is that stop."""
    from mrdamper import cli
    stop = KeyboardInterrupt()
    lost = TypeError("_get_jit_address() missing 1 required positional "
                     "argument: 'sig'")
    assert cli._stop_behind(lost, [stop]) is stop
    assert cli._stop_behind(TypeError("a bug"), []) is None
    chained = SystemError("returned a result with an exception set")
    chained.__cause__ = term = cli.Terminated()
    assert cli._stop_behind(chained, [stop]) is term


def test_the_interrupt_handler_records_the_stop_it_raises():
    from mrdamper import cli
    cli.SIGNALLED.clear()
    with pytest.raises(KeyboardInterrupt) as raised:
        cli._interrupt(signal.SIGINT, None)
    assert cli.SIGNALLED == [raised.value]
    cli.SIGNALLED.clear()
