"""Reading MATLAB and Simulink exports (:mod:`mrdamper.files.readers`).

The fixtures (``tests/fixtures/simulink``) come from GNU Octave, which
shares no code with the project: ``make_fixtures.m`` solves the thesis's
equations with ``ode45`` and saves them in Simulink's layouts;
``make_v73.py`` writes the v7 fixture's numbers in MATLAB's v7.3 (HDF5)
layout. Every layout is read back to the v7 fixture's numbers, taken here
from scipy.io.loadmat's raw arrays; the bad files are built in tmp_path.
"""

import os
import re
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from numpy.testing import assert_array_equal
from scipy.io import loadmat, savemat

from documented import quoted_answers

from mrdamper.files.comparison import Signal
from mrdamper.constants.errors import InputError
from mrdamper.files.readers import ReferenceFileError, read_reference
from mrdamper.files.readers.matlab import CONVERSIONS

FIXTURES = Path(__file__).resolve().parent / "fixtures" / "simulink"
sys.path.insert(0, str(FIXTURES))
import make_v73  # noqa: E402  (the fixture's writer of MATLAB's v7.3 layout)

NAMES = ("F", "x", "xdot", "u", "z")
UNITS = {"F": "N", "x": "m", "xdot": "m/s", "u": "A", "z": "1"}


def raw_v7(name="bw_steps_v7.mat"):
    """The v7 fixture's time and signals as scipy.io.loadmat reads them,
    label -> (t, values, unit), without mrdamper.files.readers."""
    yout = loadmat(FIXTURES / name)["yout"][0, 0]
    t = yout["time"][:, 0]
    return {str(s["label"][0]): (t, s["values"][:, 0], str(s["units"][0]))
            for s in yout["signals"][0]}


def by_name(signals):
    return {s.name: s for s in signals}


# -- every layout reads back to the v7 fixture's numbers ---------------------

@pytest.mark.parametrize("name", ["bw_steps_v7.mat", "bw_steps_v6.mat",
                                  "bw_steps_v73.mat"])
def test_structure_with_time_reads_the_v7_numbers(name):
    raw = raw_v7()
    signals = read_reference(FIXTURES / name)
    assert [s.name for s in signals] == list(NAMES)
    for signal in signals:
        assert isinstance(signal, Signal)
        t, values, unit = raw[signal.name]
        assert_array_equal(signal.t, t)
        assert_array_equal(signal.values, values)
        assert signal.unit == unit == UNITS[signal.name]
        assert signal.t.ndim == signal.values.ndim == 1
        assert str(FIXTURES / name) in signal.source
        assert "yout.signals(" in signal.source


def test_the_fixture_run_is_the_one_named():
    raw = raw_v7()
    t, x, _ = raw["x"]
    assert t[0] == 0 and t[-1] == 5 and len(t) == 2501      # 500 samples/s
    assert np.allclose(x, np.sin(t), rtol=0, atol=1e-15)
    u = raw["u"][1]
    assert u[t <= 2].max() == 0 and u[-1] == pytest.approx(3, abs=1e-9)


def test_the_array_layout_takes_its_column_names():
    raw = raw_v7()
    columns = ["t", "x", "xdot", "u", "z", "F"]
    signals = read_reference(FIXTURES / "bw_steps_array_v4.mat",
                             columns=columns)
    assert [s.name for s in signals] == columns[1:]
    for signal in signals:
        t, values, _ = raw[signal.name]
        assert_array_equal(signal.t, t)
        assert_array_equal(signal.values, values)
        assert signal.unit == ""


def test_unnamed_array_columns_are_col2_on_and_say_how_to_name_them():
    signals = read_reference(FIXTURES / "bw_steps_array_v4.mat")
    assert [s.name for s in signals] == ["col2", "col3", "col4", "col5",
                                         "col6"]
    assert_array_equal(signals[-1].values, raw_v7()["F"][1])
    assert all("--columns" in s.source for s in signals)


def test_array_columns_must_name_every_column():
    with pytest.raises(ReferenceFileError, match=r"has 6 columns, time "
                       r"first; --columns names 3 \(t,x,F\)"):
        read_reference(FIXTURES / "bw_steps_array_v4.mat",
                       columns=["t", "x", "F"])


def test_columns_are_refused_for_named_layouts():
    for name in ("bw_steps_v7.mat", "bw_steps_sdi.csv", "bw_steps_plain.mat"):
        with pytest.raises(ReferenceFileError, match="Array export"):
            read_reference(FIXTURES / name, columns=["t", "F"])


def test_plain_variables():
    raw = raw_v7()
    signals = by_name(read_reference(FIXTURES / "bw_steps_plain.mat"))
    assert set(signals) == {"x", "F"}
    for name in ("x", "F"):
        assert_array_equal(signals[name].t, raw[name][0])
        assert_array_equal(signals[name].values, raw[name][1])


