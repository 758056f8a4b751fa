"""Runs written for MATLAB and Simulink (``--mat``, ``--sdi-csv`` and
reproduce's ``matlab/`` folder), read back by scipy, by GNU Octave (an
independent MAT reader) and by Python's csv module."""

import argparse
import csv
import re
import shutil
import subprocess

import numpy as np
import pytest
import scipy.io

from cli_runner import mrdamper
from mrdamper.studies import scenarios
from mrdamper.files.exports import (MATLAB_KEYWORDS, matlab_names, write_mat,
                              write_sdi_csv)
from mrdamper.studies.numbers import rounded
from mrdamper.engine.simulation import signal_values

#: The run exported: the modified model (its y too) under current steps,
#: 60,001 rows, so the streamed run comes in two chunks of 50,000 and more.
SIMULATE = ["simulate", "--model", "mbw", "--current", "0@0,2@20,5@40",
            "--duration", "60"]

#: Signal -> unit as the files give it (z has none).
UNITS = {"F": "N", "Fc": "N", "x": "m", "xdot": "m/s", "i": "A", "u": "A",
         "z": "", "y": "m"}

#: The fields of Simulink's Structure With Time, and of each signal.
STRUCT_FIELDS = ("time", "signals")
SIGNAL_FIELDS = ("values", "label", "blockName", "dimensions", "units")


def reference_run(argv):
    """The run ``mrdamper ARGV`` makes, simulated here in one piece."""
    from mrdamper.cli import build_parser
    from mrdamper.cli.commands.simulate import scenario_of
    from mrdamper.engine.runs import run
    scenario = scenario_of(build_parser().parse_args(argv))
    return scenario.name, run(scenario)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    folder = tmp_path_factory.mktemp("exports")
    done = mrdamper(*SIMULATE, "--mat", str(folder / "run.mat"),
                    "--sdi-csv", str(folder / "run.csv"),
                    "--csv", str(folder / "plain.csv"))
    assert done.returncode == 0, done.stderr
    name, response = reference_run(SIMULATE)
    return folder, done, name, response


def struct_of(mat, name):
    """The (1, 1) struct ``name`` of a loadmat result, checked."""
    struct = mat[name]
    assert struct.shape == (1, 1) and struct.dtype.names == STRUCT_FIELDS
    return struct[0, 0]


def text(cell):
    """A MATLAB char array of loadmat as a str ('' for an empty one)."""
    return str(cell[0]) if cell.size else ""


def check_structure_with_time(struct, response, system):
    """``struct`` is Simulink's Structure With Time of ``response``, its
    numbers exactly the run's."""
    n = len(response.time)
    time = struct["time"]
    assert time.shape == (n, 1) and time.dtype == np.float64
    assert np.array_equal(time[:, 0], response.time)
    signals = struct["signals"]
    assert signals.dtype.names == SIGNAL_FIELDS
    expected = [s for s in UNITS if signal_values(response, s) is not None]
    assert signals.shape == (1, len(expected))
    labels = []
    for k in range(signals.shape[1]):
        signal = signals[0, k]
        label = text(signal["label"])
        labels.append(label)
        values = signal["values"]
        assert values.shape == (n, 1) and values.dtype == np.float64
        assert np.array_equal(values[:, 0], signal_values(response, label))
        assert text(signal["blockName"]) == f"mrdamper/{system}/{label}"
        assert signal["dimensions"].shape == (1, 1)
        assert signal["dimensions"][0, 0] == 1.0
        assert text(signal["units"]) == UNITS[label]
    assert labels == expected


