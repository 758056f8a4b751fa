"""MAT files told from their content and read: v4, v5/v6 and v7 by
:func:`scipy.io.loadmat`, v7.3 (HDF5 after MATLAB's 512-byte header) by
:mod:`mrdamper.files.readers.mat73`; the variables come out as
:mod:`mrdamper.files.readers.matlab`'s values, for the layouts of
:mod:`mrdamper.files.readers.layouts` and for a measured record saved
from MATLAB's workspace (:mod:`mrdamper.files.sources`)."""

import os

import numpy as np

from mrdamper.constants.errors import one_line
from mrdamper.files.readers.checks import ReferenceFileError
from mrdamper.files.readers.mat73 import read_mat73
from mrdamper.files.readers.matlab import (MatlabStruct, OpaqueObject,
                                           char_text)

#: HDF5's signature; MAT v7.3 puts it at byte 512, after MATLAB's header.
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
MAT73_HEADER_BYTES = 512


def mat_variables(path):
    """The variables of a MAT file (v4, v5-v7 or v7.3), by name, as
    :func:`mrdamper.files.readers.read_reference` reads them, or None when
    ``path`` is no MAT file (a CSV, then); for a measured record saved from
    MATLAB's workspace (:func:`mrdamper.files.sources.read_record`)."""
    path = os.fspath(path)
    return _variables(path, file_head(path))


def reference_variables(path, head):
    """The variables of ``path``, whose first bytes are ``head``
    (:func:`file_head`), as :func:`mat_variables` gives them, or None when
    it is no MAT file (an SDI CSV export, then); an HDF5 file without
    MATLAB's header refused. For
    :func:`mrdamper.files.readers.read_reference`."""
    if head[:8] == HDF5_SIGNATURE or _is_hdf5(path) and not _is_mat73(head):
        raise ReferenceFileError(
            f"{path}: an HDF5 file but not a MAT file (no 512-byte MATLAB "
            f"header before the HDF5 data); save it in MATLAB with "
            f"save('ref.mat', 'var', '-v7.3') or '-v7'")
    return _variables(path, head)


def is_mat_file(path):
    """Whether ``path`` is a MAT file (v4 to v7.3), by its first bytes."""
    try:
        head = file_head(os.fspath(path))
    except ReferenceFileError:
        return False
    return _is_mat73(head) or _mat_version(os.fspath(path)) is not None


def file_head(path):
    """The first bytes of ``path``, refusing a missing, empty or unreadable
    file."""
    if not os.path.exists(path):
        raise ReferenceFileError(f"{path}: no such file")
    if os.path.isdir(path):
        raise ReferenceFileError(f"{path}: a folder; expected a MAT or CSV "
                                 f"file")
    try:
        with open(path, "rb") as handle:
            head = handle.read(MAT73_HEADER_BYTES + 8)
    except OSError as err:
        raise ReferenceFileError(
            f"{path}: cannot be read ({err.strerror or err})") from None
    if not head:
        raise ReferenceFileError(f"{path}: the file is empty")
    return head



def _is_mat73(head):
    """Whether ``head``, a file's first bytes, is a MAT v7.3 file's: HDF5's
    signature after MATLAB's header."""
    return head[MAT73_HEADER_BYTES:MAT73_HEADER_BYTES + 8] == HDF5_SIGNATURE


def _variables(path, head):
    """The variables of the MAT file ``path`` whose first bytes are
    ``head``, or None when it is no MAT file."""
    if _is_mat73(head):
        return read_mat73(path, head)
    version = _mat_version(path)
    return None if version is None else _read_mat(path, version)


def _is_hdf5(path):
    import h5py
    try:
        return bool(h5py.is_hdf5(path))
    except OSError:
        return False


def _mat_version(path):
    """scipy's MAT version of ``path`` (0 for v4, 1 for v5-v7), or None
    when it is not a MAT file (then it may be a CSV)."""
    from scipy.io.matlab import matfile_version
    try:
        return matfile_version(path)[0]
    except Exception:  # scipy raises ValueError or MatReadError
        return None


def _read_mat(path, version):
    """The variables of a MAT v4-v7 file as plain values: arrays (in
    MATLAB's shape), str, :class:`MatlabStruct`, :class:`OpaqueObject`."""
    import warnings

    from scipy.io import loadmat
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            content = loadmat(path, squeeze_me=False, struct_as_record=True,
                              chars_as_strings=False)
    except Exception as err:
        kind = "v4" if version == 0 else "v5-v7"
        raise ReferenceFileError(
            f"{path}: not a readable MAT {kind} file "
            f"({one_line(err)})") from None
    variables = {}
    for name, value in content.items():
        if name.startswith("__"):
            continue    # __header__, __globals__, __function_workspace__
        converted = _from_scipy(value)
        if isinstance(converted, OpaqueObject) and name == "None":
            # scipy names a top-level object 'None'; its name is s0
            name = _opaque_name(value) or name
        variables[name] = converted
    return variables


def _opaque_name(value):
    """The name scipy keeps of a top-level object (its ``s0``), or None."""
    try:
        return char_text(value[0]["s0"])
    except Exception:
        return None


def _from_scipy(value):
    """One of scipy's values as a plain value (:func:`_read_mat`)."""
    from scipy.io.matlab import MatlabFunction, MatlabObject, MatlabOpaque
    if isinstance(value, MatlabOpaque):
        try:
            class_name = char_text(value[0]["s2"])
        except Exception:
            class_name = ""
        return OpaqueObject(class_name or "an opaque class")
    if isinstance(value, MatlabObject):
        return OpaqueObject(getattr(value, "classname", "") or "a class")
    if isinstance(value, MatlabFunction):
        return OpaqueObject("function_handle")
    if hasattr(value, "toarray"):           # sparse
        return np.asarray(value.toarray())
    if not isinstance(value, np.ndarray):
        return value
    if value.dtype.names:
        fields = tuple(value.dtype.names)
        elements = tuple({f: _from_scipy(item[f]) for f in fields}
                         for item in value.ravel(order="F"))
        return MatlabStruct(fields, elements)
    if value.dtype.kind in "US":
        return char_text(value)
    if value.dtype == object:                # a cell array
        return [_from_scipy(item) for item in value.ravel(order="F")]
    return value