def test_the_variants_of_the_run():
    raw = raw_v7()
    t, force, _ = raw["F"]
    eta5 = by_name(read_reference(FIXTURES / "bw_steps_eta5.mat"))
    assert_array_equal(eta5["F"].t, t)
    assert_array_equal(eta5["x"].values, raw["x"][1])
    assert np.abs(eta5["F"].values - force).max() > 1.0     # N
    delayed = by_name(read_reference(FIXTURES / "bw_steps_delay2ms.mat"))
    assert_array_equal(delayed["F"].t, t + 0.002)
    assert_array_equal(delayed["F"].values, force)
    half = by_name(read_reference(FIXTURES / "bw_steps_half.mat"))
    assert half["F"].t[-1] == 2.5 and len(half["F"].t) == 1251
    assert_array_equal(half["F"].values, force[:1251])


def test_the_sdi_csv_fixture():
    raw = raw_v7()
    signals = read_reference(FIXTURES / "bw_steps_sdi.csv")
    assert [(s.name, s.unit) for s in signals] == [("F", "N"), ("x", "m"),
                                                   ("u", "A")]
    for signal in signals[:2]:
        t, values, _ = raw[signal.name]
        assert_array_equal(signal.t, t)          # %.17g: exact round trip
        assert_array_equal(signal.values, values)
    t, u, _ = raw["u"]
    # the second time column: u at 50 samples/s, empty cells below
    assert_array_equal(signals[2].t, t[::10])
    assert_array_equal(signals[2].values, u[::10])
    lines = (FIXTURES / "bw_steps_sdi.csv").read_text().splitlines()
    assert lines[0] == "time,F,x,time,u"
    assert lines[2] == ",Unit: N,Unit: m,,Unit: A"     # as SDI writes it
    assert lines[-1].endswith(",,")


def test_the_v73_fixture_is_matlabs_layout():
    with open(FIXTURES / "bw_steps_v73.mat", "rb") as handle:
        head = handle.read(520)
    assert head.startswith(b"MATLAB 7.3 MAT-file")
    assert head[126:128] == b"IM" and head[512:520] == b"\x89HDF\r\n\x1a\n"
    with h5py.File(FIXTURES / "bw_steps_v73.mat", "r") as f:
        assert f["yout"].attrs["MATLAB_class"] == b"struct"
        assert f["yout/time"].shape == (1, 2501)              # transposed
        assert f["yout/signals/values"].dtype == h5py.ref_dtype
        label = f[f["yout/signals/label"][0, 0]]
        assert label.dtype == np.uint16 and label.attrs["MATLAB_class"] \
            == b"char"


def test_make_v73_writes_the_committed_file(tmp_path):
    make_v73.main(["make_v73.py", str(tmp_path)])
    made = read_reference(tmp_path / "bw_steps_v73.mat")
    committed = read_reference(FIXTURES / "bw_steps_v73.mat")
    for a, b in zip(made, committed, strict=True):
        assert (a.name, a.unit) == (b.name, b.unit)
        assert_array_equal(a.t, b.t)
        assert_array_equal(a.values, b.values)


# -- the fixtures against the project's own simulation -----------------------

def test_octaves_numbers_agree_with_the_project():
    """Octave's ode45 and the project's run of the same scenario agree in F
    within 1e-6 of its peak: the fixtures hold the thesis's model."""
    from mrdamper.files.inputs import Current
    from mrdamper.engine.runs import run
    from mrdamper.engine.simulation import Scenario, signal_values
    response = run(Scenario(name="bw_steps",
                            current=Current.from_steps(((0, 0), (2, 3))),
                            duration=5.0))
    t, force, _ = raw_v7()["F"]
    ours = np.interp(t, response.time, signal_values(response, "F"))
    peak = np.abs(force).max()
    assert np.abs(ours - force).max() <= 1e-6 * peak
    for name in ("u", "z"):
        t, values, _ = raw_v7()[name]
        ours = np.interp(t, response.time, signal_values(response, name))
        assert np.abs(ours - values).max() <= 1e-6 * np.abs(values).max()


# -- regenerating the fixtures with Octave -----------------------------------

OCTAVE = shutil.which("octave-cli") or shutil.which("octave")
needs_octave = pytest.mark.skipif(
    OCTAVE is None, reason="GNU Octave is not installed (apt-get install "
                           "octave); the committed fixtures are used as they "
                           "are")


def octave(tmp_path, *arguments, script=None):
    command = [OCTAVE, "--no-gui", "--quiet", "--norc"] if \
        OCTAVE.endswith("octave") else [OCTAVE, "--quiet", "--norc"]
    done = subprocess.run(command + list(arguments), cwd=tmp_path,
                          capture_output=True, text=True, timeout=300,
                          input=script)
    assert done.returncode == 0, done.stdout + done.stderr
    return done


