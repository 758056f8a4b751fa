"""numba's disk cache keyed by every module a cached kernel compiles from.

numba checks a cached function against the file it is defined in only
(the file's modification time and size): a helper it compiles in from
another module, edited, would leave the stale machine code loaded. The
locators here give numba's cache the same places as its own (the
``__pycache__`` beside the module, else the user's cache folder, or
``NUMBA_CACHE_DIR``) and a stamp that adds the digest of every module of
:data:`FOLDERS` (the engine's and the studies'), so an edit of any of
them recompiles every kernel of those folders. Importing this module puts
them first in numba's list; a function of another file (a generated
diagram module, whose name is already its source's digest) keeps numba's
own locators.

:func:`compile_entry_points` compiles the integrator's two entry points
for their signatures at its import: on a cold cache both at once, and
once however many processes start together.
"""

import contextlib
import hashlib
import os
import threading
from pathlib import Path

from numba.core import caching

#: The folders whose modules compile into the cached kernels.
FOLDERS = [Path(__file__).resolve().parent,
           Path(__file__).resolve().parents[1] / "studies"]

_DIGESTS = {}


def _numba(name):
    """numba's class ``name`` (public from numba 0.61, ``_name`` before)."""
    return getattr(caching, name, None) or getattr(caching, "_" + name)


def kernel_digest():
    """The sha256 of the names and contents of every module of
    :data:`FOLDERS`, read once per process."""
    key = tuple(FOLDERS)
    if key not in _DIGESTS:
        digest = hashlib.sha256()
        for folder in FOLDERS:
            for path in sorted(Path(folder).glob("*.py")):
                digest.update(path.name.encode())
                digest.update(path.read_bytes())
        _DIGESTS[key] = digest.hexdigest()
    return _DIGESTS[key]


def is_kernel_file(py_file):
    """Whether ``py_file`` is a module of :data:`FOLDERS`."""
    folder = Path(py_file).resolve().parent
    return any(folder == Path(f).resolve() for f in FOLDERS)


class _Stamped:
    """A numba cache locator whose stamp adds :func:`kernel_digest`, for
    the modules of :data:`FOLDERS` only."""

    def get_source_stamp(self):
        return (super().get_source_stamp(), kernel_digest())

    @classmethod
    def from_function(cls, py_func, py_file):
        if not is_kernel_file(py_file):
            return None
        return super().from_function(py_func, py_file)


class UserProvidedKernelLocator(_Stamped, _numba("UserProvidedCacheLocator")):
    """``NUMBA_CACHE_DIR``'s place."""


class InTreeKernelLocator(_Stamped, _numba("InTreeCacheLocator")):
    """The ``__pycache__`` beside the module."""


class UserWideKernelLocator(_Stamped, _numba("UserWideCacheLocator")):
    """The user's cache folder, where ``__pycache__`` cannot be written."""


LOCATORS = (UserProvidedKernelLocator, InTreeKernelLocator,
            UserWideKernelLocator)


def install():
    """Put :data:`LOCATORS` first in numba's list, once."""
    classes = _numba("CacheImpl")._locator_classes
    for locator in reversed(LOCATORS):
        if locator not in classes:
            classes.insert(0, locator)


install()


def _in_disk_cache(dispatcher, signature):
    """Whether numba's disk cache holds ``dispatcher`` compiled for
    ``signature`` (numba's own lookup, as its ``compile`` makes it; a
    numba without that lookup counts as holding nothing)."""
    cache = getattr(dispatcher, "_cache", None)
    try:
        return cache.load_overload(signature, dispatcher.targetctx) \
            is not None
    except AttributeError:
        return False


def _beside_cache(dispatcher, name):
    """A file ``name`` in ``dispatcher``'s disk-cache folder (made if
    missing), or None where it has none or it cannot be made."""
    try:
        folder = dispatcher._cache._cache_path
        os.makedirs(folder, exist_ok=True)
    except (AttributeError, OSError):
        return None
    return os.path.join(folder, name)


def _compiling(dispatcher):
    """An exclusive lock (:func:`held`) on a file beside ``dispatcher``'s
    disk cache, so that processes started together on a cold cache (a
    pool's workers, a test suite's) compile the entry points once, the
    others waiting and then loading them."""
    return held(_beside_cache(dispatcher, "entry-points.lock"))


@contextlib.contextmanager
def held(path):
    """An exclusive lock (``flock``) on the file ``path`` (made if
    missing) for the block: processes that compile the same code at once
    take turns, and the later ones load what the first put in numba's
    disk cache. No lock where ``path`` is None, there is no ``fcntl`` or
    the file cannot be opened."""
    if path is None:
        yield
        return
    try:
        import fcntl
        # read-only: a module's own file is locked without touching it
        # (numba's cache checks its modification time)
        handle = os.open(path, os.O_RDONLY | os.O_CREAT, 0o644)
    except (ImportError, OSError):
        yield
        return
    try:
        fcntl.flock(handle, fcntl.LOCK_EX)
        yield
    finally:
        os.close(handle)


def compiled_alone(dispatcher, signature, lock=None):
    """``dispatcher`` (a lazy one: ``numba.njit`` without a signature)
    compiled for ``signature``, or loaded from numba's disk cache, and
    then closed to other signatures, as a signature given to ``numba.njit``
    would make it; on a cold cache one process at a time (:func:`held` on
    ``lock``, by default a file named after the function beside its disk
    cache), so that processes that start together (a pool's workers, a
    test suite's) compile it once and the others load it."""
    if tuple(signature.args) in dispatcher.overloads:
        return dispatcher
    if lock is None:
        lock = _beside_cache(dispatcher,
                             f"{dispatcher.py_func.__qualname__}.lock")
    with held(lock):
        dispatcher.compile(signature)
    dispatcher.disable_compile()
    return dispatcher


def compile_entry_points(entries):
    """Compile the integrator's plain and observed forms (``entries``:
    two (dispatcher, signature) pairs, :data:`mrdamper.engine.integrator.
    ENTRY_POINTS`) for their signatures alone, or load them from numba's
    disk cache, as a signature given to ``numba.njit`` would at import
    (every call is then converted to that signature, and no other is
    compiled).

    When the cache lacks the observed form (the two are keyed alike, so
    a cold cache lacks both), under a lock (:func:`_compiling`), the two
    compile at once, on two cores: a forked child compiles the observed
    form into the disk cache while this process compiles the plain one,
    then loads the other from the cache (one after the other they take
    39 s here, at once 30 s: docs/evidence.md, "The compiled
    integrator"). A child that fails leaves nothing in the cache, and
    this process compiles the form itself. One core, a process with other
    threads (which a fork would leave behind, holding their locks) or no
    ``fork``: one after the other. A warm cache costs one lookup more
    than numba's own (0.04 s)."""
    (plain, plain_signature), (observed, observed_signature) = entries
    if _in_disk_cache(observed, observed_signature):
        for dispatcher, signature in entries:
            dispatcher.compile(signature)
            dispatcher.disable_compile()
        return
    with _compiling(observed):
        child = None
        if (not _in_disk_cache(observed, observed_signature)
                and (os.cpu_count() or 1) > 1 and hasattr(os, "fork")
                and threading.active_count() == 1):
            child = os.fork()
            if child == 0:     # the child: the observed form into the cache
                try:
                    observed.compile(observed_signature)
                finally:
                    os._exit(0)
        plain.compile(plain_signature)
        if child is not None:
            os.waitpid(child, 0)
        observed.compile(observed_signature)
        for dispatcher, _ in entries:
            dispatcher.disable_compile()
