"""``mrdamper ride`` as a user runs it: the outputs of a short run against
an independent reading of them, and bad input refused before any work,
with nothing written."""

import csv
import json
import re

import numpy as np
import pytest
from scipy.integrate import simpson

from cli_runner import main_exit, mrdamper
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
    # the metrics' integrals carried as states bound the steps for the Wk
    # filter's fastest mode (|p h| <= 0.5, 628 /s): the bump's smooth tail
    # would take longer ones, and the JSON says the bound that ran
    from mrdamper.blocks.weighting import wk_weighting
    fastest = max(abs(p) for p in wk_weighting().poles())
    assert data["solver"]["max_step"] == pytest.approx(0.5 / fastest)
    assert requested["max_step"] == 0.01
    assert "the weighting filter's modes" in data["solver"]["text"]
    with open(out["csv"], newline="") as handle:
        rows = list(csv.reader(handle))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    assert header[0] == "t" and {"zr", "zs", "zu", "x", "xdot", "zs_ddot",
                                 "tyre_load", "Fc", "F", "i"} <= set(header)
    column = {name: values[:, k] for k, name in enumerate(header)}
    # the metrics, recomputed from the CSV (a bump from rest: over the
    # whole run): the RMS by Simpson's rule over its 1000 samples per
    # second, within 1e-6 (the sample mean, N + 1 samples for N
    # intervals, is 1e-4 low); the largest travel, located inside its
    # step, at least the largest sample and within 1e-4 of it
    t = column["t"]
    assert data["metrics"]["tyre_load_rms"] == pytest.approx(
        np.sqrt(simpson(column["tyre_load"] ** 2, x=t) / t[-1]), rel=1e-6)
    largest = np.abs(column["x"]).max()
    assert largest <= data["metrics"]["suspension_travel_max"] \
        <= largest * (1 + 1e-4)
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
    # a damper commanded in V (Spencer et al.'s driver voltage, 0-2.25 V)
    (["--params", "spencer1997", "--current", "3"],
     "--current: 3 V is outside the damper's command range, 0-2.25 V"),
    (["--params", "spencer1997", "--controller", "skyhook", "--i-max", "4"],
     "argument --i-max: 4 V is outside the damper's command range, "
     "0-2.25 V"),
    (["--params", "no-such-set"], "no-such-set: cannot be read"),
]


@pytest.mark.parametrize("args, message", BAD, ids=[" ".join(a) for a, _ in
                                                     BAD])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, args,
                                                            message, capsys):
    # in this process (the command line's own main, as a new process runs
    # it), to spare a process start per case
    target = tmp_path / "ride.json"
    code = main_exit(["ride", *args, "--json", str(target), "--csv",
                  str(tmp_path / "ride.csv")])
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], err
    assert list(tmp_path.iterdir()) == []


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
    code = main_exit(["ride", "--vehicle", str(vehicle), "--json", str(target)])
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
    # the time below, from the run's steps, and the share of the CSV's
    # samples below: within a sample interval per crossing
    reported = float(re.search(r"for ([0-9.e+-]+) % of the run",
                               data["warnings"][1]).group(1)) / 100
    crossings = np.count_nonzero(np.diff(values["tyre_load"] < -static))
    assert abs(reported - lifted) <= crossings * 1e-3 / 2.0 + 5e-4 * lifted
    assert "warning: the suspension travel reaches" in done.stderr
    calm = mrdamper("ride", "--road", "A", "--duration", "2", "--json",
                    str(target))
    assert json.loads(target.read_text())["warnings"] == []
    assert "warning" not in calm.stderr


def test_the_metrics_do_not_depend_on_the_output_rate(tmp_path):
    """Two seconds of road C (the window after the first second, as the Wk
    filter's settling time is cut to half the run) at 100 and at 2000
    samples per second, on each backend: the same metrics within 1e-9
    (they are integrated over the solver's steps, which do not depend on
    the output times: the same numbers); the two backends within 1e-6.
    The JSON names the backend and the solver that ran: on the compiled
    backend RK45 at rtol = atol = 1e-12, the requested LSODA beside it.
    Before, each RMS was the mean of the output samples: 0.3 to 0.6 %
    apart between these two rates."""
    found = {}
    for backend in ("python", "compiled"):
        for rate in ("100", "2000"):
            target = tmp_path / f"{backend}-{rate}.json"
            done = mrdamper("ride", "--road", "C", "--duration", "2",
                            "--samples-per-second", rate, "--backend",
                            backend, "--json", str(target))
            assert done.returncode == 0, done.stderr
            data = json.loads(target.read_text())
            found[backend, rate] = data["metrics"]
            assert data["samples_per_second"] == float(rate)
            assert data["backend"] == backend
            assert data["metrics_window_s"] == [1.0, 2.0]
            assert data["solver"]["requested"] == {
                "method": "LSODA", "rtol": 1e-10, "atol": 1e-10,
                "max_step": 0.01}
            assert f"({backend} backend)" in done.stdout
        expected = ({"method": "RK45", "rtol": 1e-12, "atol": 1e-12}
                    if backend == "compiled" else
                    {"method": "LSODA", "rtol": 1e-10, "atol": 1e-10})
        assert {k: data["solver"][k] for k in expected} == expected
        assert data["solver"]["text"].startswith(
            f"{expected['method']}, rtol = {expected['rtol']:g}")
        for name, value in found[backend, "100"].items():
            assert found[backend, "2000"][name] == pytest.approx(
                value, rel=1e-9), (backend, name)
    for name, value in found["python", "2000"].items():
        assert found["compiled", "2000"][name] == pytest.approx(
            value, rel=1e-6), name


def test_the_measured_damper_rides_on_its_driver_voltage(tmp_path):
    """``--params spencer1997``: the damper of the measured records, its
    command a driver voltage. The controller commands 0-2.25 V, the
    driver's range, and reaches both ends on the bump; the preload of its
    accumulator, k1 x0 from the paper's printed units, is carried by the
    car's static equilibrium, so before the bump (0.5 s) the car does not
    move."""
    from mrdamper.constants.spencer1997 import PRINTED
    csv_path, json_path = tmp_path / "ride.csv", tmp_path / "ride.json"
    done = mrdamper("ride", "--params", "spencer1997", "--road", "bump",
                    "--controller", "skyhook", "--csv", str(csv_path),
                    "--json", str(json_path))
    assert done.returncode == 0, done.stderr
    data = json.loads(json_path.read_text())
    assert data["damper"]["model"] == "mbw"
    assert data["damper"]["command_unit"] == "V"
    k1 = PRINTED["k1"][0] * 100.0            # N/cm -> N/m
    x0 = PRINTED["x0"][0] / 100.0            # cm -> m
    assert data["damper"]["preload_N"] == pytest.approx(-k1 * x0)
    assert (data["controller"]["i_min"], data["controller"]["i_max"]) == \
        (0.0, 2.25)
    rows = np.genfromtxt(csv_path, delimiter=",", names=True)
    assert rows["i"].min() == 0.0 and rows["i"].max() == 2.25
    before = rows["t"] < 0.5
    assert np.abs(rows["zs_ddot"][before]).max() < 1e-9
    assert np.abs(rows["x"][before]).max() < 1e-12
    # and it rides: the bump moves the body
    assert np.abs(rows["zs"]).max() > 0.01