@needs_octave
def test_make_fixtures_m_writes_the_committed_fixtures(tmp_path):
    octave(tmp_path, str(FIXTURES / "make_fixtures.m"), str(tmp_path))
    committed = sorted(p.name for p in FIXTURES.glob("bw_steps_*")
                       if p.name != "bw_steps_v73.mat")
    assert sorted(p.name for p in tmp_path.glob("bw_steps_*")) == committed
    for name in committed:
        columns = ["t", "x", "xdot", "u", "z", "F"] if "array" in name \
            else None
        made = read_reference(tmp_path / name, columns=columns)
        kept = read_reference(FIXTURES / name, columns=columns)
        assert [(s.name, s.unit) for s in made] == \
            [(s.name, s.unit) for s in kept], name
        for a, b in zip(made, kept):
            # equal; a margin of 1e-9 of the peak for another Octave's ode45
            assert_array_equal(a.t, b.t)
            scale = np.abs(b.values).max() or 1.0
            assert np.abs(a.values - b.values).max() <= 1e-9 * scale, \
                (name, a.name)


class_stand_ins = {
    # MATLAB classes as Octave stand-ins with the same properties and
    # methods the conversion lines use
    "MockDataset.m": """classdef MockDataset
  properties
    elements = {};
  end
  methods
    function n = numElements(obj)
      n = numel(obj.elements);
    end
    function e = getElement(obj, k)
      e = obj.elements{k};
    end
  end
end
""",
    "MockSimulationOutput.m": """classdef MockSimulationOutput
  properties
    vars = struct();
  end
  methods
    function v = get(obj, name)
      v = obj.vars.(name);
    end
  end
end
""",
}

#: Octave lines that build each class's stand-in as variable `obj`: two
#: signals, F (N x 1) and x, on their own times.
STAND_INS = {
    "timeseries": (
        "obj.Time = (0:0.1:1)'; obj.Data = single(2 * obj.Time); "
        "obj.Name = 'F';"),
    "Simulink.SimulationData.Dataset": (
        "sF.Name = 'F'; sF.Values.Time = (0:0.1:1)'; "
        "sF.Values.Data = 2 * sF.Values.Time; "
        "sx.Name = 'x'; sx.Values.Time = (0:0.5:1)'; "
        "sx.Values.Data = [0; 1; 0]; "
        "obj = MockDataset(); obj.elements = {sF, sx};"),
    "Simulink.SimulationOutput": (
        "y.time = (0:0.1:1)'; y.signals.values = 2 * y.time; "
        "y.signals.label = 'F'; y.signals.dimensions = 1; "
        "obj = MockSimulationOutput(); obj.vars.yout = y;"),
}


@needs_octave
@pytest.mark.parametrize("class_name", sorted(CONVERSIONS))
def test_the_matlab_lines_save_what_is_read(tmp_path, class_name):
    """Each conversion line, run in Octave on a stand-in of its class,
    saves a file read back with the stand-in's numbers."""
    for name, text in class_stand_ins.items():
        (tmp_path / name).write_text(text)
    code, _ = CONVERSIONS[class_name]
    script = ("save_default_options('-mat7-binary');\n"
              + STAND_INS[class_name] + "\n" + code.format(var="obj") + "\n")
    octave(tmp_path, script=script)
    signals = by_name(read_reference(tmp_path / "ref.mat"))
    t = np.arange(11) / 10
    assert np.allclose(signals["F"].t, t) and np.allclose(
        signals["F"].values, 2 * t)
    if class_name == "Simulink.SimulationData.Dataset":
        assert_array_equal(signals["x"].t, [0, 0.5, 1])
        assert_array_equal(signals["x"].values, [0, 1, 0])


# -- structures, names and columns -------------------------------------------

def structure(time, signals, **top):
    """A Structure With Time for scipy.io.savemat: ``signals`` a list of
    dicts (values, label, blockName, ...)."""
    fields = sorted({key for s in signals for key in s})
    array = np.zeros((1, len(signals)), dtype=[(f, object) for f in fields])
    for k, s in enumerate(signals):
        for f in fields:
            array[0, k][f] = s.get(f, "")
    return {"time": time, "signals": array, **top}


T = np.linspace(0.0, 1.0, 11).reshape(-1, 1)


def test_names_from_label_then_block_name_then_variable(tmp_path):
    path = tmp_path / "names.mat"
    savemat(path, {
        "logged": structure(T, [
            {"values": 2 * T, "label": "F", "blockName": "m/Force"},
            {"values": 3 * T, "label": "", "blockName": "m/sub/Displacement"},
            {"values": np.hstack([T, -T]), "label": "v", "blockName": "",
             "units": "m/s"}]),
        "simout": structure(T, [{"values": 4 * T, "label": "",
                                 "blockName": ""}],
                            blockName="m/To Workspace")})
    signals = read_reference(path)
    assert [s.name for s in signals] == ["F", "Displacement", "v(1)", "v(2)",
                                         "simout"]
    assert_array_equal(signals[3].values, -T.ravel())
    assert signals[2].unit == signals[3].unit == "m/s"
    assert signals[0].unit == ""


