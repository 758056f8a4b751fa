"""The report's section "The damper in a quarter car", from the session's
``mrdamper reproduce`` (``conftest.reproduced``, a short study: road C
for ``conftest.RIDE_DURATION_S`` s): results.json's entry, the tables of
the page against it, a metric recomputed from the traces, the linear
car's transmissibility against its closed form, and the Rerun tab.

The closed form and the recomputed metrics are computed here, from the
vehicle's numbers and the logged traces, not by the project's code."""

import re
import subprocess
import sys
from html.parser import HTMLParser

import numpy as np
import pytest
from scipy.integrate import trapezoid
from rerun.chunk import RrdReader

from conftest import RIDE_DURATION_S
from mrdamper.studies.ridestudy import (MEASURED, ROADS, VARIANTS, run_name,
                                        sweep_duration)
from mrdamper.constants.vehicle import (DURATIONS_S, PASSIVE_DAMPING_N_S_PER_M,
                                        QUARTER_CAR)

METRICS = ("body_acceleration_rms", "body_acceleration_wk_rms",
           "suspension_travel_rms", "suspension_travel_max", "tyre_load_rms")


@pytest.fixture(scope="module")
def study(reproduced):
    out, results, done = reproduced
    return out, results["quarter_car"], results, done.stderr


def runs_on(entry, road):
    return {r["variant"]: r for r in entry["runs"] if r["road"] == road}


# -- results.json -----------------------------------------------------------

def test_every_variant_on_every_road_with_finite_metrics(study):
    out, entry, results, _ = study
    for road in ROADS:
        runs = runs_on(entry, road)
        assert list(runs) == list(VARIANTS), road
        for variant, run in runs.items():
            assert run["name"] == run_name(road, variant)
            assert set(run["metrics"]) == set(METRICS)
            values = list(run["metrics"].values()) + [run["force_peak_N"]]
            assert all(np.isfinite(v) and v > 0 for v in values), run
            current = run["command_mean"]
            if run["damper"] == "linear":
                assert current is None
            elif VARIANTS[variant][1] == MEASURED:
                # the measured damper: a driver voltage
                assert run["command_unit"] == "V"
                assert 0.0 <= current <= 2.25
            else:
                assert run["command_unit"] == "A"
                assert 0.0 <= current <= 5.0
    assert entry["roads"]["C"]["duration_s"] == float(RIDE_DURATION_S)
    assert entry["roads"]["bump"]["duration_s"] == DURATIONS_S["bump"]
    assert entry["roads"]["sweep"]["duration_s"] == sweep_duration(
        float(RIDE_DURATION_S))
    # the passive runs hold their current; the controllers move theirs
    on_c = runs_on(entry, "C")
    assert on_c["passive 0 A"]["command_mean"] == 0.0
    assert on_c["passive 5 A"]["command_mean"] == pytest.approx(5.0,
                                                                  abs=0.01)
    assert 0.0 < on_c["skyhook on-off"]["command_mean"] < 5.0
    # the damper's force range, from Table 3.1 here: alpha(I) z_max + c0 v
    from mrdamper.constants.thesis import BOUC_WEN as p
    z_max = (p["A"] / (p["beta"] + p["gamma"])) ** (1 / p["n"])
    for speed, forces in entry["damper"]["saturated_force_N"].items():
        v = float(speed.split()[0])
        for current, force in forces.items():
            i = float(current.split()[0])
            assert force == pytest.approx(
                (p["alpha_a"] + p["alpha_b"] * i) * z_max
                + (p["c0a"] + p["c0b"] * i) * v)


def test_the_study_is_in_the_traces_and_not_in_the_matlab_folder(study):
    out, entry, results, _ = study
    from scipy.io import whosmat
    names = [name for name, _, _ in whosmat(out / "matlab" / "runs.mat")]
    files = [p.name for p in (out / "matlab").iterdir()]
    assert names and not any("quarter" in n for n in names + files)
    assert all(figure in results["figures"] for figure in (
        "quarter_car.bump", "quarter_car.road_C",
        "quarter_car.transmissibility"))
    for key, figure in results["figures"].items():
        if key.startswith("quarter_car."):
            assert figure["built_by"].startswith("mrdamper.reports.figures.")
            assert all((out / f).stat().st_size > 5000
                       for f in figure["files"])


