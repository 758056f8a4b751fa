"""Reading what MATLAB and Simulink export, as lists of
:class:`mrdamper.files.comparison.Signal` to compare a run with
(:mod:`mrdamper.files.comparison`), one module per format.

:func:`read_reference` tells the format from the file's content, not its
name (:func:`mrdamper.files.readers.mat.reference_variables`):

- MAT v4, v5/v6 and v7 files, read by :func:`scipy.io.loadmat`
  (:mod:`.mat`);
- MAT v7.3 files (HDF5 after MATLAB's 512-byte header), read by h5py in
  MATLAB's layout (:mod:`.mat73`);
- the CSV export of Simulink Data Inspector (SDI) (:mod:`.sdi_csv`).

Both MAT readers give MATLAB's values alike (:mod:`.matlab`), and a MAT
file's variables are read by the layout they hold (:mod:`.layouts`):
"Structure With Time", "Array" (or To File), or plain variables of a
workspace save.

A MATLAB object (``timeseries``, ``Simulink.SimulationData.Dataset``,
``Simulink.SimulationOutput``, any MCOS class) is stored opaquely and only
MATLAB decodes it; such a file is refused with the MATLAB line that saves
the same data as a struct these modules read
(:data:`mrdamper.files.readers.matlab.CONVERSIONS`).

Every problem is a :class:`ReferenceFileError` (:mod:`.checks`, with the
checks every signal passes: time, lengths, finite values) with one line
naming the file, the variable or column, and what is wrong.
"""

import os

from mrdamper.files.readers.checks import ReferenceFileError
from mrdamper.files.readers.layouts import chosen_variables, layout_signals
from mrdamper.files.readers.mat import file_head, reference_variables
from mrdamper.files.readers.sdi_csv import read_sdi_csv


def read_reference(path, columns=None, variables=None, notes=None):
    """The signals of a MATLAB or Simulink export.

    Parameters
    ----------
    path : str or os.PathLike
        A MAT file (v4, v5/v6, v7 or v7.3) with a Structure With Time,
        Array, To File or plain-variable (workspace save) layout, or an
        SDI CSV export; the format is read from the content.
    columns : sequence of str, optional
        The names of an Array (or To File) export's columns, time first
        (``["t", "x", "F"]``); only such a matrix takes them.
    variables : sequence of str, optional
        The MAT file's variables to read (``--variable``): only they, and
        the time beside them, need to be readable and of one length; the
        others are ignored. By default every signal the layout finds.
    notes : list, optional
        Gets one line naming the variables used and, if any, one naming
        those ignored (scalars, text, other lengths, variables not
        chosen), with why.

    Returns
    -------
    list of mrdamper.files.comparison.Signal
        In the file's order; each with non-decreasing finite times (s),
        finite values of the same length, its unit (``""`` if the file
        gives none) and its source (file and variable or column).

    Raises
    ------
    ReferenceFileError
        A missing, unreadable or unrecognised file, an opaque MATLAB object,
        an HDF5 file that is not a MAT file, no time, time that decreases,
        lengths that differ, a NaN or infinite value, no signals.
    """
    path = os.fspath(path)
    head = file_head(path)
    if columns is not None:
        columns = [str(c).strip() for c in columns]
    content = reference_variables(path, head)
    if content is None:
        if variables:
            raise ReferenceFileError(
                f"{path}: --variable names a MAT file's variables; this "
                f"file is an SDI CSV export, whose first row names the "
                f"signals")
        return read_sdi_csv(path, columns)
    notes = [] if notes is None else notes
    if variables:
        content = chosen_variables(path, content, list(variables), notes)
    return layout_signals(path, content, columns, notes,
                          chosen=bool(variables))