def test_a_matrix_signal_logged_with_time_last(tmp_path):
    values = np.arange(2 * 3 * 11, dtype=float).reshape(2, 3, 11)
    path = tmp_path / "matrix.mat"
    savemat(path, {"m": structure(T, [{"values": values, "label": "M",
                                       "dimensions": np.array([[2, 3]])}])})
    signals = read_reference(path)
    assert [s.name for s in signals] == [f"M({k})" for k in range(1, 7)]
    assert_array_equal(signals[1].values, values[1, 0, :])   # column-major


def test_time_and_signals_saved_as_two_variables(tmp_path):
    path = tmp_path / "struct.mat"
    savemat(path, structure(T, [{"values": 2 * T, "label": "F"}]))
    assert [s.name for s in read_reference(path)] == ["F"]


def test_a_row_time_vector_and_duplicate_times(tmp_path):
    t = np.array([[0.0, 0.5, 0.5, 1.0]])             # a jump logged twice
    path = tmp_path / "row.mat"
    savemat(path, {"t": t, "F": np.array([[0.0, 1.0, 2.0, 3.0]]),
                   "eta": 100.0, "note": "a parameter"})
    signals = read_reference(path)
    assert [s.name for s in signals] == ["F"]
    assert_array_equal(signals[0].t, t.ravel())


def test_v73_struct_arrays_with_names_and_columns(tmp_path):
    path = tmp_path / "v73.mat"
    make_v73.write_v73(path, {
        "logged": {"time": T, "signals": [
            {"values": 2 * T, "label": "", "blockName": "m/Force",
             "units": "N"},
            {"values": np.hstack([T, -T]), "label": "v", "blockName": "",
             "units": ""}]}})
    signals = read_reference(path)
    assert [(s.name, s.unit) for s in signals] == [("Force", "N"),
                                                   ("v(1)", ""), ("v(2)", "")]
    assert_array_equal(signals[2].values, -T.ravel())


def test_v73_plain_and_array(tmp_path):
    make_v73.write_v73(tmp_path / "plain.mat", {"t": T, "F": 2 * T})
    assert_array_equal(read_reference(tmp_path / "plain.mat")[0].values,
                       2 * T.ravel())
    make_v73.write_v73(tmp_path / "array.mat",
                       {"simout": np.hstack([T, 2 * T])})
    signal, = read_reference(tmp_path / "array.mat", columns=["t", "F"])
    assert signal.name == "F"
    assert_array_equal(signal.values, 2 * T.ravel())


# -- SDI CSV: groups, metadata rows, missing cells ---------------------------

def test_sdi_csv_groups_metadata_and_missing_cells(tmp_path):
    path = tmp_path / "sdi.csv"
    path.write_text(
        "\ufeffTime,a,\"b, c\",TIME,d\n"
        ",Type: double,Type: double,,Type: single\n"
        ",Unit: N,,,Unit: m/s\n"
        ",Interp: linear,Interp: zoh,,Interp: linear\n"
        ",BlockPath: m/A,BlockPath: m/B,,BlockPath: m/D\n"
        ",PortIndex: 1,PortIndex: 2,,PortIndex: 1\n"
        "0,1,10,0,5\n"
        "0.1,,11,1,6\n"
        "0.2,3,NaN,\n"
        "0.3,4,13,,\n", encoding="utf-8")
    a, b, d = read_reference(path)
    assert (a.name, a.unit) == ("a", "N")
    assert_array_equal(a.t, [0, 0.2, 0.3])
    assert_array_equal(a.values, [1, 3, 4])
    assert (b.name, b.unit) == ("b, c", "")
    assert_array_equal(b.t, [0, 0.1, 0.3])
    assert_array_equal(b.values, [10, 11, 13])
    assert (d.name, d.unit) == ("d", "m/s")
    assert_array_equal(d.t, [0, 1])
    assert_array_equal(d.values, [5, 6])
    assert "column 5 ('d')" in d.source


def test_sdi_csv_metadata_rows_labelled_in_their_first_cell(tmp_path):
    path = tmp_path / "sdi.csv"
    path.write_text("time,F,x\nType:,double,double\nUnit:,N,m\n"
                    "Interp:,linear,zoh\n0,1,2\n1,3,4\n")
    f, x = read_reference(path)
    assert (f.unit, x.unit) == ("N", "m")
    assert_array_equal(x.values, [2, 4])


def test_sdi_csv_without_metadata_rows(tmp_path):
    path = tmp_path / "plain.csv"
    path.write_text("time,F\n0,1\n1,2\n")
    signal, = read_reference(path)
    assert signal.name == "F" and signal.unit == ""
    assert_array_equal(signal.values, [1, 2])


# -- bad input ---------------------------------------------------------------

def _element(mdtype, payload):
    return (struct.pack("<II", mdtype, len(payload)) + payload
            + b"\0" * (-len(payload) % 8))


def _matrix(mclass, name, body, dims=None):
    parts = [_element(6, struct.pack("<II", mclass, 0))]      # array flags
    if dims is not None:
        parts.append(_element(5, struct.pack(f"<{len(dims)}i", *dims)))
    parts.append(_element(1, name.encode()))
    return _element(14, b"".join(parts) + body)


