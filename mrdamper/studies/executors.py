"""Where many independent runs go: worker processes on this machine, or a
Dask distributed cluster.

:func:`executor_for` gives a ``concurrent.futures.Executor`` either way,
which the sweep (:mod:`mrdamper.pipelines.characterisation`), tuning's global stage
(:func:`mrdamper.studies.tracking.tune`) and identification's multi-start
(:mod:`mrdamper.studies.identification`) take: the same tasks, the same results,
wherever they run. Dask is an optional dependency (``pip install
'mrdamper[dask]'``: ``dask`` and ``distributed``); on a cluster, the
workers need the project installed in the same version (and numba, for
the compiled backend: each run carries its backend, so a worker runs the
one the command asked for).
"""

import contextlib
import re

from mrdamper.constants.errors import CommandError

#: Seconds to wait for a scheduler before giving up.
CONNECT_TIMEOUT_S = 5.0

#: A scheduler address: ``tcp://HOST:PORT`` (or ``tls://``, ``inproc://``).
ADDRESS = re.compile(r"^(tcp|tls|inproc|ucx)://[^\s/:]+(:\d+)?$")


def check_scheduler(address):
    """``address`` if it reads as a scheduler address, else
    :class:`CommandError` naming ``--scheduler``."""
    if address is None or ADDRESS.match(address):
        return address
    raise CommandError(f"argument --scheduler: {address!r} is not a scheduler "
                       f"address; expected tcp://HOST:PORT")


@contextlib.contextmanager
def executor_for(scheduler=None, workers=None, timeout_s=CONNECT_TIMEOUT_S):
    """An executor for the duration of the block.

    Parameters
    ----------
    scheduler : str, optional
        A Dask scheduler's address (``tcp://HOST:PORT``); None runs on
        local worker processes (:func:`mrdamper.studies.sweep.process_pool`).
    workers : int, optional
        Local worker processes (default: one per core); ignored on a
        cluster, which has its own.
    timeout_s : float
        How long to try to reach the scheduler.

    Raises
    ------
    CommandError
        If ``distributed`` is not installed or the scheduler cannot be
        reached within ``timeout_s``.
    """
    check_scheduler(scheduler)
    if scheduler is None:
        from mrdamper.studies.sweep import default_workers, process_pool
        with process_pool(workers or default_workers()) as pool:
            yield pool
        return
    try:
        from distributed import Client
    except ImportError:
        raise CommandError("argument --scheduler: needs the optional "
                           "dependencies dask and distributed (pip install "
                           "'mrdamper[dask]')") from None
    try:
        client = Client(scheduler, timeout=f"{timeout_s}s",
                        set_as_default=False)
    except (OSError, TimeoutError) as err:
        raise CommandError(f"argument --scheduler: cannot reach {scheduler} "
                           f"within {timeout_s:g} s ({type(err).__name__}: "
                           f"{str(err).splitlines()[0] if str(err) else ''})"
                           ) from None
    try:
        yield client.get_executor(pure=False)
    finally:
        client.close()


@contextlib.contextmanager
def remote_or_local(scheduler=None):
    """The Dask cluster's executor when ``scheduler`` is given, else None
    (the caller's own local worker processes, as before)."""
    if scheduler is None:
        yield None
        return
    with executor_for(scheduler) as executor:
        yield executor