def test_progress_lines_of_the_study(study):
    *_, stderr = study
    total = len(ROADS) * len(VARIANTS)
    lines = stderr.splitlines()
    done = [line for line in lines
            if re.match(rf"quarter car: \[[#.]+\] \d+/{total} runs", line)]
    assert len(done) == total
    assert done[-1].startswith(f"quarter car: [{'#' * 30}] {total}/{total} "
                               f"runs (100 %)")
    assert any(line.startswith(f"quarter car: {total} runs (C "
                               f"{float(RIDE_DURATION_S):g} s")
               for line in lines)


# -- the page ---------------------------------------------------------------

class Tables(HTMLParser):
    """Every ``<table id=...>`` of a page: id -> rows of (text, classes)
    of the body's cells."""

    def __init__(self):
        super().__init__()
        self.tables, self.table, self.row, self.cell = {}, None, None, None
        self.body = False

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "table" and "id" in attrs:
            self.table = self.tables.setdefault(attrs["id"], [])
        elif tag == "tbody":
            self.body = True
        elif tag == "tr" and self.table is not None and self.body:
            self.row = []
            self.table.append(self.row)
        elif tag in ("td", "th") and self.row is not None:
            self.cell = ["", (attrs.get("class") or "").split()]

    def handle_data(self, data):
        if self.cell is not None:
            self.cell[0] += data

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self.cell is not None:
            self.row.append((" ".join(self.cell[0].split()), self.cell[1]))
            self.cell = None
        elif tag == "tbody":
            self.body = False
        elif tag == "table":
            self.table, self.row = None, None


@pytest.fixture(scope="module")
def page(study):
    out, *_ = study
    parser = Tables()
    text = (out / "report.html").read_text(encoding="utf-8")
    parser.feed(text)
    return parser.tables, text


#: The tables' columns: key, scale from SI, decimals shown, marked best.
COLUMNS = [("body_acceleration_rms", 1.0, 3, True),
           ("body_acceleration_wk_rms", 1.0, 3, True),
           ("suspension_travel_rms", 1e3, 2, True),
           ("suspension_travel_max", 1e3, 2, True),
           ("tyre_load_rms", 1.0, 1, True),
           ("force_peak_N", 1.0, 1, False),
           ("command_mean", 1.0, 2, False)]


def test_metric_tables_show_results_json(study, page):
    _, entry, _, _ = study
    tables, _ = page
    for road in ("C", "bump"):
        rows = tables[f"quarter-car-{road}"]
        runs = runs_on(entry, road)
        assert [r[0][0] for r in rows] == list(VARIANTS)
        for row in rows:
            run = runs[row[0][0]]
            for (key, scale, digits, _), (text, _) in zip(COLUMNS, row[1:]):
                value = run["metrics"].get(key, run.get(key))
                expected = "–" if value is None else \
                    f"{scale * value:.{digits}f}"
                assert text == expected, (road, run["variant"], key)
        # the lowest value of each metric is marked, and only it
        for k, (key, scale, digits, lowest) in enumerate(COLUMNS, start=1):
            marked = [row[0][0] for row in rows if "best" in row[k][1]]
            if not lowest:
                assert not marked
                continue
            shown = {v: round(scale * r["metrics"][key], digits)
                     for v, r in runs.items()}
            assert marked == [v for v in VARIANTS
                              if shown[v] == min(shown.values())], key


