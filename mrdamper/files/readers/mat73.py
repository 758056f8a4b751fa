"""MAT v7.3 files read by h5py: HDF5 after MATLAB's 512-byte header, in
MATLAB's layout: datasets stored transposed, a ``MATLAB_class`` attribute
on each variable, char arrays as uint16, structs as groups, struct arrays
as datasets of object references. The variables come out as
:mod:`mrdamper.files.readers.matlab`'s values, as the scipy reader of
:mod:`mrdamper.files.readers.mat` gives them."""

import numpy as np

from mrdamper.constants.errors import one_line
from mrdamper.files.readers.checks import ReferenceFileError
from mrdamper.files.readers.matlab import (MatlabStruct, OpaqueObject,
                                           char_text)

#: MATLAB classes stored as plain arrays in a v7.3 file.
_NUMERIC = {"double", "single", "int8", "uint8", "int16", "uint16", "int32",
            "uint32", "int64", "uint64", "logical"}


def read_mat73(path, head):
    """The variables of the MAT v7.3 file ``path`` whose first bytes are
    ``head``, by name, as the scipy reader gives a v4-v7 file's
    (:func:`mrdamper.files.readers.mat.mat_variables`)."""
    if not head.startswith(b"MATLAB"):
        raise ReferenceFileError(
            f"{path}: an HDF5 file but not a MAT file (its 512-byte header "
            f"does not start with 'MATLAB')")
    import h5py
    try:
        handle = h5py.File(path, "r")
    except OSError as err:
        raise ReferenceFileError(
            f"{path}: not a readable MAT v7.3 file ({one_line(err)})") \
            from None
    variables = {}
    with handle:
        for name, item in handle.items():
            if name.startswith("#"):             # #refs#, #subsystem#
                continue
            if "MATLAB_class" not in item.attrs:
                continue
            try:
                variables[name] = _from_h5(handle, item)
            except ReferenceFileError:
                raise
            except Exception as err:
                raise ReferenceFileError(
                    f"{path}: variable {name!r} is not readable "
                    f"({one_line(err)})") from None
    if not variables:
        raise ReferenceFileError(
            f"{path}: an HDF5 file but not a MAT file (no variable has a "
            f"MATLAB_class attribute)")
    return variables


def _attr_text(item, key):
    value = item.attrs.get(key)
    if value is None:
        return None
    if isinstance(value, bytes):
        return value.decode("ascii", "replace")
    if isinstance(value, np.ndarray):
        return char_text(value)
    return str(value)


def _from_h5(handle, item):
    import h5py
    class_name = _attr_text(item, "MATLAB_class")
    if "MATLAB_object_decode" in item.attrs or (
            class_name is not None and class_name not in _NUMERIC
            and class_name not in ("char", "struct", "cell")):
        return OpaqueObject(class_name or "an opaque class")
    if isinstance(item, h5py.Group):
        fields = _field_names(item)
        members = {f: item[f] for f in fields}
        if members and all(isinstance(m, h5py.Dataset)
                           and m.dtype == h5py.ref_dtype
                           and "MATLAB_class" not in m.attrs
                           for m in members.values()):
            # a struct array: each field a dataset of references, in the
            # struct array's (transposed) shape
            columns = {f: [_from_h5(handle, handle[ref])
                           for ref in np.asarray(m[()]).T.ravel(order="F")]
                       for f, m in members.items()}
            count = len(next(iter(columns.values())))
            elements = tuple({f: columns[f][k] for f in fields}
                             for k in range(count))
        else:
            elements = ({f: _from_h5(handle, m) for f, m in members.items()},)
        return MatlabStruct(tuple(fields), elements)
    if item.attrs.get("MATLAB_empty", 0):
        return "" if class_name == "char" else np.zeros((0, 0))
    data = item[()]
    if item.dtype == h5py.ref_dtype:              # a cell array
        return [_from_h5(handle, handle[ref])
                for ref in np.asarray(data).T.ravel(order="F")]
    array = np.asarray(data).T                    # MATLAB's shape
    if class_name == "char":
        return "".join(chr(c) for c in array.ravel(order="F"))
    if class_name == "logical":
        return array.astype(bool)
    return array


def _field_names(group):
    """A struct group's field names, in MATLAB's order where the file
    gives it (``MATLAB_fields``)."""
    fields = group.attrs.get("MATLAB_fields")
    if fields is None:
        return [name for name in group.keys()]
    names = []
    for field in fields:
        chars = np.asarray(field).ravel()
        names.append(b"".join(c if isinstance(c, bytes) else bytes(c)
                              for c in chars.tolist()).decode("ascii"))
    return [n for n in names if n in group]
