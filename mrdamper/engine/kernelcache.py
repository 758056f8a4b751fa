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
"""

import hashlib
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
