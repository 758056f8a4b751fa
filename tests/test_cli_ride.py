"""``mrdamper ride`` as a user runs it: the outputs of a short run against
an independent reading of them, and bad input refused before any work,
with nothing written."""

import csv
import json

import numpy as np
import pytest

from cli_runner import mrdamper
from mrdamper.constants.vehicle import QUARTER_CAR


def test_a_short_ride_writes_json_csv_and_rrd_that_agree(tmp_path):
    out = {k: tmp_path / f"ride.{k}" for k in ("json", "csv", "rrd")}
    done = mrdamper("ride", "--controller", "skyhook", "--road", "bump",
                    "--json", str(out["json"]), "--csv", str(out["csv"]),
                    "--rrd", str(out["rrd"]))
    assert done.returncode == 0, done.stderr
    data = json.loads(out["json"].read_text())
    assert set(data) >= {"metrics", "vehicle", "controller", "road"}
    assert set(data["metrics"]) == {
        "body_acceleration_rms", "body_acceleration_wk_rms",
        "suspension_travel_rms", "suspension_travel_max", "tyre_load_rms"}
    assert data["vehicle"] == dict(QUARTER_CAR)
    assert data["controller"]["name"] == "skyhook"
    assert data["road"]["kind"] == "bump"
    # the backend and solver that ran, not the requested LSODA: the
    # compiled default integrates with RK45 at 100 times tighter tolerances
    assert data["backend"] == "compiled"
    requested = data["solver"]["requested"]
    assert requested["method"] == "LSODA"
    assert data["solver"]["method"] == "RK45"
    assert data["solver"]["rtol"] == pytest.approx(requested["rtol"] / 100)
    assert data["solver"]["text"] in done.stdout
    with open(out["csv"], newline="") as handle:
        rows = list(csv.reader(handle))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    assert header[0] == "t" and {"zr", "zs", "zu", "x", "xdot", "zs_ddot",
                                 "tyre_load", "Fc", "F", "i"} <= set(header)
    column = {name: values[:, k] for k, name in enumerate(header)}
    # the metrics, recomputed from the CSV by plain numpy (a bump from
    # rest: over the whole run)
    assert data["metrics"]["suspension_travel_max"] == pytest.approx(
        np.abs(column["x"]).max(), rel=1e-8)
    assert data["metrics"]["tyre_load_rms"] == pytest.approx(
        np.sqrt(np.mean(column["tyre_load"] ** 2)), rel=1e-8)
    # the CSV's own physics: the body's acceleration is Newton's law of
    # the written forces, and the travel is body minus wheel
    ms, ks = QUARTER_CAR["ms"], QUARTER_CAR["ks"]
    np.testing.assert_allclose(column["zs_ddot"],
                               (-ks * column["x"] - column["F"]) / ms,
                               atol=1e-6)
    np.testing.assert_allclose(column["x"], column["zs"] - column["zu"],
                               atol=1e-9)
    # the road is the haversine bump: its peak is the bump's height
    assert column["zr"].max() == pytest.approx(data["road"]["height_m"],
                                               rel=1e-6)
    assert out["rrd"].stat().st_size > 1000
    assert "body_acceleration_wk_rms" in done.stdout


def test_a_passive_linear_ride_takes_a_vehicle_file(tmp_path):
    vehicle = tmp_path / "car.json"
    vehicle.write_text(json.dumps({"ms": 400, "mu": 50, "ks": 20000,
                                   "kt": 200000}))
    target = tmp_path / "ride.json"
    done = mrdamper("ride", "--damper", "linear", "--damping", "1500",
                    "--vehicle", str(vehicle), "--road", "bump",
                    "--duration", "2", "--json", str(target))
    assert done.returncode == 0, done.stderr
    data = json.loads(target.read_text())
    assert data["vehicle"] == {"ms": 400.0, "mu": 50.0, "ks": 20000.0,
                               "kt": 200000.0}
    assert data["damper"] == {"model": "linear", "damping_N_s_per_m": 1500.0}
    assert data["duration_s"] == 2.0


