"""What every reader of :mod:`mrdamper.files.readers` shares: the one
error a reference file raises (:class:`ReferenceFileError`) and the checks
each signal passes, whatever format it came in: finite times that do not
decrease (:func:`checked_times`), finite values of the time's length
(:func:`checked_signal`)."""

import numpy as np

from mrdamper.constants.errors import InputError
from mrdamper.files.comparison import Signal


class ReferenceFileError(InputError):
    """A reference file that cannot be read or holds no usable signal; the
    message (one line) names the file and what is wrong."""


def checked_times(path, where, t):
    """``t``, a vector of times (s) found at ``where`` in ``path``,
    refused in one line unless its times are finite, do not decrease and
    number at least 2."""
    bad = np.flatnonzero(~np.isfinite(t))
    if len(bad):
        raise ReferenceFileError(
            f"{path}: {where}: time sample {bad[0] + 1} is {t[bad[0]]:g}; "
            f"every time must be a finite number")
    back = np.flatnonzero(np.diff(t) < 0)
    if len(back):
        k = back[0] + 1
        raise ReferenceFileError(
            f"{path}: {where}: time decreases at sample {k + 1}, "
            f"{t[k]:.10g} s after {t[k - 1]:.10g} s (times must be "
            f"non-decreasing)")
    if len(t) < 2:
        raise ReferenceFileError(
            f"{path}: {where}: {len(t)} time sample; a signal needs at "
            f"least 2")
    return t


def located(where, name):
    """``where`` (variable, field or column) with the signal's ``name``,
    for a message, unless ``where`` names it already."""
    return where if repr(name) in where else f"{where} ({name!r})"


def checked_signal(path, where, name, t, values, unit):
    """The :class:`mrdamper.files.comparison.Signal` ``name`` (in
    ``unit``, found at ``where`` in ``path``), its ``values`` checked
    against its times ``t``: of their length and finite."""
    values = np.asarray(values, dtype=float).ravel()
    at = located(where, name)
    if len(values) != len(t):
        raise ReferenceFileError(
            f"{path}: {at}: lengths differ: the time has {len(t)} samples, "
            f"{name} {len(values)}")
    bad = np.flatnonzero(~np.isfinite(values))
    if len(bad):
        raise ReferenceFileError(
            f"{path}: {at}: sample {bad[0] + 1} (t = {t[bad[0]]:.10g} s) is "
            f"{values[bad[0]]:g}; every value must be a finite number")
    return Signal(name, np.array(t, dtype=float), values.copy(), unit,
                  f"{path}: {at}")
