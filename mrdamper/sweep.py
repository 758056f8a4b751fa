"""Sweeps over many independent runs through ``concurrent.futures``.

Any ``concurrent.futures.Executor`` serves: the default is a process pool
on this machine; a Dask (``distributed.Client.get_executor()``) or Ray
executor can be passed instead when a sweep outgrows one machine.
"""

import os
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
    with ProcessPoolExecutor(max_workers=min(workers, len(items))) as pool:
        return list(pool.map(function, items))
