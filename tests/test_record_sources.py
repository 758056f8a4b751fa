"""A lab's own record as it is: a MATLAB workspace save with a time
vector beside an N x 3 array in mm, mm/s and N, and no command column
(the command was constant and not recorded), read by identify and
validate through ``--columns`` in MATLAB's syntax and ``--command``; its
bad input refused in one line before any work; a bare CSV header in mm
warned of."""

import json

import numpy as np
import pytest
import scipy.io

from cli_runner import mrdamper_here
from mrdamper.constants.zoo import PARAMETERS
from mrdamper.files.measured import parse_columns, read_measured
from mrdamper.files.sources import parse_command, read_record
from mrdamper.studies.identification import simulated_trace

RATE = 250
T = np.arange(0, 1.6 * RATE + 1) / RATE
X = 0.012 * np.sin(2 * np.pi * 1.4 * T)
XDOT = 0.012 * 2 * np.pi * 1.4 * np.cos(2 * np.pi * 1.4 * T)
COLUMNS = "x=rec(:,1)[mm],xdot=rec(:,2)[mm/s],F=rec(:,3)[N]"


@pytest.fixture(scope="module")
def lab_save(tmp_path_factory):
    """tout (N x 1), rec = [x mm, xdot mm/s, F N] (N x 3) and a scalar,
    as MATLAB's save writes a workspace (v5); the force bw's at 1 A."""
    force = simulated_trace(
        "bw", {"t": T, "x": X, "xdot": XDOT, "i": np.full_like(T, 1.0)},
        dict(PARAMETERS["bw"]), noise_N=2.0, seed=3).F
    path = tmp_path_factory.mktemp("lab") / "test01.mat"
    scipy.io.savemat(path, {"tout": T[:, None],
                            "rec": np.c_[X * 1e3, XDOT * 1e3, force],
                            "gain": 3.0})
    return path, force


