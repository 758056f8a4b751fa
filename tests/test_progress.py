"""The one progress reporter (:mod:`mrdamper.studies.progress`), driven by
a clock the test sets."""

import io
import threading

from mrdamper.studies.progress import WIDTH, LineStream, Progress


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_a_line_per_unit_with_the_time_left():
    clock, out = Clock(), io.StringIO()
    progress = Progress("sweep", 4, "points", out, clock=clock)
    clock.now += 2.0
    progress.advance(what="first in 2.0 s")
    clock.now += 4.0
    progress.advance()
    first, second = out.getvalue().splitlines()
    bar = "#" * round(WIDTH / 4)
    assert first == (f"sweep: [{bar:.<{WIDTH}}] 1/4 points (25 %), 2 s "
                     f"elapsed, about 6 s left: first in 2.0 s")
    # 6 s for 2 points: 3 s a point, two to go
    assert second.endswith("2/4 points (50 %), 6 s elapsed, about 6 s left")


def test_a_resumed_count_estimates_from_the_new_units_only():
    clock, out = Clock(), io.StringIO()
    progress = Progress("sweep", 12, "points", out, done=9, clock=clock)
    clock.now += 5.0
    progress.advance()
    assert "10/12 points (83 %), 5 s elapsed, about 10 s left" in \
        out.getvalue()


def test_a_quick_run_says_nothing_and_a_long_one_is_throttled():
    clock, out = Clock(), io.StringIO()
    progress = Progress("simulate", 2000.0, "s simulated", out,
                        after_s=3.0, every_s=2.0, clock=clock)
    clock.now += 1.0
    progress.at(500.0)
    assert out.getvalue() == ""
    clock.now += 3.0
    progress.at(1000.0)
    clock.now += 1.0
    progress.at(1200.0)       # within 2 s of the last line
    clock.now += 0.5
    progress.at(2000.0)       # the end is always said
    lines = out.getvalue().splitlines()
    assert len(lines) == 2
    assert "1,000/2,000 s simulated (50 %)" in lines[0]
    assert "2,000/2,000 s simulated (100 %)" in lines[1]


def test_threads_reporting_at_once_count_every_unit():
    out = io.StringIO()
    progress = Progress("quarter car", 200, "runs", out)
    threads = [threading.Thread(target=lambda: [progress.advance()
                                                for _ in range(50)])
               for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    lines = out.getvalue().splitlines()
    assert len(lines) == 200 and progress.done == 200
    assert lines[-1].split("] ")[1].startswith("200/200 runs (100 %)")


def test_time_waiting_in_a_queue_is_not_charged_to_the_units():
    """Four runs queued 100 s behind other work, then two at once in 5 s
    each: the two left take 5 s more, not (105 / 2) s each."""
    clock, out = Clock(), io.StringIO()
    progress = Progress("quarter car", 4, "runs", out, clock=clock)
    clock.now += 105.0      # 100 s queued, then both ran from 100 to 105
    progress.advance(what="a in 5.0 s", seconds=5.0)
    progress.advance(what="b in 5.0 s", seconds=5.0)
    # busy 5 s (the two spans overlap) for 2 runs: 2.5 s a run, 2 to go
    assert out.getvalue().splitlines()[-1].endswith(
        "2/4 runs (50 %), 105 s elapsed, about 5 s left: b in 5.0 s")


def test_the_busy_time_is_the_union_of_the_spans():
    from mrdamper.studies.progress import busy_time
    assert busy_time([(0, 2), (1, 3), (5, 6), (5.5, 5.7)]) == 4.0
    assert busy_time([(3, 4)]) == 1.0


def test_a_line_printed_by_one_thread_is_not_cut_by_another():
    """``print`` writes its text, then its newline: a second thread's line
    between the two stays out of the first one's (the reproduce's
    identification and quarter-car threads once printed one line)."""
    out = io.StringIO()
    stream = LineStream(out)
    first, second = threading.Event(), threading.Event()

    def other():
        first.wait()
        print("quarter car: 8/33 runs", file=stream, flush=True)
        second.set()
    thread = threading.Thread(target=other)
    thread.start()
    stream.write("identification: 47 runs in 4.6 s")   # print's first write
    first.set()
    second.wait()
    stream.write("\n")                                  # and its second
    thread.join()
    assert out.getvalue() == ("quarter car: 8/33 runs\n"
                              "identification: 47 runs in 4.6 s\n")
    # a line without its newline yet is held; several lines at once pass
    stream.write("a\nb\nc")
    assert out.getvalue().endswith("a\nb\n")
    stream.write("\n")
    assert out.getvalue().endswith("a\nb\nc\n")