def read_sdi(path):
    """Names, metadata rows and data of an SDI CSV file."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:3], np.array(rows[3:], dtype=float)


def check_sdi_layout(names, metadata, labels):
    assert names == ["time", *labels]
    assert metadata[0] == [""] + [f"Unit: {UNITS[s]}" if UNITS[s] else ""
                                  for s in labels]
    assert metadata[1] == [""] + ["Interp: linear"] * len(labels)


# -- --mat -------------------------------------------------------------------

def test_mat_export_is_simulinks_structure_with_time(exported):
    folder, done, name, response = exported
    mat = scipy.io.loadmat(folder / "run.mat")
    assert [k for k in mat if not k.startswith("__")] == ["simulate"]
    check_structure_with_time(struct_of(mat, "simulate"), response,
                              response.sysname)
    assert f"wrote {folder / 'run.mat'}" in done.stdout


def test_mat_export_is_v7(exported):
    """A MAT v7 file: the v5 header (version 0x0100, 'IM') and compressed
    variables (miCOMPRESSED, 15); its header text is fixed, so two
    exports of one run are the same bytes."""
    folder, _, name, response = exported
    data = (folder / "run.mat").read_bytes()
    assert data.startswith(b"MATLAB 5.0 MAT-file")
    assert data[124:128] == b"\x00\x01IM"
    assert int.from_bytes(data[128:132], "little") == 15
    assert not re.search(rb"Created on", data[:116])
    again = folder / "again.mat"
    write_mat(again, [(name, response)])
    assert again.read_bytes() == data, \
        "the streamed export differs from one of the whole run"


@pytest.mark.skipif(shutil.which("octave") is None,
                    reason="GNU Octave is not installed (apt-get install "
                           "octave): the independent MAT reader")
def test_octave_loads_the_mat_export(exported):
    folder, _, _, response = exported
    script = (
        "load('run.mat'); s = simulate;"
        "printf('%d %d %d\\n', size(s.time), numel(s.signals));"
        "for k = 1:numel(s.signals) g = s.signals(k);"
        " printf('%s|%s|%s|%g|%d %d\\n', g.label, g.blockName, g.units,"
        " g.dimensions, size(g.values)); end;"
        "printf('%.17g\\n', [s.time, s.signals.values]);")
    done = subprocess.run(["octave", "--no-gui", "--quiet", "--eval", script],
                          cwd=folder, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    n = len(response.time)
    labels = [s for s in UNITS if signal_values(response, s) is not None]
    assert lines[0] == f"{n} 1 {len(labels)}"
    assert lines[1:1 + len(labels)] == [
        f"{s}|mrdamper/{response.sysname}/{s}|{UNITS[s]}|1|{n} 1"
        for s in labels]
    # %.17g reads back as the same double: the numbers exactly
    numbers = np.array(lines[1 + len(labels):], dtype=float)
    columns = numbers.reshape(len(labels) + 1, n)   # column-major
    assert np.array_equal(columns[0], response.time)
    for label, values in zip(labels, columns[1:]):
        assert np.array_equal(values, signal_values(response, label)), label


# -- --sdi-csv ---------------------------------------------------------------

def test_sdi_csv_export_reads_back_exactly(exported):
    """The SDI layout (names with time first, Unit: and Interp: rows);
    every number written in the shortest form that reads back as the same
    double, so the numbers are the run's exactly."""
    folder, done, name, response = exported
    names, metadata, data = read_sdi(folder / "run.csv")
    labels = [s for s in UNITS if signal_values(response, s) is not None]
    check_sdi_layout(names, metadata, labels)
    assert data.shape == (len(response.time), len(labels) + 1)
    assert np.array_equal(data[:, 0], response.time)
    for k, label in enumerate(labels, 1):
        assert np.array_equal(data[:, k], signal_values(response, label))
    # the streamed file is the file of the whole run, byte for byte
    whole = folder / "whole.csv"
    write_sdi_csv(whole, (name, response))
    assert whole.read_bytes() == (folder / "run.csv").read_bytes()
    # and the plain --csv (%.10g) of the same run agrees to its digits
    with open(folder / "plain.csv", newline="") as f:
        plain = list(csv.reader(f))
    columns = plain[0]
    values = np.array(plain[1:], dtype=float)
    for k, label in enumerate(names):
        reference = values[:, columns.index("t" if label == "time"
                                            else label)]
        assert np.allclose(data[:, k], reference, rtol=1e-9, atol=1e-300)
    assert f"wrote {folder / 'run.csv'}" in done.stdout


