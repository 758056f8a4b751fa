"""Runs written so that MATLAB and Simulink read them without conversion.

Two layouts a Simulink user already knows:

- a MAT file (v7: the v5 format with compressed variables, what MATLAB's
  ``save`` writes by default) holding one Simulink "Structure With Time"
  per run, the layout of root-outport logging and of To Workspace::

      run.time                  N x 1 double
      run.signals(k).values     N x 1 double
      run.signals(k).label      'F'
      run.signals(k).blockName  'mrdamper/bouc_wen/F'
      run.signals(k).dimensions 1
      run.signals(k).units      'N'

  (``units`` is ours: Simulink's structure has no unit, so it rides along
  as one more field, which MATLAB and Simulink ignore);
- the CSV file Simulink Data Inspector (SDI) imports: a first row of
  signal names with a ``time`` column first, then metadata rows between the
  names and the data, each cell holding its label and value
  (``Unit: N``, ``Interp: linear``; the cell under ``time`` empty), then one
  row per output time.

A run is ``(name, response)``: a :class:`control.TimeResponseData` (or a
:class:`Trace`), whose signals are those of :data:`mrdamper.constants.units.SIGNALS`
it has, in that order, with the units given there ("-", none, is written
as an empty unit, as SDI leaves a signal without one).
"""

import contextlib
import re
from dataclasses import dataclass, field

import numpy as np

from mrdamper.files.staging import atomic_path
from mrdamper.constants.units import SIGNALS

#: MATLAB's ``namelengthmax``: the longest variable name.
MATLAB_NAME_MAX = 63

#: MATLAB's ``iskeyword`` list: names a variable cannot have.
MATLAB_KEYWORDS = frozenset(
    "break case catch classdef continue else elseif end for function global "
    "if otherwise parfor persistent return spmd switch try while".split())

#: The 116-byte text that opens a MAT v5/v7 file. scipy writes the time of
#: writing there; a fixed text makes two exports of one run the same bytes.
MAT_DESCRIPTION = b"MATLAB 5.0 MAT-file, written by mrdamper"

#: The largest variable a MAT v7 file holds: 2 GB (MATLAB's ``save``
#: documentation: larger variables need v7.3, HDF5; the format's byte counts
#: are 32-bit).
MAT_V7_VARIABLE_BYTES = 2 ** 31

#: SDI's interpolation of every signal between its samples (``Interp:``:
#: linear, zoh or none): the outputs are samples of continuous signals.
SDI_INTERPOLATION = "linear"


@dataclass
class Trace:
    """The exported signals of one run: ``system`` (the diagram's name, as
    in the block paths), ``time`` and ``signals`` (name -> values, in
    :data:`mrdamper.constants.units.SIGNALS`'s order)."""
    system: str
    time: np.ndarray
    signals: dict = field(default_factory=dict)


def trace_of(response):
    """The :class:`Trace` of a :class:`control.TimeResponseData` (a
    :class:`Trace` is returned as it is): every signal of
    :data:`mrdamper.constants.units.SIGNALS` that
    :func:`mrdamper.engine.simulation.signal_values` finds in it."""
    if isinstance(response, Trace):
        return response
    from mrdamper.engine.simulation import signal_values
    signals = {}
    for name in SIGNALS:
        values = signal_values(response, name)
        if values is not None:
            signals[name] = np.asarray(values, dtype=float)
    return Trace(response.sysname or "run",
                 np.asarray(response.time, dtype=float), signals)


class Collector:
    """The chunks of a streamed run (:func:`mrdamper.engine.simulation.chunks`)
    gathered into one :class:`Trace`; only the exported signals are kept."""

    def __init__(self):
        self.parts = []

    def add(self, chunk):
        self.parts.append(trace_of(chunk))

    def trace(self):
        """The whole run; the chunks are released."""
        parts, self.parts = self.parts, []
        if not parts:
            raise ValueError("no chunk of the run was collected")
        time = np.concatenate([p.time for p in parts])
        signals = {}
        for name in list(parts[0].signals):
            signals[name] = np.concatenate([p.signals[name] for p in parts])
            for p in parts:
                p.signals.pop(name)
        return Trace(parts[0].system, time, signals)


def unit_of(name):
    """The unit of signal ``name`` as written: SIGNALS's, "" for none."""
    unit = SIGNALS[name][1]
    return "" if unit == "-" else unit


def block_path(system, name):
    """The Simulink-style path of the block that gives signal ``name``:
    ``mrdamper/<diagram>/<signal>``."""
    return f"mrdamper/{system}/{name}"


def matlab_names(names):
    """``names`` (scenario names) made valid MATLAB variable names, one
    each and all different: letters, digits and underscores, starting with
    a letter, at most :data:`MATLAB_NAME_MAX` characters, no keyword
    (``table_4_1/current_3A`` -> ``table_4_1_current_3A``; a clash gets
    ``_2``, ``_3``, ...)."""
    taken, out = set(), []
    for name in names:
        base = re.sub(r"[^A-Za-z0-9_]", "_", str(name))
        if not re.match(r"[A-Za-z]", base):
            base = "run_" + base
        if base in MATLAB_KEYWORDS:
            base += "_"
        base = base[:MATLAB_NAME_MAX]
        candidate, n = base, 1
        while candidate in taken:
            n += 1
            suffix = f"_{n}"
            candidate = base[:MATLAB_NAME_MAX - len(suffix)] + suffix
        taken.add(candidate)
        out.append(candidate)
    return out


