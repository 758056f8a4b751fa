"""A user's own python-control system, run by python-control itself, sent
to Rerun and drawn by ``mrdamper.traces`` and ``mrdamper.plot``: every
output, input and state under the user's names, in the user's units,
nothing dropped, each in a view; the logged values read back equal the
response's."""

import subprocess
import sys

import control as ct
import numpy as np
import pytest
from rerun.chunk import RrdReader

import mrdamper


@pytest.fixture(scope="module")
def building():
    """A two-storey shear building (ct.ss, D nonzero: the floors' absolute
    accelerations) under a ground acceleration, and a damper-like
    ct.nlsys of the first drift, in series: a user's diagram that names
    its signals as a structural engineer would."""
    m, k, c = 1.0e3, 2.0e5, 1.0e3
    M = np.diag([m, m])
    K = np.array([[2 * k, -k], [-k, k]])
    C = np.array([[2 * c, -c], [-c, c]])
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -Minv @ C]])
    B = np.vstack([np.zeros((2, 1)), -np.ones((2, 1))])
    Cm = np.vstack([np.hstack([np.eye(2), np.zeros((2, 2))]),
                    np.hstack([-Minv @ K, -Minv @ C])])
    D = np.vstack([np.zeros((2, 1)), np.zeros((2, 1))])
    frame = ct.ss(A, B, Cm, D, inputs=["ag"],
                  outputs=["drift1", "x2", "acc1", "acc2"],
                  states=["q1", "q2", "v1", "v2"], name="building")
    gauge = ct.nlsys(lambda t, x, u, p: [-10.0 * x[0] + u[0]],
                     lambda t, x, u, p: [x[0], 3.0 * u[0]],
                     inputs=["drift1"], outputs=["strain", "volts"],
                     states=["s"], name="gauge")
    system = ct.interconnect([frame, gauge], inputs=["ag"],
                             outputs=["drift1", "x2", "acc1", "strain",
                                      "volts"])
    t = np.linspace(0.0, 2.0, 401)
    ag = 2.0 * np.sin(7.0 * t) * np.exp(-t)
    return ct.input_output_response(system, t, ag)


UNITS = {"drift1": "m", "x2": "m", "acc1": "m/s^2", "ag": "m/s^2",
         "volts": "V"}


def read(path):
    """Entity path -> (times, values) of the scalar series; the views'
    content queries of the blueprint."""
    series, queries = {}, []
    reader = RrdReader(path)
    for chunk in reader.stream():
        batch = chunk.to_record_batch()
        if not chunk.is_static and "Scalars:scalars" in batch.schema.names:
            t = batch.column("time").cast("int64").to_numpy() * 1e-9
            v = np.array([x[0] for x in
                          batch.column("Scalars:scalars").to_pylist()])
            old = series.get(chunk.entity_path, (np.empty(0), np.empty(0)))
            series[chunk.entity_path] = (np.concatenate([old[0], t]),
                                         np.concatenate([old[1], v]))
    for chunk in reader.stream(store=reader.blueprints()[0]):
        batch = chunk.to_record_batch()
        if "ViewContents:query" in batch.schema.names:
            queries += batch.column("ViewContents:query").to_pylist()[-1]
    return series, queries


def test_every_signal_of_a_users_response_is_logged_and_viewed(building,
                                                               tmp_path):
    path = tmp_path / "mine.rrd"
    mrdamper.traces(building, path, name="frame", units=UNITS)
    series, queries = read(path)
    names = (list(building.output_labels) + list(building.input_labels)
             + list(building.state_labels))
    assert len(names) > 8
    for name in names:
        entity = f"/frame/{name}"
        assert entity in series, (name, sorted(series))
        t, v = series[entity]
        order = np.argsort(t, kind="stable")
        np.testing.assert_allclose(t[order], building.time, atol=1e-9)
        expected = (building.outputs[name] if name in building.output_labels
                    else building.inputs[name] if name in
                    building.input_labels else building.states[name])
        np.testing.assert_allclose(v[order], np.ravel(expected), rtol=1e-12,
                                   atol=0)
        # every signal in some view of the blueprint
        assert any(entity in q or q.strip("+ ") == entity for q in queries), (
            name, queries)


def test_a_unit_for_no_signal_is_refused(building, tmp_path):
    with pytest.raises(ValueError, match="units: no signal 'drfit1'"):
        mrdamper.traces(building, tmp_path / "x.rrd", units={"drfit1": "m"})
    assert not (tmp_path / "x.rrd").exists()
    with pytest.raises(ValueError, match="give a path"):
        mrdamper.traces(building)


def test_plot_draws_every_signal_an_axes_per_unit(building, tmp_path):
    import matplotlib.pyplot as plt
    fig = mrdamper.plot(building, units=UNITS, path=tmp_path / "mine.svg")
    try:
        drawn = {line.get_label(): line for ax in fig.axes
                 for line in ax.get_lines()}
        names = (list(building.output_labels) + list(building.input_labels)
                 + list(building.state_labels))
        assert sorted(drawn) == sorted(names)
        for ax in fig.axes:
            units = {UNITS.get(l.get_label(), "-") for l in ax.get_lines()}
            assert len(units) == 1 and len(ax.get_lines()) <= 6, units
        np.testing.assert_array_equal(drawn["volts"].get_ydata(),
                                      building.outputs["volts"])
    finally:
        plt.close(fig)
    assert (tmp_path / "mine.svg").read_text().startswith("<?xml")
    with pytest.raises(ValueError, match="must end in .svg, .png or .pdf"):
        mrdamper.plot(building, path=tmp_path / "mine.jpeg")
    with pytest.raises(ValueError, match="signals: no signal 'nope'"):
        mrdamper.plot(building, ["nope"])


def test_import_mrdamper_loads_the_api_only_when_used():
    code = ("import sys, mrdamper; "
            "print(sorted(m for m in ('mrdamper.reports', 'rerun', 'matplotlib', "
            "'mrdamper.api') if m in sys.modules)); "
            "mrdamper.plot; print('mrdamper.api' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[:2] == ["[]", "True"], done.stdout
    with pytest.raises(AttributeError, match="no attribute 'simulat'"):
        mrdamper.simulat
