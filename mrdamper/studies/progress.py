"""The one progress reporter of every long command (``simulate``,
``ride``, ``sweep``, ``reproduce``): a line on standard error per step of
the work, in one form everywhere::

    sweep: [#######.......................] 3/12 points (25 %), 2 s elapsed, about 6 s left
    quarter car: [#.............................] 1/24 runs (4 %), 5 s elapsed, about 115 s left: quarter_car/C/passive_0_A in 5.4 s

Safe to call from several threads (a pool's callbacks report runs as
they end).
"""

import math
import sys
import threading
import time

#: Characters of the bar.
WIDTH = 30


class LineStream:
    """``stream`` written a whole line at a time, whichever thread writes:
    ``print`` writes its text and its newline in two calls, so that two
    threads printing at once could put one's line inside the other's.
    Each thread's text is held until its newline, then the line is written
    and flushed under one lock."""

    def __init__(self, stream):
        self.stream = stream
        self._lock = threading.Lock()
        self._held = threading.local()

    def write(self, text):
        held = getattr(self._held, "text", "") + text
        *lines, self._held.text = held.split("\n")
        if lines:
            with self._lock:
                self.stream.write("".join(line + "\n" for line in lines))
                self.stream.flush()
        return len(text)

    def flush(self):
        with self._lock:
            self.stream.flush()

    def __getattr__(self, name):
        return getattr(self.stream, name)


class Progress:
    """Progress of ``total`` units of work (``unit``: "points", "runs",
    "s simulated"), reported under ``label``.

    ``done`` counts what was there before (a resumed sweep). A line is
    printed at most every ``every_s`` seconds, and not before ``after_s``
    (a run that ends quickly says nothing); once past ``after_s``, the
    last unit is always reported.

    The time left is every unit not yet done, those still queued or
    waiting on other work (the quarter car's runs of the measured damper
    wait on its fit) counted alike, at the rate at which the work went
    while it ran. When the units say how long each took
    (``advance(seconds=...)``), the rate's clock counts only the time in
    which at least one of them was running (the union of their spans,
    runs side by side on a pool counted once): the time they waited in a
    pool's queue behind other work, or on work they need, is not charged
    to the units (charged, it made the quarter car's first runs promise
    an hour for a few minutes' work). Without those seconds the clock is
    the time since the start.
    """

    def __init__(self, label, total, unit, stream=None, done=0,
                 after_s=0.0, every_s=0.0, clock=time.monotonic):
        self.label, self.total, self.unit = label, total, unit
        self.stream = stream or sys.stderr
        self.done, self.fresh = done, 0
        self.after_s, self.every_s = after_s, every_s
        self.clock = clock
        self.start, self.last = clock(), None
        self.spans = []
        self.lock = threading.Lock()

    def advance(self, count=1, what=None, seconds=None):
        """``count`` more units done; ``what`` (the unit's name and time)
        ends the line; ``seconds``, how long they ran until now (a run's
        time in its worker), for the rate of the time left."""
        with self.lock:
            if seconds is not None:
                now = self.clock()
                self.spans.append((now - seconds, now))
            self._report(self.done + count, count, what)

    def at(self, done, what=None):
        """``done`` units done in all (a simulated time)."""
        with self.lock:
            self._report(done, done - self.done, what)

    def say(self, text):
        """A line of its own under the label."""
        print(f"{self.label}: {text}", file=self.stream, flush=True)

    def line(self, now):
        """The progress line at time ``now``."""
        share = min(self.done / self.total, 1.0) if self.total else 1.0
        elapsed = now - self.start
        working = busy_time(self.spans) if self.spans else elapsed
        left = (working / self.fresh * (self.total - self.done)
                if self.fresh > 0 else math.nan)
        return (f"{self.label}: [{'#' * int(round(share * WIDTH)):.<{WIDTH}}]"
                f" {_number(self.done)}/{_number(self.total)} {self.unit} "
                f"({100 * share:.0f} %), {elapsed:.0f} s elapsed, about "
                f"{left:.0f} s left")

    def _report(self, done, count, what):
        self.done, self.fresh = done, self.fresh + count
        now = self.clock()
        finished = self.done >= self.total
        if now - self.start < self.after_s or (
                not finished and self.last is not None
                and now - self.last < self.every_s):
            return
        self.last = now
        text = self.line(now) + (f": {what}" if what else "")
        print(text, file=self.stream, flush=True)


def busy_time(spans):
    """The length of the union of the intervals ``spans`` ((start, end)
    pairs): the time in which at least one of them was running."""
    total, reach = 0.0, -math.inf
    for start, end in sorted(spans):
        if end > reach:
            total += end - max(start, reach)
            reach = end
    return total


def _number(value):
    """A count as an integer, thousands separated."""
    return f"{value:,.0f}"