def structure_with_time(trace):
    """A run as Simulink's "Structure With Time", ready for
    :func:`scipy.io.savemat`: ``time`` N x 1, ``signals`` a 1 x k struct
    array of ``values`` (N x 1), ``label``, ``blockName``, ``dimensions``
    (1) and ``units``."""
    fields = ["values", "label", "blockName", "dimensions", "units"]
    signals = np.empty((1, len(trace.signals)),
                       dtype=[(f, object) for f in fields])
    for k, (name, values) in enumerate(trace.signals.items()):
        signals[0, k] = (np.asarray(values, dtype=float).reshape(-1, 1),
                         name, block_path(trace.system, name), 1.0,
                         unit_of(name))
    return {"time": np.asarray(trace.time, dtype=float).reshape(-1, 1),
            "signals": signals}


def write_mat(path, runs):
    """Write ``runs`` ((name, response) pairs) to the MAT v7 file
    ``path``, atomically: one "Structure With Time" struct per run, named
    after the run (:func:`matlab_names`). Returns the variable names.

    In MATLAB, ``load(path)`` gives the structs; ``simout =
    load(path).bw_vs_mbw_bw; plot(simout.time, simout.signals(1).values)``.
    """
    from scipy.io import savemat
    runs = list(runs)
    names = matlab_names(name for name, _ in runs)
    variables = {var: structure_with_time(trace_of(response))
                 for var, (_, response) in zip(names, runs)}
    for var, struct in variables.items():
        size = struct["time"].nbytes + sum(
            s["values"].nbytes for s in struct["signals"][0])
        if size >= MAT_V7_VARIABLE_BYTES:
            raise ValueError(f"run {var}: {size / 1e6:,.0f} MB of values; a "
                             f"MAT v7 variable holds less than 2 GB")
    with atomic_path(path) as tmp:
        savemat(tmp, variables, do_compression=True, format="5",
                long_field_names=False, oned_as="column")
        with open(tmp, "r+b") as stream:
            stream.write(MAT_DESCRIPTION.ljust(116))
    return names


def sdi_header(trace):
    """The lines above the data: names, ``Unit:`` and ``Interp:``."""
    names = list(trace.signals)
    return ("time," + ",".join(names) + "\n"
            + "," + ",".join(f"Unit: {unit_of(n)}" if unit_of(n) else ""
                             for n in names) + "\n"
            + "," + ",".join(f"Interp: {SDI_INTERPOLATION}"
                             for _ in names) + "\n")


@contextlib.contextmanager
def sdi_csv_writer(path):
    """Write an SDI CSV file chunk by chunk: yields a function that
    appends a chunk of the run (a response or a :class:`Trace`; the first
    one sets the signals). The file is written under a temporary name and
    renamed when the block succeeds. Every number is written in the
    shortest form that reads back as the same double
    (:func:`mrdamper.files.csvtext.shortest_strings`: ``0.1``,
    ``-1.5e-7``, ``1``; at most 17 significant digits, as ``%.17g``)."""
    from mrdamper.files.csvtext import csv_blocks, shortest_strings
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as stream:
            signals = []

            def write(chunk):
                trace = trace_of(chunk)
                if not signals:
                    signals.extend(trace.signals)
                    stream.write(sdi_header(trace).encode("utf-8"))
                elif list(trace.signals) != signals:
                    raise ValueError(f"a chunk with signals "
                                     f"{list(trace.signals)}, not {signals}")
                for block in csv_blocks([trace.time,
                                         *trace.signals.values()],
                                        shortest_strings):
                    stream.write(block)
            yield write
            if not signals:
                raise ValueError("no chunk of the run was written")


@contextlib.contextmanager
def mat_writer(path, name):
    """Gather a streamed run chunk by chunk: yields a function that takes a
    chunk (a response or a :class:`Trace`); when the block succeeds, the
    whole run is written to the MAT file ``path`` (:func:`write_mat`) as
    the struct ``name``."""
    collector = Collector()
    yield collector.add
    write_mat(path, [(name, collector.trace())])


def write_sdi_csv(path, run):
    """Write ``run`` ((name, response)) to ``path`` as SDI imports a CSV
    file (``Simulink.sdi.createRun(name, 'file', path)``), atomically."""
    _, response = run
    with sdi_csv_writer(path) as write:
        write(response)


def sdi_csv_name(name):
    """The file name of a scenario's SDI CSV: ``/`` becomes ``__``."""
    return str(name).replace("/", "__") + ".csv"


def write_matlab_folder(folder, responses):
    """``folder/runs.mat`` (every run of ``responses``, scenario name ->
    response, one struct each) and one SDI CSV per run
    (:func:`sdi_csv_name`). Returns the files written."""
    from pathlib import Path
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    runs = list(responses.items())
    write_mat(folder / "runs.mat", runs)
    written = [folder / "runs.mat"]
    for name, response in runs:
        written.append(folder / sdi_csv_name(name))
        write_sdi_csv(written[-1], (name, response))
    return written