def test_track_writes_both_exports(tmp_path):
    done = mrdamper("track", "--waveform", "square", "--mat",
                    str(tmp_path / "t.mat"), "--sdi-csv",
                    str(tmp_path / "t.csv"), "--csv", str(tmp_path / "p.csv"))
    assert done.returncode == 0, done.stderr
    mat = scipy.io.loadmat(tmp_path / "t.mat")
    assert [k for k in mat if not k.startswith("__")] == ["track_square"]
    struct = struct_of(mat, "track_square")
    labels = [text(s["label"]) for s in struct["signals"][0]]
    assert labels == ["F", "Fc", "x", "xdot", "i", "u", "z"]
    names, metadata, data = read_sdi(tmp_path / "t.csv")
    check_sdi_layout(names, metadata, labels)
    assert np.array_equal(data[:, 0], struct["time"][:, 0])
    for k, signal in enumerate(struct["signals"][0], 1):
        assert text(signal["units"]) == UNITS[labels[k - 1]]
        assert text(signal["blockName"]) == \
            f"mrdamper/force_tracking/{labels[k - 1]}"
        assert np.array_equal(data[:, k], signal["values"][:, 0])
    with open(tmp_path / "p.csv", newline="") as f:
        plain = list(csv.reader(f))
    values = np.array(plain[1:], dtype=float)
    assert np.allclose(values[:, plain[0].index("F")], data[:, 1],
                       rtol=1e-9, atol=1e-6)


# -- names -------------------------------------------------------------------

def test_matlab_names_are_valid_and_unique():
    names = ["table_4_1/current_3A", "table_4_1/current-3A", "1st run",
             "end", "Émile", "x" * 80, "x" * 80, "_", "a_2", "a", "a"]
    got = matlab_names(names)
    assert got[:5] == ["table_4_1_current_3A", "table_4_1_current_3A_2",
                       "run_1st_run", "end_", "run__mile"]
    assert got[5] == "x" * 63 and got[6] == "x" * 61 + "_2"
    assert got[7:] == ["run__", "a_2", "a", "a_3"]
    assert len(set(got)) == len(got)
    for name in got:
        assert re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,62}", name), name
        assert name not in MATLAB_KEYWORDS


# -- bad output paths ---------------------------------------------------------

RUNS = {"simulate": ["simulate", "--duration", "1"],
        "track": ["track", "--waveform", "sine", "--duration", "1"]}


@pytest.mark.parametrize("command", sorted(RUNS))
@pytest.mark.parametrize("option", ["--mat", "--sdi-csv"])
@pytest.mark.parametrize("case", ["folder", "inside a file", "missing folder",
                                  "standard output", "same as --csv"])
def test_bad_output_path_is_refused_before_the_run(tmp_path, command, option,
                                                   case):
    (tmp_path / "FILE").write_text("not a folder\n")
    (tmp_path / "DIR").mkdir()
    path, extra, answer = {
        "folder": ("DIR", [], f"argument {option}: DIR is a folder; expected "
                              f"a file name"),
        "inside a file": ("FILE/run.out", [], f"argument {option}: FILE is a "
                          f"file, so FILE/run.out cannot be written"),
        "missing folder": ("missing/run.out", [], f"argument {option}: folder "
                           f"missing does not exist (create it first)"),
        "standard output": ("-", [], f"argument {option}: '-' (standard "
                            f"output) is not possible here; give a file "
                            f"name"),
        "same as --csv": ("./run.out", ["--csv", "run.out"],
                          f"argument {option}: the same file as --csv"),
    }[case]
    done = mrdamper(*RUNS[command], option, path, *extra, cwd=tmp_path)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].endswith(answer), done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["DIR", "FILE"]
    assert not list((tmp_path / "DIR").iterdir())


