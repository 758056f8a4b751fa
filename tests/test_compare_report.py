"""The outputs of ``mrdamper compare`` (:func:`mrdamper.reports.comparison.
write_comparison`), checked as a reader uses them: compare.json against
the comparison worked out here with numpy, the figures as drawn, the HTML
page in headless Chromium, the PDF with poppler's tools, the recording
with Rerun's reader; and a failure half-way leaves no partial file.

The signals are analytic: a force that the run reproduces (sampled at
other times, so the alignment interpolates), a displacement 2 % of its
peak off between 3 and 5 s whose reference covers only 0 to 8 s, and a
signal the project does not know, with its unit given by the reference.
"""

import html
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from mrdamper.files.comparison import Signal, Tolerances, compare
from mrdamper.reports import comparison as report
from test_report import (LEAST_MARGIN_PT, PAGE, WORD,
                         _legends_clear_of_axes, probed, tool)
from test_traces import read_rrd

T_RUN = np.linspace(0.0, 10.0, 2001)
T_REF = np.linspace(0.0, 10.0, 1601)
T_REF_X = np.linspace(0.0, 8.0, 1201)
X_PEAK = 0.05


def force(t):
    return 100.0 * np.sin(np.pi * t / 2)


def displacement(t):
    return X_PEAK * np.sin(t)


def offset(t):
    """2 % of the displacement's peak, from 3 s to before 5 s."""
    return np.where((t >= 3.0) & (t < 5.0), 0.02 * X_PEAK, 0.0)


def oil(t):
    return 300.0 + 2.0 * t


#: A reference name as a command passes it, long enough to need wrapping.
REFERENCE = ("fixtures/octave/a_rather_long_reference_name_"
             "structure_with_time_saved_by_octave_v7.mat")
RUN = "scenario table_4_1/current_3A"


def run_signals():
    return {"F": Signal("F", T_RUN, force(T_RUN)),
            "x": Signal("x", T_RUN, displacement(T_RUN) + offset(T_RUN)),
            "T_oil": Signal("T_oil", T_RUN, oil(T_RUN))}


def references():
    return [Signal("force", T_REF, force(T_REF), "N"),
            Signal("x", T_REF_X, displacement(T_REF_X), "m"),
            Signal("T_oil", T_REF, oil(T_REF), "K")]


