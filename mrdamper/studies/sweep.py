"""Sweeps over many independent runs through ``concurrent.futures``.

Any ``concurrent.futures.Executor`` serves: the default is a process pool
on this machine; a Dask (``distributed.Client.get_executor()``) or Ray
executor can be passed instead when a sweep outgrows one machine.
"""

import contextlib
import importlib
import os
import signal
import threading
import time
from concurrent.futures import ProcessPoolExecutor


def default_workers():
    """One worker per available core."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def sweep(function, items, executor=None, workers=None):
    """``[function(item) for item in items]``, in parallel, in order.

    Parameters
    ----------
    function : callable
        A picklable (module-level) function of one argument.
    items : iterable
        Picklable arguments.
    executor : concurrent.futures.Executor, optional
        Where to run; by default a process pool of ``workers`` processes
        (a single item, or ``workers == 1``, runs in this process).
    """
    items = list(items)
    workers = workers or default_workers()
    if executor is not None:
        return list(executor.map(function, items))
    if workers == 1 or len(items) <= 1:
        return [function(item) for item in items]
    with process_pool(min(workers, len(items))) as pool:
        return list(pool.map(function, items))


@contextlib.contextmanager
def process_pool(workers, context=None, preload=()):
    """A ``ProcessPoolExecutor`` of ``workers`` processes that, when the
    block is left by an error or an interrupt (Ctrl-C), cancels what is
    pending and stops its workers at once, instead of waiting for every
    submitted run to finish as the executor's own exit does.

    ``context``: the ``multiprocessing`` start method's context (None:
    the platform's default). ``preload``: names of modules each worker
    imports as it starts; the workers are then started at once, so that
    their imports run while the caller works, not when it submits.

    The workers are reached through the executor's ``_processes``
    (``concurrent.futures`` has no public way to stop them before
    Python 3.14's ``terminate_workers``)."""
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                               initializer=_watch_parent,
                               initargs=(os.getpid(), tuple(preload)))
    try:
        if preload:
            with _sigint_ignored():
                pool.submit(int)
        yield pool
    except BaseException:
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(timeout=5)
        raise
    pool.shutdown(wait=True)


@contextlib.contextmanager
def _sigint_ignored():
    """Ctrl-C ignored while worker processes are started from the main
    thread: they inherit it, so that one started afresh (``spawn``) does
    not print a KeyboardInterrupt from its imports before
    :func:`_watch_parent` ignores it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _watch_parent(parent, preload=(), every_s=1.0):
    """Worker initializer: end this worker when the process that started
    it is gone (killed, so that it could not stop its workers), instead of
    leaving it behind; let SIGTERM end it at once (a forked worker
    inherits the command line's handler, which would turn it into an
    exception the worker reports and survives); ignore Ctrl-C's SIGINT,
    which the command line answers by stopping it; then import the
    modules ``preload`` names (:func:`process_pool`)."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    # Ctrl-C reaches the whole foreground process group: the command line
    # stops its workers itself, where each would print its traceback
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch():
        while os.getppid() == parent:
            time.sleep(every_s)
        os._exit(1)
    threading.Thread(target=watch, name="watch-parent", daemon=True).start()
    for name in preload:
        importlib.import_module(name)