BAD = [
    (["--controller", "sky"], "argument --controller: invalid choice"),
    (["--road", "Z"], "argument --road: invalid choice"),
    (["--speed", "0"], "argument --speed: 0 is outside the allowed range"),
    (["--speed", "-3"], "argument --speed"),
    (["--duration", "0"], "argument --duration"),
    (["--current", "7"], "argument --current"),
    (["--damper", "linear", "--controller", "skyhook"],
     "argument --controller: skyhook needs a damper with a current input"),
    (["--damper", "linear", "--current", "1"], "argument --current"),
    (["--controller", "skyhook", "--current", "1"], "argument --current"),
    (["--hybrid-weight", "1.5"], "argument --hybrid-weight"),
    (["--i-min", "3", "--i-max", "2"], "argument --i-min"),
    (["--seed", "-1"], "argument --seed"),
    (["--road", "bump", "--duration", "0.5"], "--duration"),
]


@pytest.mark.parametrize("args, message", BAD, ids=[" ".join(a) for a, _ in
                                                     BAD])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, args,
                                                            message, capsys):
    # in this process (the command line's own main, as a new process runs
    # it), to spare a process start per case
    target = tmp_path / "ride.json"
    code = _main(["ride", *args, "--json", str(target), "--csv",
                  str(tmp_path / "ride.csv")])
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], err
    assert list(tmp_path.iterdir()) == []


def _main(argv):
    """``mrdamper.cli.main(argv)``'s exit status, argparse's exits
    included."""
    from mrdamper.cli import main
    try:
        return main(argv)
    except SystemExit as stop:
        return stop.code


@pytest.mark.parametrize("content, message", [
    ({"ms": 0, "mu": 60, "ks": 16000, "kt": 190000},
     "ms = 0 is outside the allowed range"),
    ({"ms": 300, "mu": -1, "ks": 16000, "kt": 190000}, "mu = -1"),
    ({"ms": 300, "mu": 60, "ks": 16000}, "missing key 'kt'"),
    ({"ms": 300, "mu": 60, "ks": 16000, "kt": 190000, "mass": 1},
     "unknown key 'mass'"),
    ({"ms": "heavy", "mu": 60, "ks": 16000, "kt": 190000}, "ms = 'heavy'"),
    ([300, 60], "must hold a JSON object"),
])
def test_a_bad_vehicle_file_is_refused(tmp_path, content, message, capsys):
    vehicle = tmp_path / "car.json"
    vehicle.write_text(json.dumps(content))
    target = tmp_path / "ride.json"
    code = _main(["ride", "--vehicle", str(vehicle), "--json", str(target)])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "argument --vehicle" in lines[0] \
        and message in lines[0], err
    assert not target.exists()


def test_a_ride_beyond_the_model_warns_and_says_so_in_the_json(tmp_path):
    """Road H at 20 m/s throws the car beyond the damper's stroke and off
    the road, which the model does not follow: warnings, not silence; the
    JSON's warnings agree with the CSV it wrote."""
    target, trace = tmp_path / "ride.json", tmp_path / "ride.csv"
    done = mrdamper("ride", "--road", "H", "--duration", "2", "--json",
                    str(target), "--csv", str(trace))
    assert done.returncode == 0, done.stderr
    data = json.loads(target.read_text())
    values = np.genfromtxt(trace, delimiter=",", names=True)
    static = (QUARTER_CAR["ms"] + QUARTER_CAR["mu"]) * 9.80665
    lifted = np.mean(values["tyre_load"] < -static)
    assert lifted > 0 and np.abs(values["x"]).max() > 1.0
    assert len(data["warnings"]) == 2
    assert f"{100 * lifted:.3g} %" in data["warnings"][1]
    assert "warning: the suspension travel reaches" in done.stderr
    calm = mrdamper("ride", "--road", "A", "--duration", "2", "--json",
                    str(target))
    assert json.loads(target.read_text())["warnings"] == []
    assert "warning" not in calm.stderr