def make_comparison():
    return compare(run_signals(), references(), Tolerances(),
                   mapping={"F": "force"}, reference=REFERENCE, run=RUN)


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The outputs written once: (folder, comparison, returned paths)."""
    out = tmp_path_factory.mktemp("compare") / "compare-out"
    out.mkdir()
    comparison = make_comparison()
    paths = report.write_comparison(out, comparison)
    return out, comparison, paths


def by_numpy(ref_t, ref_v, t, v, rel_tol=1e-3):
    """SDI's comparison of one signal worked out here: the union of both
    times over the overlap, linear interpolation, the band max(abs_tol,
    rel_tol |ref|) with abs_tol 1e-3 of the reference's peak; times 4 ulps
    apart or closer are one; out if the overlap is under 90 % of the
    run."""
    start, stop = max(ref_t[0], t[0]), min(ref_t[-1], t[-1])
    grid = np.union1d(ref_t, t)
    grid = grid[np.concatenate(
        [[True], np.diff(grid) > 4 * np.spacing(grid[1:])])]
    grid = grid[(grid >= start) & (grid <= stop)]
    ref = np.interp(grid, ref_t, ref_v)
    ours = np.interp(grid, t, v)
    difference = ours - ref
    abs_tol = 1e-3 * np.max(np.abs(ref_v))
    out = np.abs(difference) > np.maximum(abs_tol, rel_tol * np.abs(ref))
    worst = np.argmax(np.abs(difference))
    short = (stop - start) < 0.9 * (t[-1] - t[0])
    return {"status": "out" if out.any() or short else "within",
            "max_abs_difference": abs(difference[worst]),
            "time_of_max": grid[worst],
            "first_violation_time": grid[out][0] if out.any() else None,
            "fraction_out": out.mean(),
            "rms_difference": np.sqrt(np.mean(difference ** 2)),
            "window": [grid[0], grid[-1]], "points": len(grid),
            "abs_tol": abs_tol}


# -- compare.json -----------------------------------------------------------

def test_json_is_the_comparison_worked_out_independently(written):
    out, _, _ = written
    text = (out / "compare.json").read_text(encoding="utf-8")
    assert text.endswith("}\n") and text.count("\n") > 10   # indented
    data = json.loads(text)
    assert data["status"] == "out"
    assert data["reference"] == REFERENCE and data["run"] == RUN
    assert data["tolerances"]["abs_tol"] is None
    assert data["tolerances"]["rel_tol"] == 1e-3
    assert data["tolerances"]["time_tol"] == 0
    ours, refs = run_signals(), {s.name: s for s in references()}
    pairs = {"F": "force", "x": "x", "T_oil": "T_oil"}
    assert [s["name"] for s in data["signals"]] == list(pairs)
    for entry in data["signals"]:
        name = entry["name"]
        assert entry["reference_name"] == pairs[name]
        ref = refs[pairs[name]]
        expected = by_numpy(ref.t, ref.values, ours[name].t,
                            ours[name].values)
        for key, value in expected.items():
            if isinstance(value, str) or value is None:
                assert entry[key] == value, (name, key)
            else:
                assert entry[key] == pytest.approx(value, rel=1e-9,
                                                   abs=1e-12), (name, key)
    x = data["signals"][1]
    # What the offset makes of it, analytically: 2 % of the peak, first out
    # at 3 s (within one run step before), compared over 0-8 s only.
    assert x["max_abs_difference"] == pytest.approx(0.02 * X_PEAK, rel=1e-3)
    assert 3.0 <= x["time_of_max"] < 5.0
    assert 2.995 <= x["first_violation_time"] <= 3.0
    assert x["window"] == [0.0, 8.0] and x["covers"] == pytest.approx(0.8)
    assert data["signals"][0]["status"] == data["signals"][2]["status"] \
        == "within"


def test_every_file_is_written_and_no_temporary_is_left(written):
    out, comparison, paths = written
    stems = ["F", "x", "T_oil"]
    expected = (["compare.json"]
                + [f"figures/{s}.{e}" for s in stems for e in ("svg", "png")]
                + ["compare.html", "compare.pdf", "compare.rrd"])
    assert [p.relative_to(out).as_posix() for p in paths] == expected
    found = sorted(p.relative_to(out).as_posix() for p in out.rglob("*")
                   if p.is_file())
    assert found == sorted(expected), "a temporary or stray file"
    assert sorted(p.name for p in out.parent.iterdir()) == ["compare-out"]
    for path in paths:
        assert path.stat().st_size > 500, path
    # Nothing of where it was written, and no time of writing.
    for name in ("compare.json", "compare.html"):
        text = (out / name).read_text(encoding="utf-8")
        assert str(out.parent) not in text, name
        assert not re.search(r"\b20\d\d-\d\d-\d\d\b", text), name


def test_the_outputs_do_not_change_when_written_again(written, tmp_path):
    out, comparison, _ = written
    again = report.write_comparison(tmp_path, comparison)
    for path in again:
        if path.suffix in (".json", ".html", ".svg"):
            assert path.read_bytes() == (out / path.relative_to(
                tmp_path)).read_bytes(), path.name


# -- the figures --------------------------------------------------------------

def test_figures_titles_units_marks_window_and_legends(written):
    _, comparison, _ = written
    expectations = {"F": ("within tolerance", "F (N)", False, False),
                    "x": ("out of tolerance", "x (m)", True, True),
                    "T_oil": ("within tolerance", "T_oil (K)", False, False)}
    for compared in comparison.signals:
        r = compared.result
        verdict, ylabel, marked, window = expectations[r.name]
        fig = report.overlay_figure(compared)
        title = fig.get_suptitle()
        assert f"{r.name}" in title and verdict in title
        assert f"largest |difference| {r.max_abs_difference:.4g}" in title
        assert f"at t = {r.time_of_max:.4g} s" in title
        top, bottom = fig.axes
        assert top.get_ylabel() == ylabel
        assert bottom.get_ylabel() == "Difference" + ylabel[len(r.name):]
        assert bottom.get_xlabel() == "Time (s)"
        gids = [line.get_gid() for ax in fig.axes for line in ax.lines]
        assert (report.OUT_GID in gids) == marked, r.name
        assert (report.WINDOW_GID in gids) == window, r.name
        largest = next(ln for ln in bottom.lines
                       if ln.get_gid() == report.LARGEST_GID)
        assert largest.get_xdata()[0] == r.time_of_max
        assert abs(largest.get_ydata()[0]) == pytest.approx(
            r.max_abs_difference)
        if marked:
            # the marks sit on points outside the band, at most MAX_MARKS
            line = next(ln for ln in top.lines
                        if ln.get_gid() == report.OUT_GID)
            times = line.get_xdata()
            assert 0 < len(times) <= report.MAX_MARKS
            assert times.min() >= r.first_violation_time
            assert times.max() < 5.0 + 0.005
            labels = top.get_legend_handles_labels()[1]
            assert any("out of tolerance: " in lab for lab in labels)
        if window:
            edges = sorted({ln.get_xdata()[0] for ln in top.lines
                            if ln.get_gid() == report.WINDOW_GID})
            assert edges == [0.0, 8.0]
        _legends_clear_of_axes(fig)
        report.plt.close(fig)


def test_svg_figures_carry_their_title_as_text(written):
    out, comparison, _ = written
    for compared in comparison.signals:
        svg = (out / "figures" / f"{compared.result.name}.svg").read_text(
            encoding="utf-8")
        texts = [html.unescape(t) for t in re.findall(r"<text[^>]*>([^<]*)<",
                                                      svg)]
        assert any(report.VERDICTS[compared.result.status] in t
                   for t in texts), compared.result.name
        assert "Time (s)" in texts


# -- the HTML page ------------------------------------------------------------

@pytest.fixture(scope="module")
def page(written, tmp_path_factory):
    out, _, _ = written
    return probed((out / "compare.html").read_text(encoding="utf-8"),
                  tmp_path_factory.mktemp("compare-page"))


def test_html_is_one_self_contained_file(written):
    out, _, _ = written
    text = (out / "compare.html").read_text(encoding="utf-8")
    for pattern in (r"<link\b", r"<img\b", r"<script\b", r"<iframe\b",
                    r"\bsrc\s*=", r"url\(\s*['\"]?(https?:|file:|//)",
                    r"@import"):
        assert not re.search(pattern, text, re.I), pattern
    assert text.count("<svg") == 3


def test_html_verdict_table(page, written):
    _, comparison, _ = written
    rows = page["tables"]["verdicts"]
    assert len(rows) == len(comparison.signals)
    for row, compared in zip(rows, comparison.signals):
        r = compared.result
        assert row[0].startswith(r.name) and row[1] == r.reference_name
        assert row[2] == report.VERDICTS[r.status]
        assert float(row[3]) == pytest.approx(r.max_abs_difference, rel=1e-3)
        assert float(row[4]) == pytest.approx(r.time_of_max, rel=1e-3)
        if r.first_violation_time is None:
            assert row[5] == "–"
        else:
            assert float(row[5]) == pytest.approx(r.first_violation_time,
                                                  rel=1e-3)
        assert float(row[6]) == pytest.approx(100 * r.fraction_out, rel=1e-2)
        assert float(row[7]) == pytest.approx(r.rms_difference, rel=1e-3)
        assert row[8].startswith(f"{r.window[0]:g} to {r.window[1]:g}")
        assert int(row[9]) == r.points
        assert float(row[10]) == pytest.approx(r.abs_tol, rel=1e-3)
    assert "80 % of the run" in rows[1][8]
    text = page["text"]
    assert "Out of tolerance: 1 of 3 matched signals (x)" in text
    assert REFERENCE in text and RUN in text
    assert "Simulink Data Inspector" in text
    assert "max(abs_tol, rel_tol |ref(t)|)" in text
    assert "0.001 times the reference's peak |value|" in text


def test_html_shows_every_figure_with_text(page, written):
    _, comparison, _ = written
    figures = {f["id"]: f for f in page["figures"]}
    assert len(figures) == len(comparison.signals)
    for compared in comparison.signals:
        figure = figures[f"fig-{compared.result.name}"]
        assert figure["svg"] and figure["width"] > 300 and \
            figure["height"] > 200
        texts = [" ".join(t.split()) for t in figure["texts"]]
        assert "Time (s)" in texts
        assert any(report.VERDICTS[compared.result.status] in t
                   for t in texts)
        assert "figures/" + compared.result.name + ".svg" in \
            figure["caption"]


# -- the PDF ------------------------------------------------------------------

def test_pdf_text_has_each_verdict(written):
    out, comparison, _ = written
    done = subprocess.run([tool("pdftotext"), str(out / "compare.pdf"), "-"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    text = " ".join(done.stdout.split())
    for compared in comparison.signals:
        r = compared.result
        # the figure's title, text in the PDF
        assert f"{r.name}" in text and \
            f"{report.VERDICTS[r.status]} largest |difference| " \
            f"{r.max_abs_difference:.4g}" in text, r.name
    assert text.count("out of tolerance") >= 2      # table, figure, summary
    assert text.count("within tolerance") >= 4
    assert "Verdict per signal" in text and "Tolerances and rules" in text


def test_pdf_every_word_lies_inside_the_page(written):
    out, _, _ = written
    done = subprocess.run([tool("pdftotext"), "-bbox-layout",
                           str(out / "compare.pdf"), "-"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    pages = PAGE.findall(done.stdout)
    assert len(pages) >= 2
    outside = []
    for number, (width, height, body) in enumerate(pages, start=1):
        width, height = float(width), float(height)
        for x0, y0, x1, y1, word in WORD.findall(body):
            x0, y0, x1, y1 = map(float, (x0, y0, x1, y1))
            if (x0 < LEAST_MARGIN_PT or x1 > width - LEAST_MARGIN_PT
                    or y0 < 0 or y1 > height):
                outside.append((number, html.unescape(word), round(x0),
                                round(x1)))
    assert not outside, f"words over the margins: {outside[:20]}"


# -- the recording ------------------------------------------------------------

def test_rrd_holds_both_runs_and_the_band(written):
    out, comparison, _ = written
    series, _ = read_rrd(out / "compare.rrd")
    for compared in comparison.signals:
        name = compared.result.name
        for where, t, values in (
                (f"/reference/{name}", compared.reference.t,
                 compared.reference.values),
                (f"/reproduction/{name}", compared.ours.t,
                 compared.ours.values),
                (f"/band/{name}/lower", compared.aligned.t,
                 compared.aligned.lower),
                (f"/band/{name}/upper", compared.aligned.t,
                 compared.aligned.upper)):
            entry = series[where]
            np.testing.assert_allclose(entry["time"], t, rtol=0, atol=1e-9)
            np.testing.assert_array_equal(entry["scalars"], values)
    # The reference as read, not resampled: x's stops at 8 s.
    assert series["/reference/x"]["time"][-1] == pytest.approx(8.0)
    np.testing.assert_allclose(series["/reference/F"]["scalars"],
                               force(T_REF), rtol=0, atol=1e-12)


def test_rrd_has_a_blueprint_and_verifies(written):
    from rerun.chunk import RrdReader
    path = written[0] / "compare.rrd"
    reader = RrdReader(path)
    assert len(reader.recordings()) == 1 and len(reader.blueprints()) == 1
    rerun = shutil.which("rerun")
    assert rerun, "the rerun CLI comes with rerun-sdk"
    done = subprocess.run([rerun, "rrd", "verify", str(path)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


def test_blueprint_has_one_overlay_view_per_signal():
    comparison = make_comparison()
    grid = report.comparison_blueprint(comparison).root_container.contents[0]
    views = grid.contents
    assert len(views) == len(comparison.signals)
    for view, compared in zip(views, comparison.signals):
        name = compared.result.name
        assert view.name.startswith(name)
        assert report.VERDICTS[compared.result.status] in view.name
        assert list(view.contents) == [f"/reference/{name}",
                                       f"/reproduction/{name}",
                                       f"/band/{name}/lower",
                                       f"/band/{name}/upper"]


# -- a failure half-way -------------------------------------------------------

def test_a_failure_while_typesetting_leaves_no_partial_pdf(tmp_path,
                                                           monkeypatch):
    """WeasyPrint writes part of the PDF and fails: the previous
    compare.pdf stays as it was, no temporary is left, the error
    propagates."""
    import weasyprint

    def broken(self, target=None, *args, **kwargs):
        Path(target).write_bytes(b"%PDF-1.7 half a document")
        raise RuntimeError("typesetting failed")

    (tmp_path / "compare.pdf").write_bytes(b"previous")
    monkeypatch.setattr(weasyprint.HTML, "write_pdf", broken)
    with pytest.raises(RuntimeError, match="typesetting failed"):
        report.write_comparison(tmp_path, make_comparison())
    assert (tmp_path / "compare.pdf").read_bytes() == b"previous"
    assert not (tmp_path / "compare.rrd").exists()
    left = [p.name for p in tmp_path.rglob("*") if p.name.startswith(".")]
    assert left == []


def test_a_failure_while_logging_leaves_no_partial_rrd(tmp_path,
                                                       monkeypatch):
    import rerun as rr
    original = rr.RecordingStream.send_columns
    calls = []

    def broken(self, *args, **kwargs):
        calls.append(1)
        if len(calls) > 2:
            raise RuntimeError("logging failed")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(rr.RecordingStream, "send_columns", broken)
    with pytest.raises(RuntimeError, match="logging failed"):
        report.write_comparison(tmp_path, make_comparison())
    assert not (tmp_path / "compare.rrd").exists()
    assert (tmp_path / "compare.pdf").exists()
    assert [p.name for p in tmp_path.rglob("*")
            if p.name.startswith(".")] == []


# -- long runs and any names ---------------------------------------------------

def test_a_long_run_is_drawn_small_with_every_extreme(tmp_path):
    """200 001 samples with one spike: the figure draws at most a few
    points per slice, the spike among them, and its SVG stays small."""
    t = np.linspace(0.0, 20.0, 200_001)
    values = 100.0 * np.sin(t)
    spiked = values.copy()
    spiked[123_457] += 5.0
    comparison = compare({"F": Signal("F", t, spiked)},
                         [Signal("F", t, values)], reference="long.mat",
                         run="long")
    (compared,) = comparison.signals
    fig = report.overlay_figure(compared)
    top, bottom = fig.axes
    difference = next(ln for ln in bottom.lines
                      if ln.get_label() == "reproduction - reference")
    assert len(difference.get_xdata()) <= 6 * report.SLICES
    assert max(difference.get_ydata()) == pytest.approx(5.0)
    ours = next(ln for ln in top.lines if ln.get_label().startswith(
        "reproduction"))
    assert max(ours.get_ydata()) == pytest.approx(np.max(spiked))
    assert min(ours.get_ydata()) == pytest.approx(np.min(spiked))
    svg, _ = report.save_figure(fig, tmp_path, "F")
    assert svg.stat().st_size < 400_000
    assert compared.result.max_abs_difference == pytest.approx(5.0)


def test_any_signal_name_makes_files_paths_and_titles(tmp_path):
    """Names as Simulink labels them: a slash, a dollar sign, angle
    brackets; the file names are made safe and distinct, the recording's
    paths escaped, the titles and the page show the names as given."""
    t = np.linspace(0.0, 1.0, 101)
    ours = {"a/b": Signal("a/b", t, t), "a_b": Signal("a_b", t, 2 * t)}
    refs = [Signal("cost $x$ <1>", t, t), Signal("a_b", t, 2 * t)]
    comparison = compare(ours, refs, mapping={"a/b": "cost $x$ <1>"},
                         reference="names.csv", run="names")
    paths = report.write_comparison(tmp_path, comparison)
    names = [p.name for p in paths if p.parent.name == "figures"]
    assert names == ["a_b.svg", "a_b.png", "a_b_2.svg", "a_b_2.png"]
    page = (tmp_path / "compare.html").read_text(encoding="utf-8")
    assert "cost $x$ &lt;1&gt;" in page
    svg = (tmp_path / "figures" / "a_b.svg").read_text(encoding="utf-8")
    assert "cost $x$ &lt;1&gt;" in svg          # not typeset as mathtext
    series, _ = read_rrd(tmp_path / "compare.rrd")
    assert {"/reference/a\\/b", "/reproduction/a\\/b",
            "/reference/a_b"} <= set(series)