def opaque_v5(path, var, class_name):
    """A MAT v5 file as MATLAB saves an MCOS object (a timeseries, a
    Dataset): a miMATRIX of class mxOPAQUE_CLASS (17) holding the
    variable's name, the type system 'MCOS', the class name and a uint32
    array of the object's ids; then the unnamed subsystem matrix
    (scipy's __function_workspace__)."""
    header = (b"MATLAB 5.0 MAT-file, Platform: GLNXA64, Created on: "
              b"Mon Jan  1 00:00:00 2024").ljust(116, b" ") + b"\0" * 8 \
        + struct.pack("<H", 0x0100) + b"IM"
    ids = _matrix(13, "", _element(6, struct.pack(
        "<6I", 0xdd000000, 2, 1, 1, 1, 1)), dims=(6, 1))
    body = _element(1, b"MCOS") + _element(1, class_name.encode()) + ids
    workspace = _matrix(9, "", _element(2, bytes(8)), dims=(1, 8))
    path.write_bytes(header + _matrix(17, var, body) + workspace)


def opaque_v73(path, var, class_name):
    """A MAT v7.3 file as MATLAB saves an MCOS object: a uint32 dataset
    with the class in MATLAB_class and MATLAB_object_decode = 3."""
    with h5py.File(path, "w", userblock_size=512) as f:
        data = f.create_dataset(var, data=np.array(
            [[0xdd000000, 2, 1, 1, 1, 1]], dtype=np.uint32))
        data.attrs.create("MATLAB_class", np.bytes_(class_name))
        data.attrs.create("MATLAB_object_decode", np.int32(3))
        f.create_group("#subsystem#").create_dataset(
            "MCOS", data=np.zeros((1, 1), dtype=np.uint8))
    with open(path, "r+b") as handle:
        handle.write(make_v73.HEADER.ljust(116, b" ") + b"\0" * 8
                     + b"\x00\x02IM")


@pytest.mark.parametrize("class_name, line", [
    ("timeseries", "s.time = ts.Time; s.signals.values = double(ts.Data); "
                   "s.signals.label = ts.Name;"),
    ("Simulink.SimulationData.Dataset",
     "for k = 1:ts.numElements, e = ts.getElement(k);"),
    ("Simulink.SimulationOutput", "yout = ts.get('yout'); save('ref.mat', "
                                  "'yout')"),
    ("SomeUserClass", "s.signals.values (N x k)"),
])
@pytest.mark.parametrize("writer", [opaque_v5, opaque_v73])
def test_an_opaque_object_is_refused_with_the_matlab_line(
        tmp_path, writer, class_name, line):
    path = tmp_path / "obj.mat"
    writer(path, "ts", class_name)
    with pytest.raises(ReferenceFileError) as caught:
        read_reference(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: variable 'ts' is a MATLAB "
                              f"{class_name} object")
    assert "only MATLAB can decode it" in message and line in message
    assert "\n" not in message


def test_an_object_inside_a_struct_is_refused(tmp_path):
    path = tmp_path / "nested.mat"
    with h5py.File(path, "w", userblock_size=512) as f:
        group = f.create_group("yout")
        group.attrs.create("MATLAB_class", np.bytes_("struct"))
        time = group.create_dataset("time", data=T.T)
        time.attrs.create("MATLAB_class", np.bytes_("double"))
        signals = group.create_group("signals")
        signals.attrs.create("MATLAB_class", np.bytes_("struct"))
        values = signals.create_dataset("values", data=np.zeros((1, 6),
                                                                np.uint32))
        values.attrs.create("MATLAB_class", np.bytes_("timeseries"))
        values.attrs.create("MATLAB_object_decode", np.int32(3))
    with open(path, "r+b") as handle:
        handle.write(make_v73.HEADER.ljust(116, b" ") + b"\0" * 8
                     + b"\x00\x02IM")
    with pytest.raises(ReferenceFileError,
                       match=r"yout.signals is a MATLAB timeseries object.*"
                             r"s.time = yout.signals.Time"):
        read_reference(path)


def v5(**variables):
    def write(path):
        savemat(path, variables)
    return write


def v4(**variables):
    def write(path):
        savemat(path, variables, format="4")
    return write


def v73(**variables):
    def write(path):
        make_v73.write_v73(path, variables)
    return write


def text(content):
    def write(path):
        path.write_text(content)
    return write


def raw(content):
    def write(path):
        path.write_bytes(content)
    return write


def hdf5_without_header(path):
    with h5py.File(path, "w") as f:
        f.create_dataset("t", data=T)


def hdf5_with_an_empty_user_block(path):
    with h5py.File(path, "w", userblock_size=512) as f:
        f.create_dataset("t", data=T)


def hdf5_without_matlab_class(path):
    with h5py.File(path, "w", userblock_size=512) as f:
        f.create_dataset("t", data=T)
    with open(path, "r+b") as handle:
        handle.write(make_v73.HEADER.ljust(116, b" ") + b"\0" * 8
                     + b"\x00\x02IM")