def test_page_states_the_damper_and_its_force_range(study, page):
    _, entry, _, _ = study
    tables, text = page
    text = " ".join(re.sub(r"<[^>]+>", " ", text).split())
    half = entry["damper"]["saturated_force_N"]["0.5 m/s"]
    assert "small damper for a car" in text
    assert (f"At 0.5 m/s it gives {half['0 A']:.0f} N at 0 A and "
            f"{half['5 A']:.0f} N at 5 A") in text
    linear = PASSIVE_DAMPING_N_S_PER_M * 0.5
    assert f"the linear car damper gives {linear:.0f} N" in text
    assert "Table 3.1's Bouc-Wen column" in text
    rows = {r[0][0]: r for r in tables["quarter-car-controllers"]}
    assert list(rows) == list(VARIANTS)
    assert "c_sky = 2000 N s/m" in rows["skyhook"][2][0]
    assert "through 0" in rows["clipped-optimal"][3][0]
    assert rows[f"linear {PASSIVE_DAMPING_N_S_PER_M:g} N s/m"][3][0] == "none"


def test_pdf_holds_the_section_and_its_tables(study):
    out, entry, _, _ = study
    done = subprocess.run(["pdftotext", "-layout", str(out / "report.pdf"),
                           "-"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    text = " ".join(done.stdout.split())
    assert "The damper in a quarter car" in text
    for run in entry["runs"]:
        if run["road"] in ("C", "bump"):
            wk = run["metrics"]["body_acceleration_wk_rms"]
            assert f"{wk:.3f}" in text, run["name"]


# -- against independent computations ---------------------------------------

def test_metrics_agree_with_the_logged_traces(study):
    """Each bump and road C run as traces.rrd holds it (thinned to about
    200 samples per second): the body's acceleration as the second
    difference of its logged displacement zs, the dynamic tyre load as
    kt (zr - zu) and the travel as zs - zu from the logged wheel and road,
    against results.json's metrics, which the full-rate output gave."""
    from test_traces import read_rrd
    out, entry, _, _ = study
    series, _ = read_rrd(out / "traces.rrd")
    kt = entry["vehicle"]["kt"]
    for run in entry["runs"]:
        if run["road"] == "sweep":
            continue
        logged = {s: series[f"/{run['name']}/{s}"] for s in ("zs", "zu",
                                                              "zr")}
        t = logged["zs"]["time"]
        zs, zu, zr = (logged[s]["scalars"] for s in ("zs", "zu", "zr"))
        h = np.diff(t)
        assert np.allclose(h, h[0], rtol=1e-6)
        h = h[0]
        acceleration = np.empty_like(zs)
        acceleration[1:-1] = (zs[2:] - 2 * zs[1:-1] + zs[:-2]) / h ** 2
        acceleration[[0, -1]] = acceleration[[1, -2]]
        keep = t >= t[0] + entry["metrics_discard_s"][run["road"]]

        def rms(x):
            # the trapezoid rule over the window, as the metrics integrate
            # over it (a plain mean of ~400 thinned samples is off by up
            # to 0.6 % for the stiff measured damper's travel)
            inside = t[keep]
            return float(np.sqrt(trapezoid(x[keep] ** 2, inside)
                                 / (inside[-1] - inside[0])))
        metrics = run["metrics"]
        assert rms(acceleration) == pytest.approx(
            metrics["body_acceleration_rms"], rel=0.03), run["name"]
        assert rms(kt * (zr - zu)) == pytest.approx(
            metrics["tyre_load_rms"], rel=0.005), run["name"]
        assert rms(zs - zu) == pytest.approx(
            metrics["suspension_travel_rms"], rel=0.005), run["name"]
        largest = float(np.max(np.abs(zs - zu)[keep]))
        assert 0.98 * metrics["suspension_travel_max"] <= largest \
            <= metrics["suspension_travel_max"] * (1 + 1e-9), run["name"]


def closed_form(f, c):
    """|Zs/Zr| of the linear quarter car with a viscous damper c, by
    complex arithmetic on the two equations of motion (zs, zu) under a
    road displacement zr = 1 at s = 2 pi i f."""
    q = QUARTER_CAR
    s = 2j * np.pi * np.asarray(f)
    # [ms s^2 + c s + ks, -(c s + ks)] [zs]   [0    ]
    # [-(c s + ks), mu s^2 + c s + ks + kt] [zu] = [kt zr]
    a11 = q["ms"] * s ** 2 + c * s + q["ks"]
    a12 = -(c * s + q["ks"])
    a22 = q["mu"] * s ** 2 + c * s + q["ks"] + q["kt"]
    zs = (-a12 * q["kt"]) / (a11 * a22 - a12 * a12)
    return np.abs(zs)


def test_linear_transmissibility_is_the_closed_form(study):
    """The linear damper's H1 from the sweep within 5 % of the closed form
    from 1 to 15 Hz (the body mode, about 1.1 Hz, and the wheel hop,
    about 9.3 Hz, included); the MR damper at 5 A is not linear and its
    curve is not the linear car's."""
    _, entry, _, _ = study
    runs = runs_on(entry, "sweep")
    c = entry["linear_damping_N_s_per_m"]
    linear = runs[f"linear {c:g} N s/m"]["transmissibility"]
    f = np.asarray(linear["f_Hz"])
    band = (f >= 1.0) & (f <= 15.0)
    assert band.sum() > 50
    expected = closed_form(f[band], c)
    np.testing.assert_allclose(np.asarray(linear["magnitude"])[band],
                               expected, rtol=0.05)
    stiff = np.asarray(runs["passive 5 A"]["transmissibility"]["magnitude"])
    assert np.max(np.abs(stiff[band] / expected - 1)) > 0.2
    # and the figure's dashed line is the same closed form
    from mrdamper.reports.figures import linear_transmissibility
    np.testing.assert_allclose(
        linear_transmissibility(f, entry["vehicle"], c), closed_form(f, c),
        rtol=1e-9)


# -- the Rerun tab ----------------------------------------------------------

def blueprint_parts(path):
    """The blueprint of a .rrd file: containers (entity -> (name,
    contents)) and views (entity -> (name, content queries))."""
    reader = RrdReader(path)
    containers, views, queries = {}, {}, {}
    for chunk in reader.stream(store=reader.blueprints()[0]):
        batch = chunk.to_record_batch()
        columns = {n: batch.column(n).to_pylist()[-1]
                   for n in batch.schema.names if ":" in n}
        path = chunk.entity_path.lstrip("/")
        if "ContainerBlueprint:contents" in columns:
            name = (columns.get("ContainerBlueprint:display_name") or [""])[0]
            containers[path] = (name, columns["ContainerBlueprint:contents"])
        if "ViewBlueprint:display_name" in columns:
            views[path] = columns["ViewBlueprint:display_name"][0]
        if "ViewContents:query" in columns:
            queries[path.rsplit("/", 1)[0]] = columns["ViewContents:query"]
    return containers, {k: (name, queries.get(k, []))
                        for k, name in views.items()}


def test_blueprint_has_the_quarter_car_tab(study):
    out, entry, _, _ = study
    containers, views = blueprint_parts(out / "traces.rrd")
    tab = [contents for name, contents in containers.values()
           if name == "quarter car"]
    assert len(tab) == 1
    shown = {views[v][0]: views[v][1] for v in tab[0]}
    for road, prefix in (("bump", "bump: "), ("C", "road C: ")):
        for title, signal in (("body acceleration (m/s^2)", "zs_ddot"),
                              ("suspension travel (m)", "x"),
                              ("dynamic tyre load (N)", "tyre_load")):
            query = shown[prefix + title]
            for variant in VARIANTS:
                assert f"/{run_name(road, variant)}/{signal}" in query, \
                    (road, title, variant)
        assert prefix + "damper force against stroke rate" in shown
    # the thesis's tabs are still there
    names = [name for name, _ in containers.values()]
    assert "Figs 4.1-4.3: BW and MBW at 0 A" in names


# -- the option -------------------------------------------------------------

@pytest.mark.parametrize("value", ["0", "-4", "nan", "x", "1e6"])
def test_bad_ride_duration_exits_2_naming_the_option(value, tmp_path):
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "mrdamper.cli", "reproduce",
                           "--out", str(out), "--ride-duration", value],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "--ride-duration" in lines[0], lines
    assert not out.exists() and list(tmp_path.iterdir()) == []