def test_a_workspace_save_is_read_in_si_with_its_stated_command(lab_save):
    path, force = lab_save
    record = read_record(path, parse_columns(COLUMNS), None,
                         parse_command("1000", "mA"))
    assert record.command_unit == "A"
    np.testing.assert_allclose(record.command, 1.0, rtol=0, atol=0)
    np.testing.assert_allclose(record.t, T, rtol=0, atol=1e-12)
    np.testing.assert_allclose(record.x, X, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(record.xdot, XDOT, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(record.F, force, rtol=0, atol=0)
    assert record.rate_hz == pytest.approx(RATE, rel=1e-9)


def test_a_fit_of_the_save_round_trips_through_its_file(lab_save, tmp_path):
    path, _ = lab_save
    fit, scores = tmp_path / "fit.json", tmp_path / "scores.json"
    done = mrdamper_here("identify", "--model", "bw", "--csv", path,
                         "--columns", COLUMNS, "--command", "1", "A",
                         "--budget", "4", "--initial-state", "rest",
                         "--out", fit)
    assert done.returncode == 0, done.stderr
    written = json.loads(fit.read_text())
    assert written["command"] == "A"
    assert written["fit"]["currents_A"] == [1.0, 1.0]
    done = mrdamper_here("validate", "--params", fit, "--csv", path,
                         "--columns", COLUMNS, "--command", "1", "A",
                         "--json", scores)
    assert done.returncode == 0, done.stderr
    found = json.loads(scores.read_text())["windows"][0]["rms_N"]
    assert found == pytest.approx(written["fit"]["rms_error_N"], rel=1e-6)


@pytest.mark.parametrize("columns, command, words", [
    ("x=rec(:,1)[mm],xdot=rec(:,2)[mm/s],F=force[N]", ["1", "A"],
     ["no variable 'force'", "tout (401x1)", "rec (401x3)"]),
    ("x=rec(:,4)[mm],F=rec(:,3)[N]", ["1", "A"],
     ["rec is 401x3", "rec(:,1) to rec(:,3)"]),
    ("x=rec[mm],F=rec(:,3)[N]", ["1", "A"], ["401x3 matrix", "x=rec(:,1)"]),
    (COLUMNS, ["1", "N"], ["--command", "'N'", "V, mV, A or mA"]),
    (COLUMNS, ["7", "A"], ["--command", "7 A", "0-5 A"]),
    (COLUMNS, ["3", "V"], ["--command", "3 V", "0-2.25 V"]),
    (COLUMNS + ",i=gain[A]", ["1", "A"], ["--command", "has a command"]),
    ("t=gain," + COLUMNS, ["1", "A"], ["different lengths", "t=gain 1"]),
])
def test_bad_sources_are_one_line_and_write_nothing(lab_save, tmp_path,
                                                    columns, command, words):
    path, _ = lab_save
    out, params = tmp_path / "scores.json", tmp_path / "bw.json"
    params.write_text(json.dumps({"model": "bw", "params": {}}))
    done = mrdamper_here("validate", "--params", "spencer1997"
                         if command[1] == "V" else params,
                         "--csv", path, "--columns", columns, "--command",
                         *command, "--json", out)
    assert done.returncode == 2
    line = done.stderr.strip()
    assert "\n" not in line
    for word in words:
        assert word in line, line
    assert not out.exists()


def test_a_bare_header_in_mm_is_warned_of(tmp_path):
    path = tmp_path / "bare.csv"
    np.savetxt(path, np.c_[T, X * 1e3, XDOT * 1e3, np.full_like(T, 0.5),
                           100 * np.sin(T)], delimiter=",",
               header="t,x,xdot,i,F", comments="", fmt="%.10g")
    record = read_measured(path)
    said = [w for w in record.warnings if "no unit" in w]
    assert len(said) == 2, record.warnings
    assert "x (x) has no unit and reaches 12" in said[0]
    assert "x=x[mm]" in said[0] and "xdot=xdot[mm/s]" in said[1]
    assert not any("F" in w for w in said)


def test_an_unknown_constant_command_is_a_passive_damper(lab_save,
                                                         tmp_path):
    """identify --command unknown: the file says so and holds no slope;
    validate, simulate and a passive ride run it at its one command, and
    whatever would command it otherwise is refused in one line, before
    anything is written."""
    path, _ = lab_save
    fit, scores = tmp_path / "passive.json", tmp_path / "scores.json"
    done = mrdamper_here("identify", "--model", "bw", "--csv", path,
                         "--columns", COLUMNS, "--command", "unknown",
                         "--budget", "4", "--initial-state", "rest",
                         "--out", fit)
    assert done.returncode == 0, done.stderr
    assert "a passive damper" in done.stdout
    written = json.loads(fit.read_text())
    assert written["command"] == "unknown"
    assert not {"alpha_b", "c0b", "k0b", "eta"} & set(written["params"])
    done = mrdamper_here("validate", "--params", fit, "--csv", path,
                         "--columns", COLUMNS, "--command", "unknown",
                         "--json", scores)
    assert done.returncode == 0, done.stderr
    found = json.loads(scores.read_text())["windows"][0]["rms_N"]
    assert found == pytest.approx(written["fit"]["rms_error_N"], rel=1e-6)
    run = tmp_path / "run.csv"
    done = mrdamper_here("simulate", "--params", fit, "--duration", "1",
                         "--csv", run)
    assert done.returncode == 0, done.stderr
    assert run.exists()
    out = tmp_path / "refused"
    for args in (("validate", "--params", fit, "--csv", path, "--columns",
                  COLUMNS, "--command", "1", "A", "--json", out),
                 ("simulate", "--params", fit, "--current", "2", "--csv",
                  out),
                 ("ride", "--params", fit, "--controller", "skyhook",
                  "--json", out),
                 ("track", "--params", fit, "--waveform", "sine", "--csv",
                  out),
                 ("validate", "--params", fit, "--csv", path, "--columns",
                  COLUMNS, "--command", "1", "--json", out)):
        done = mrdamper_here(*args)
        assert done.returncode == 2, (args, done.stderr)
        assert "\n" not in done.stderr.strip()
        assert "unknown" in done.stderr or "VALUE UNIT" in done.stderr
        assert not out.exists()


def test_a_voltage_profile_drives_a_damper_fitted_to_a_voltage(tmp_path):
    """simulate --current-profile t,v [V] under Spencer et al.'s set (a
    command in V), read by the one unit table: the run's command is the
    profile, held; a current's column in V, a voltage beyond the driver's
    2.25 V and a voltage for parameters in A are refused in one line."""
    profile = tmp_path / "volt.csv"
    profile.write_text("t,v [mV]\n0,0\n0.5,1200\n1,2000\n")
    run = tmp_path / "run.csv"
    done = mrdamper_here("simulate", "--params", "spencer1997",
                         "--current-profile", profile, "--duration", "1",
                         "--csv", run)
    assert done.returncode == 0, done.stderr
    header, *rows = run.read_text().splitlines()
    i = header.split(",").index("i")
    t = np.array([float(r.split(",")[0]) for r in rows])
    command = np.array([float(r.split(",")[i]) for r in rows])
    expected = np.where(t < 0.5, 0.0, np.where(t < 1.0, 1.2, 2.0))
    np.testing.assert_allclose(command, expected, atol=1e-12)
    for text, params, words in (
            ("t,i [V]\n0,0\n1,1\n", "spencer1997", "unit of voltage"),
            ("t,v [V]\n0,0\n1,3\n", "spencer1997", "0-2.25 V"),
            ("t,v [V]\n0,0\n1,1\n", None, "command is in V")):
        bad = tmp_path / "bad.csv"
        bad.write_text(text)
        args = ["simulate", "--current-profile", bad, "--duration", "1",
                "--csv", tmp_path / "no.csv"]
        done = mrdamper_here(*args, *(["--params", params] if params
                                      else []))
        assert done.returncode == 2 and words in done.stderr, done.stderr
        assert not (tmp_path / "no.csv").exists()


def test_simulate_plays_a_motion_and_a_profile_saved_from_matlab(tmp_path):
    """simulate --motion and --current-profile read MAT files (variables
    named as the signals, the time from tout) through the record reader:
    the run equals the one of the same samples written as CSV, read by the
    CSV reader; a MAT file without x names its variables, one beyond the
    stroke names the sample, both before any work."""
    t = np.linspace(0.0, 1.0, 401)
    x = 0.01 * np.sin(2 * np.pi * 2 * t)
    steps = np.array([0.0, 0.4, 1.0]), np.array([0.5, 2.0, 2.0])
    scipy.io.savemat(tmp_path / "motion.mat", {"tout": t[:, None],
                                               "x": x[:, None]})
    scipy.io.savemat(tmp_path / "profile.mat", {"t": steps[0],
                                                "i": steps[1]})
    (tmp_path / "motion.csv").write_text(
        "t,x [mm]\n" + "".join(f"{a:.17g},{1e3 * b:.17g}\n"
                                for a, b in zip(t, x)))
    (tmp_path / "profile.csv").write_text(
        "t,i [mA]\n" + "".join(f"{a:.17g},{1e3 * b:.17g}\n" for a, b in
                               zip(*steps)))
    runs = []
    for kind in ("mat", "csv"):
        out = tmp_path / f"run_{kind}.csv"
        done = mrdamper_here("simulate", "--motion",
                             tmp_path / f"motion.{kind}", "--current-profile",
                             tmp_path / f"profile.{kind}", "--csv", out)
        assert done.returncode == 0, done.stderr
        runs.append(np.loadtxt(out, delimiter=",", skiprows=1))
    assert runs[0].shape == runs[1].shape and len(runs[0]) > 100
    # the CSV's mm round to the last bit of a double: the runs agree to
    # the adaptive solver's response to that, far below a wrong unit or
    # time base
    np.testing.assert_allclose(runs[0], runs[1], rtol=1e-7, atol=1e-7)
    header = (tmp_path / "run_mat.csv").read_text().split("\n", 1)[0]
    i = runs[0][:, header.split(",").index("i")]
    np.testing.assert_array_equal(i, np.where(runs[0][:, 0] < 0.4, 0.5, 2.0))
    scipy.io.savemat(tmp_path / "pos.mat", {"tout": t, "pos": x})
    scipy.io.savemat(tmp_path / "far.mat", {"tout": t, "x": 200 * x})
    scipy.io.savemat(tmp_path / "gap.mat", {"tout": t, "x": np.where(
        t == t[7], np.nan, x)})
    for name, words in (("pos.mat", "variables: tout (1x401), pos (1x401)"),
                        ("far.mat", "stroke"),
                        ("gap.mat", "x, sample 8: not a finite number")):
        done = mrdamper_here("simulate", "--motion", tmp_path / name,
                             "--csv", tmp_path / "no.csv")
        assert done.returncode == 2 and words in done.stderr, done.stderr
        assert "argument --motion: " in done.stderr, done.stderr
        assert len(done.stderr.strip().splitlines()) == 1, done.stderr
        assert not (tmp_path / "no.csv").exists()


def test_compare_reads_an_array_beside_its_time_vector(lab_save):
    """compare's reader: the save's rec beside tout, --columns naming
    rec's three columns, takes tout as the time (not rec's first column);
    named with the time first, the array's first column is the time, as
    an Array export holds it; a --columns of the wrong width says both."""
    from mrdamper.files.readers import ReferenceFileError, read_reference
    path, force = lab_save
    signals = {s.name: s for s in read_reference(path, ["x", "xdot", "F"])}
    assert sorted(signals) == ["F", "x", "xdot"]
    np.testing.assert_array_equal(signals["F"].t, T)
    np.testing.assert_array_equal(signals["F"].values, force)
    np.testing.assert_allclose(signals["x"].values, X * 1e3, rtol=1e-12)
    # named time first, the first column is the time, as an Array export
    # holds it: here a displacement, which turns back
    with pytest.raises(ReferenceFileError, match="column 1 \\(time\\)"):
        read_reference(path, ["t", "xdot", "F"])
    with pytest.raises(ReferenceFileError, match="3 columns.*tout"):
        read_reference(path, ["x", "F"])


def v73_save(path, variables):
    """A MAT v7.3 file of double ``variables`` as MATLAB's save -v7.3
    writes them: HDF5 after a 512-byte header, each dataset stored
    transposed (MATLAB's column-major order) with its MATLAB_class."""
    import h5py
    from test_references import make_v73
    with h5py.File(path, "w", userblock_size=512) as f:
        for name, value in variables.items():
            data = f.create_dataset(name, data=np.atleast_2d(value).T)
            data.attrs.create("MATLAB_class", np.bytes_("double"))
    with open(path, "r+b") as handle:
        handle.write(make_v73.HEADER.ljust(116, b" ") + b"\0" * 8
                     + b"\x00\x02IM")


def test_a_v73_save_is_read_and_a_dataset_in_it_refused(lab_save, tmp_path):
    """The same record saved -v7.3 reads as the v5 save does; a Simulink
    Dataset saved instead is one line with the MATLAB line that saves it
    as a struct, and nothing written."""
    from test_references import opaque_v73
    v5, force = lab_save
    path = tmp_path / "test01_v73.mat"
    rec = np.c_[X * 1e3, XDOT * 1e3, force]
    v73_save(path, {"tout": T[:, None], "rec": rec})
    stated = parse_command("1", "A")
    ours = read_record(path, parse_columns(COLUMNS), None, stated)
    theirs = read_record(v5, parse_columns(COLUMNS), None, stated)
    for name in ("t", "x", "xdot", "F", "command"):
        np.testing.assert_array_equal(getattr(ours, name),
                                      getattr(theirs, name))
    dataset = tmp_path / "logsout.mat"
    opaque_v73(dataset, "logsout", "Simulink.SimulationData.Dataset")
    out = tmp_path / "scores.json"
    done = mrdamper_here("validate", "--params", "spencer1997", "--csv",
                         dataset, "--columns", "x=logsout(:,1),F=logsout(:,2)",
                         "--command", "1", "V", "--json", out)
    assert done.returncode == 2
    assert "MATLAB Simulink.SimulationData.Dataset object" in done.stderr
    assert "getElement" in done.stderr and "\n" not in done.stderr.strip()
    assert not out.exists()