DECREASING = np.array([[0.0], [0.2], [0.1], [0.3]])
FOUR = np.ones((4, 1))
NAN = np.array([[0.0], [np.nan], [1.0], [2.0]])

BAD = {
    # no time
    "no time, struct": (v5(y=structure(np.zeros((0, 0)),
                                       [{"values": FOUR, "label": "F"}])),
                        r"y: no time \(y.time is empty; Simulink's "
                        r"'Structure' format"),
    "no time, v73 struct": (v73(y={"signals": [{"values": FOUR,
                                               "label": "F"}]}),
                            r"no time \(y.time is missing"),
    "no time, plain": (v5(x=FOUR, F=FOUR),
                       r"no time: expected a Structure With Time"),
    "no time, v4 plain": (v4(x=FOUR, F=FOUR), r"no time: expected"),
    "no time, several matrices": (v5(a=np.ones((4, 3)), b=np.ones((4, 2))),
                                  r"no time: several matrices \(a, b\)"),
    "no time, csv": (text("t,F\n0,1\n1,2\n"),
                     r"not a MAT file \(v4 to v7.3\) nor an SDI CSV export "
                     r"\(the first row does not start with a 'time' column"),
    # time not non-decreasing
    "time decreasing, plain": (v5(t=DECREASING, F=FOUR),
                               r"t: time decreases at sample 3, 0.1 s after "
                               r"0.2 s \(times must be non-decreasing\)"),
    "time decreasing, v73 struct": (
        v73(y={"time": DECREASING, "signals": [{"values": FOUR,
                                                "label": "F"}]}),
        r"y.time: time decreases at sample 3"),
    "time decreasing, array": (v4(a=np.hstack([DECREASING, FOUR])),
                               r"column 1 \(time\): time decreases"),
    "time decreasing, csv": (text("time,F\n0,1\n1,2\n0.5,3\n"),
                             r"column 1 \(the time of 'F'\): time "
                             r"decreases at sample 3, 0.5 s after 1 s"),
    # lengths that differ
    "lengths, plain": (v5(t=FOUR, F=np.ones((3, 1))),
                       r"no signals: only the time 't' and F \(3 samples, "
                       r"not t's 4\)"),
    "lengths, struct": (v5(y=structure(FOUR, [{"values": np.ones((3, 1)),
                                               "label": "F"}])),
                        r"y.signals \('F'\): lengths differ: the time has 4 "
                        r"samples"),
    "lengths, v73 struct": (v73(y={"time": FOUR, "signals": [
        {"values": np.ones((5, 1)), "label": "F"}]}), r"lengths differ"),
    # NaN where a value is required
    "NaN value, plain": (v5(t=DECREASING[[0, 1, 3]], F=NAN[:3]),
                         r"variable 'F': sample 2 \(t = 0.2 s\) is "
                         r"nan; every value must be a finite number"),
    "NaN time, struct": (v5(y=structure(NAN, [{"values": FOUR,
                                               "label": "F"}])),
                         r"y.time: time sample 2 is nan"),
    "NaN time, csv": (text("time,F\n0,1\nNaN,2\n"),
                      r"line 3, column 'time': 'NaN' is not a finite number "
                      r"\(a time must be one\)"),
    "inf, csv": (text("time,F\n0,1\n1,inf\n"),
                 r"line 3, column 'F': 'inf' is not a finite number \(an "
                 r"empty or NaN cell is a missing sample\)"),
    "inf, v73 array": (v73(a=np.hstack([T[:4], [[1], [np.inf], [1], [1]]])),
                       r"variable 'a' column 2 \('col2', unnamed: name the "
                       r"columns with --columns t,...\): sample 2 \(t = "
                       r"0.1 s\) is inf"),
    "not a number, csv": (text("time,F\n0,1\n1,abc\n"),
                          r"line 3, column 'F': 'abc' is not a number"),
    "a value with no time, csv": (text("time,F\n0,1\n,2\n"),
                                  r"a value with no time"),
    "too many cells, csv": (text("time,F\n0,1,7\n"),
                            r"line 2: 3 cells, more than the 2 names"),
    # HDF5 that is not a MAT file
    "hdf5 without header": (hdf5_without_header,
                            r"an HDF5 file but not a MAT file \(no 512-byte "
                            r"MATLAB header"),
    "hdf5 with empty user block": (hdf5_with_an_empty_user_block,
                                   r"an HDF5 file but not a MAT file \(its "
                                   r"512-byte header does not start with "
                                   r"'MATLAB'\)"),
    "hdf5 without MATLAB_class": (hdf5_without_matlab_class,
                                  r"an HDF5 file but not a MAT file \(no "
                                  r"variable has a MATLAB_class"),
    # unreadable
    "empty file": (raw(b""), r"the file is empty"),
    "binary garbage": (raw(b"\x01\x02\x03\x04\xff\xfe" * 100),
                       r"not a MAT file \(v4 to v7.3\) nor an SDI CSV export "
                       r"\(not text\)"),
    "corrupt v5": (raw((b"MATLAB 5.0 MAT-file".ljust(116, b" ") + b"\0" * 8
                        + b"\x00\x01IM") + b"\x0e\x00\x00\x00\xff\xff\x00\x00"
                       + b"\x01" * 20),
                   r"not a readable MAT v5-v7 file"),
    # no signals
    "no signals, struct": (v5(y={"time": FOUR, "signals": np.zeros(
        (0, 0), dtype=[("values", object)])}), r"y.signals: no signals"),
    "no signals, plain": (v5(t=FOUR), r"no signals: only the time 't'"),
    "no signals, csv": (text("time,F\nUnit:,N\n"),
                        r"no signals: no data rows"),
    "no signal column, csv": (text("time,F,time\n0,1,\n"),
                              r"column 3: a time column with no signal"),
    "only one sample, csv": (text("time,F\n0,1\n"),
                             r"1 time sample; a signal needs at least 2"),
    "no signals, plain beside text": (v5(t=FOUR, F=np.array(["abcd"])),
                                      r"no signals: only the time 't'"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_is_one_line_naming_the_file(tmp_path, case):
    write, pattern = BAD[case]
    path = tmp_path / "ref.dat"
    write(path)
    with pytest.raises(ReferenceFileError) as caught:
        read_reference(path)
    message = str(caught.value)
    assert isinstance(caught.value, InputError)
    assert message.startswith(f"{path}: "), message
    assert "\n" not in message
    assert re.search(pattern, message), message


def test_a_missing_file_and_a_folder(tmp_path):
    with pytest.raises(ReferenceFileError, match=r"missing.mat: no such "
                                                 r"file$"):
        read_reference(tmp_path / "missing.mat")
    with pytest.raises(ReferenceFileError, match=r": a folder; expected a "
                                                 r"MAT or CSV file$"):
        read_reference(tmp_path)


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="root reads any file: an unreadable file needs "
                           "another user")
def test_an_unreadable_file(tmp_path):
    path = tmp_path / "locked.mat"
    path.write_bytes(b"time,F\n0,1\n1,2\n")
    path.chmod(0)
    with pytest.raises(ReferenceFileError, match=r"cannot be read"):
        read_reference(path)


def test_a_file_that_cannot_be_opened(tmp_path, monkeypatch):
    import mrdamper.files.readers.mat as mat
    path = tmp_path / "ref.mat"
    path.write_bytes(b"time,F\n0,1\n1,2\n")

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")
    monkeypatch.setattr(mat, "open", refuse, raising=False)
    with pytest.raises(ReferenceFileError, match=r"ref.mat: cannot be read "
                                                 r"\(Permission denied\)$"):
        read_reference(path)


DOCUMENTED = {
    # the bad-input table's examples (README, mrdamper.studies.errata), with FILE
    "no such file": None,
    "empty": raw(b""),
    "time decreases": v5(yout=structure(DECREASING, [{"values": FOUR,
                                                      "label": "F"}])),
    "lengths": v5(t=FOUR, F=np.ones((3, 1))),
    "nan": v5(t=DECREASING[[0, 1, 3]], F=NAN[:3]),
    "inf in csv": text("time,F\n0,1\n1,inf\n"),
    "time unit": text("time,F\nUnit: fortnight,Unit: N\n0,1\n1,2\n"),
    "no signals": v5(yout={"time": FOUR, "signals": np.zeros(
        (0, 0), dtype=[("values", object)])}),
    "plain, no signals": v5(t=FOUR),
    "abc": text("time,F\n0,1\n1,abc\n"),
    "no time cell": text("time,F\n0,1\n,2\n"),
    "cells": text("time,F\n0,1,7\n"),
    "structure without time": v5(yout=structure(np.zeros((0, 0)), [
        {"values": FOUR, "label": "F"}])),
    "opaque": lambda path: opaque_v5(path, "ts", "timeseries"),
    "columns": v4(simout=np.hstack([T] * 6)),
    "columns, named": v5(yout=structure(T, [{"values": T, "label": "F"}])),
}


@pytest.mark.parametrize("case", sorted(DOCUMENTED))
def test_the_bad_input_table_quotes_the_messages(tmp_path, case):
    path = tmp_path / "FILE"
    if DOCUMENTED[case] is not None:
        DOCUMENTED[case](path)
    columns = ["t", "x", "F"] if case.startswith("columns") else None
    with pytest.raises(ReferenceFileError) as caught:
        read_reference(path, columns=columns)
    message = str(caught.value).replace(str(path), "FILE")
    quoted = quoted_answers()
    # quoted in full, or its start quoted with "..." for the rest
    assert any(q == message or q.endswith("...")
               and message.startswith(q[:-3].rstrip(" (")) for q in quoted), \
        message


# -- what MATLAB itself writes: To File, workspace saves -----------------------

#: A run of 3001 samples, as a To File block or a workspace save holds it.
RUN_T = np.linspace(0.0, 3.0, 3001)
RUN_X = np.sin(RUN_T)
RUN_F = 100.0 * np.cos(RUN_T)


@pytest.mark.parametrize("writer", ["v7", "v73"])
def test_a_to_file_matrix_is_read_time_in_its_first_row(tmp_path, writer):
    """A To File block's MAT file holds one matrix of k + 1 rows, time in
    the first row and a column per time step (MathWorks' To File
    documentation, "Array" format); in v7.3, HDF5 stores MATLAB's
    column-major matrix as an (N, k + 1) dataset, as h5py shows it."""
    path = tmp_path / "tofile.mat"
    matrix = np.vstack([RUN_T, RUN_X, RUN_F])          # MATLAB's 3 x 3001
    if writer == "v7":
        savemat(path, {"ans": matrix})
        assert loadmat(path)["ans"].shape == (3, 3001)
    else:
        make_v73.write_v73(path, {"ans": matrix})
        with h5py.File(path, "r") as f:
            assert f["ans"].shape == (3001, 3)
            assert f["ans"].attrs["MATLAB_class"] == b"double"
        assert path.read_bytes()[:19] == b"MATLAB 7.3 MAT-file"
    notes = []
    x, force = read_reference(path, columns=["t", "x", "F"], notes=notes)
    assert (x.name, force.name) == ("x", "F")
    assert_array_equal(x.t, RUN_T)
    assert_array_equal(x.values, RUN_X)
    assert_array_equal(force.values, RUN_F)
    assert notes == [f"{path}: used ans"]
    with pytest.raises(ReferenceFileError, match=r"has 3 rows \(a To File "
                                                 r"matrix, time in the "
                                                 r"first row\); --columns "
                                                 r"names 2"):
        read_reference(path, columns=["t", "x"])


def workspace(path, writer):
    """A workspace save as ``save('run.mat')`` leaves it: the run's
    vectors beside scalars, a name and a 131-sample summary, and an
    Array variable x_F (t, x, F)."""
    variables = {"tout": RUN_T[:, None], "x": RUN_X[:, None],
                 "F": RUN_F[:, None], "T": np.array([[3.0]]),
                 "Ts": np.array([[1e-3]]), "f": np.array([[0.5]]),
                 "dist2": np.zeros((131, 1)),
                 "x_F": np.column_stack([RUN_T, RUN_X, RUN_F])}
    if writer == "v7":
        savemat(path, {**variables, "label": "run 1"})
    else:
        make_v73.write_v73(path, {**variables, "label": "run 1"})


@pytest.mark.parametrize("writer", ["v7", "v73"])
def test_a_workspace_save_reads_its_signals_and_says_what_it_left(
        tmp_path, writer):
    path = tmp_path / "run.mat"
    workspace(path, writer)
    notes = []
    signals = by_name(read_reference(path, notes=notes))
    assert_array_equal(signals["x"].values, RUN_X)
    assert_array_equal(signals["F"].values, RUN_F)
    assert not {"T", "Ts", "f", "dist2", "label"} & set(signals)
    used, ignored = notes
    assert used.startswith(f"{path}: used tout, ")       # the time first
    assert set(used.split("used ")[1].split(", ")) == {"tout", "x", "F",
                                                         "x_F"}
    for left in ("T (a scalar)", "Ts (a scalar)", "f (a scalar)",
                 "label (char)", "dist2 (131 samples, not tout's 3001)"):
        assert left in ignored, ignored


@pytest.mark.parametrize("writer", ["v7", "v73"])
def test_variables_chosen_need_a_common_time_the_others_none(tmp_path,
                                                             writer):
    path = tmp_path / "run.mat"
    workspace(path, writer)
    notes = []
    force, = read_reference(path, variables=["F"], notes=notes)
    assert force.name == "F"
    assert_array_equal(force.values, RUN_F)
    assert notes[0] == f"{path}: used tout, F"
    assert set(notes[1].split("--variable: ")[1].split(", ")) == {
        "x", "T", "Ts", "f", "dist2", "x_F", "label"}
    # the Array variable picked, its columns named
    x, f = read_reference(path, variables=["x_F"], columns=["t", "x", "F"])
    assert_array_equal(f.values, RUN_F)
    assert_array_equal(x.t, RUN_T)
    with pytest.raises(ReferenceFileError,
                       match="variable 'dist2': lengths differ: tout has "
                             "3001 samples, dist2 131"):
        read_reference(path, variables=["F", "dist2"])
    with pytest.raises(ReferenceFileError,
                       match=r"--variable 'y': no such variable \(the file "
                             r"holds "):
        read_reference(path, variables=["y"])


def test_a_scalar_t_beside_the_time_is_a_parameter(tmp_path):
    """``T`` (the run's length, a scalar) is no time, though its name is
    t in another case; the time is tout."""
    path = tmp_path / "run.mat"
    savemat(path, {"T": 3.0, "tout": RUN_T[:, None], "F": RUN_F[:, None]})
    force, = read_reference(path)
    assert_array_equal(force.t, RUN_T)