def test_an_export_beyond_max_output_mb_is_refused(tmp_path):
    done = mrdamper("simulate", "--duration", "1e6", "--mat",
                    str(tmp_path / "run.mat"))
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "mrdamper simulate: error: argument --mat: the output would be about "
        "56,000 MB (1,000,000,001 rows of 7 signals), more than "
        "--max-output-mb 1024; shorten --duration, lower "
        "--samples-per-second or raise --max-output-mb"]
    assert not list(tmp_path.iterdir())


def test_a_mat_export_beyond_the_v7_variable_limit_is_refused(tmp_path):
    """MAT v7 holds less than 2 GB per variable (scipy cannot write more,
    MATLAB needs v7.3 beyond), whatever --max-output-mb allows."""
    done = mrdamper("simulate", "--duration", "40000", "--max-output-mb",
                    "1e5", "--mat", str(tmp_path / "run.mat"))
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "mrdamper simulate: error: argument --mat: the run would be about "
        "2,240 MB of values (40,000,001 rows of 7 signals); a MAT v7 file "
        "holds less than 2 GB per variable (MATLAB's limit; beyond it needs "
        "v7.3); shorten --duration, lower --samples-per-second or write "
        "--sdi-csv"]
    assert not list(tmp_path.iterdir())


def test_a_mat_export_beyond_memory_is_refused(monkeypatch):
    from mrdamper.cli.commands import common
    from mrdamper.constants.errors import CommandError
    monkeypatch.setattr(common, "available_memory", lambda: 200e6)
    args = argparse.Namespace(csv=None, rrd=None, mat="run.mat",
                              sdi_csv="run.csv", max_output_mb=1024.0)
    common.check_size(args, 1_000_001, 7)          # 168 MB: fits
    with pytest.raises(CommandError, match=r"^argument --mat: the MAT file "
                       r"is written from the whole run in memory, about 504 "
                       r"MB \(3,000,001 rows of 7 signals\), more than the "
                       r"200 MB available"):
        common.check_size(args, 3_000_001, 7)
    args.mat = None                                 # the SDI CSV streams
    common.check_size(args, 3_000_001, 7)


# -- reproduce ----------------------------------------------------------------

def test_reproduce_writes_the_matlab_folder(reproduced):
    out, results, done = reproduced
    folder = out / "matlab"
    runs = (list(scenarios.BW_VS_MBW.values())
            + list(scenarios.TABLE_4_1.values())
            + list(scenarios.TRACKING_RUNS.values()))
    names = [s.name for s in runs]
    expected_files = {"runs.mat"} | {n.replace("/", "__") + ".csv"
                                     for n in names}
    assert {p.name for p in folder.iterdir()} == expected_files
    mat = scipy.io.loadmat(folder / "runs.mat")
    variables = [k for k in mat if not k.startswith("__")]
    assert sorted(variables) == sorted(matlab_names(names))
    for name, variable in zip(names, matlab_names(names)):
        struct = struct_of(mat, variable)
        signals = struct["signals"]
        assert signals.dtype.names == SIGNAL_FIELDS
        labels = [text(s["label"]) for s in signals[0]]
        assert labels[0] == "F" and "x" in labels and "i" in labels
        n = struct["time"].shape[0]
        assert struct["time"].shape == (n, 1) and n > 1000
        csv_names, metadata, data = read_sdi(
            folder / (name.replace("/", "__") + ".csv"))
        check_sdi_layout(csv_names, metadata, labels)
        assert np.array_equal(data[:, 0], struct["time"][:, 0]), name
        for k, signal in enumerate(signals[0], 1):
            assert signal["values"].shape == (n, 1)
            assert text(signal["units"]) == UNITS[labels[k - 1]]
            assert np.array_equal(data[:, k], signal["values"][:, 0]), name
    # the numbers are the ones the results come from
    for row in results["table_4_1"]:
        scenario = scenarios.TABLE_4_1[row["current_A"]]
        struct = struct_of(mat, matlab_names([scenario.name])[0])
        force = struct["signals"][0, 0]["values"][:, 0]
        assert rounded(float(force.max())) == row["peak_N"]
    assert any(line.startswith("matlab: matlab/runs.mat and 11 SDI CSV")
               for line in done.stderr.splitlines())
