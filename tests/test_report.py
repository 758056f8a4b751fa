"""The built outputs of ``mrdamper reproduce``, checked as a reader uses
them: the HTML page in headless Chromium, the PDF with poppler's tools,
the traces with Rerun's reader and verifier.

The numbers the page must show are computed here independently (Table
4.1's saturated-branch formula from Table 3.1, force-tracking peaks from
fresh runs), never read back from ``results.json``.
"""

import html
import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from mrdamper import cli

from mrdamper.studies import scenarios
from mrdamper.files.staging import staged_directory
from mrdamper.pipelines.reproduce import OUTPUTS
from mrdamper.engine.simulation import SimulationError
from mrdamper.constants.thesis import (APPENDIX_TRIALS, BOUC_WEN,
                                       CHAPTER_3_CAPTIONS, MODIFIED_BOUC_WEN,
                                       TABLE_4_1_PEAK_N, TRACKING)

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu",
                  "--disable-quic", "--no-first-run",
                  "--disable-background-networking",
                  "--disable-component-update", "--disable-sync"]


def tool(name):
    """Path of a command-line tool that ``.ci/setup`` installs."""
    path = shutil.which(name)
    assert path, f"{name} is missing: run `bash .ci/setup` (Debian packages)"
    return path


@pytest.fixture(scope="module")
def built(reproduced):
    """``mrdamper reproduce`` run once, as a user runs it (the session's
    run, ``conftest.reproduced``)."""
    out, results, done = reproduced
    return {"out": out, "results": results, "stderr": done.stderr}


def chromium(*args, timeout=180):
    with tempfile.TemporaryDirectory() as profile:
        return subprocess.run(
            [tool("chromium"), *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
             *args], capture_output=True, text=True, timeout=timeout)


PROBE = """<script>
(function () {
  var figures = Array.prototype.map.call(
    document.querySelectorAll("figure"), function (f) {
      var svg = f.querySelector("svg");
      var box = svg ? svg.getBoundingClientRect() : {width: 0, height: 0};
      var texts = svg ? Array.prototype.map.call(svg.querySelectorAll("text"),
        function (t) { return t.textContent; }) : [];
      return {id: f.id, svg: !!svg, width: box.width, height: box.height,
              texts: texts, caption: (f.querySelector("figcaption") || {}).textContent};
    });
  var images = Array.prototype.map.call(document.images, function (i) {
    return {src: i.src, loaded: i.complete && i.naturalWidth > 0}; });
  var tables = {};
  Array.prototype.forEach.call(document.querySelectorAll("table[id]"), function (t) {
    tables[t.id] = Array.prototype.map.call(t.querySelectorAll("tbody tr"), function (r) {
      return Array.prototype.map.call(r.cells, function (c) { return c.textContent.trim(); });
    });
  });
  var pre = document.createElement("pre");
  pre.id = "probe";
  pre.textContent = JSON.stringify({figures: figures, images: images,
    tables: tables, text: document.body.innerText});
  document.body.appendChild(pre);
})();
</script>"""


def probed(source, work):
    """What headless Chromium made of the HTML ``source``: the probe
    script's findings (figures, tables, text), from a copy in ``work``."""
    probe = work / "probe.html"
    probe.write_text(source.replace("</body>", PROBE + "</body>"),
                     encoding="utf-8")
    done = chromium("--dump-dom", probe.as_uri())
    assert done.returncode == 0, done.stderr[-2000:]
    match = re.search(r'<pre id="probe">(.*?)</pre>', done.stdout, re.S)
    assert match, "the probe script did not run"
    return json.loads(html.unescape(match.group(1)))


@pytest.fixture(scope="module")
def page(built, tmp_path_factory):
    """What Chromium made of report.html: its figures, tables and text
    (through a probe script added to a copy), and a screenshot."""
    work = tmp_path_factory.mktemp("page")
    state = probed((built["out"] / "report.html").read_text(encoding="utf-8"),
                   work)
    shot = work / "screenshot.png"
    done = chromium(f"--screenshot={shot}", "--window-size=1280,2400",
                    (built["out"] / "report.html").as_uri())
    assert shot.exists(), done.stderr[-2000:]
    state["screenshot"] = shot
    return state


@pytest.fixture(scope="module")
def pdf_text(built):
    done = subprocess.run([tool("pdftotext"), "-layout",
                           str(built["out"] / "report.pdf"), "-"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout


def saturated_peak(current):
    """Peak force of the Bouc-Wen equations at a converged constant current
    under x = sin(t) m: alpha(I) z_max + c0(I) * 1 m/s, z_max from Eq 2.2."""
    p = BOUC_WEN
    z_max = (p["A"] / (p["beta"] + p["gamma"])) ** (1 / p["n"])
    return ((p["alpha_a"] + p["alpha_b"] * current) * z_max
            + (p["c0a"] + p["c0b"] * current))


@pytest.fixture(scope="module")
def tracking_runs():
    """Section 4.3's runs simulated here, by waveform."""
    from mrdamper.engine.runs import run as run_tracking
    from mrdamper.studies.tracking import tracking_scenario
    return {waveform: run_tracking(tracking_scenario(waveform))
            for waveform in TRACKING}


@pytest.fixture(scope="module")
def tracking_peaks(tracking_runs):
    """Section 4.3's runs simulated here, their peaks over t >= one period."""
    peaks = {}
    for waveform, response in tracking_runs.items():
        window = response.time >= 2 * np.pi
        peaks[waveform] = (float(np.max(response.outputs["Fc"][window])),
                           float(np.max(response.outputs["F"][window])))
    return peaks


# -- the folder -------------------------------------------------------------

def test_reproduce_writes_every_output_and_nothing_else(built):
    out = built["out"]
    # the session's run compares with a folder of references
    assert sorted(os.listdir(out)) == sorted(OUTPUTS)
    assert os.listdir(out.parent) == ["out"], "a temporary folder was left"
    for name in ("traces.rrd", "report.html", "report.pdf"):
        assert (out / name).stat().st_size > 10_000


def test_progress_lines_per_scenario_and_per_stage(built):
    lines = built["stderr"].splitlines()
    counted = [line for line in lines
               if re.match(r"reproduce: \[[#.]+\] \d+/\d+ runs ", line)]
    names = {s.name for s in list(scenarios.BW_VS_MBW.values())
             + list(scenarios.TABLE_4_1.values())}
    for name in names:
        assert any(line.endswith(f": {name} in ") or f" left: {name} in "
                   in line for line in counted), name
    for stage in ("traces: traces.rrd", "report: report.html",
                  "report: report.pdf"):
        assert any(line.startswith(stage) for line in lines), stage


# -- the HTML page ----------------------------------------------------------

def test_html_is_self_contained(built):
    text = (built["out"] / "report.html").read_text(encoding="utf-8")
    for pattern in (r"<link\b", r"<img\b", r"<script\b", r"<iframe\b",
                    r"\bsrc\s*=", r"url\(\s*['\"]?(https?:|file:|//)",
                    r"@import"):
        assert not re.search(pattern, text, re.I), pattern


def test_screenshot_is_not_blank(page):
    image = np.asarray(Image.open(page["screenshot"]).convert("RGB"),
                       dtype=int)
    ink = np.any(image < 200, axis=2)
    assert ink.mean() > 0.01, "the page is (nearly) blank"
    # Text and figures, not one block of colour.
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50
    rows_with_ink = np.flatnonzero(ink.any(axis=1))
    assert rows_with_ink.max() - rows_with_ink.min() > 1000


def _texts(figure):
    """A figure's SVG text elements, spaces normalised (Graphviz writes
    runs of spaces as no-break spaces)."""
    return [" ".join(t.replace("\xa0", " ").split()) for t in figure["texts"]]


def test_every_figure_is_drawn_with_selectable_text(built, page):
    figures = {f["id"]: dict(f, texts=_texts(f)) for f in page["figures"]
               if f["id"]}
    # the figures of the sections "Against a measured damper" and "Against
    # the Simulink model" carry no thesis number
    unnumbered = [f for f in page["figures"] if not f["id"]]
    results = built["results"]
    assert len(unnumbered) == len(results["measured_damper"]["figures"]) + \
        sum(len(c["figures"]) for c in results["against_simulink"][
            "comparisons"])
    for figure in unnumbered:
        assert figure["svg"] and any(t.strip() for t in _texts(figure))
    expected = [f"fig3-{k}" for k in range(6, 20)]
    if Path(__file__).resolve().parents[1].joinpath(
            "diagrams", "force_tracking.py").exists():
        expected += ["fig3-20", "fig3-21"]
    expected += ["fig" + n.replace(".", "-") for n in built["results"]["figures"]]
    assert len(expected) == len(set(expected)) == len(figures)
    for fid in expected:
        figure = figures[fid]
        assert figure["svg"], fid
        assert figure["width"] > 200 and figure["height"] > 50, fid
        assert any(t.strip() for t in figure["texts"]), f"{fid}: no text"
    assert all(image["loaded"] for image in page["images"])
    # Chapter 3 drawings are the simulated blocks, equations included.
    assert "du/dt = -eta (u - i) (2.4)" in figures["fig3-6"]["texts"]
    assert "eta = 100" in figures["fig3-6"]["texts"]
    assert "alpha(u) = alpha_a + alpha_b u (2.3), (2.8)" in \
        figures["fig3-7"]["texts"]
    # Chapter 4 figures are matplotlib's text, not pictures of it.
    abscissae = {"4.1": "Time (s)", "4.2": "Velocity (m/s)",
                 "4.3": "Displacement (m)", "4.4": "Displacement (m)",
                 "4.5": "Velocity (m/s)", "4.6": "Time (s)"}
    for number, abscissa in abscissae.items():
        texts = figures["fig" + number.replace(".", "-")]["texts"]
        assert "Force (N)" in texts and abscissa in texts, number


#: The quantities an axis label names, by a word of it.
QUANTITY_WORDS = {"displacement": "length", "travel": "length",
                  "velocity": "velocity", "force": "force", "load": "force",
                  "time": "time", "accel": "acceleration",
                  "current": "current"}


def test_every_figure_draws_a_quantity_in_one_unit(page):
    """Over all the report's figures (the thesis's, the measured damper's,
    the quarter car's), each quantity an axis names is in one unit: no
    displacement in m beside one in mm."""
    units = {}
    for figure in page["figures"]:
        for text in _texts(figure):
            label = re.fullmatch(r"([A-Za-z][A-Za-z .]*?) \(([^()]+)\)", text)
            if not label:
                continue
            # the quantity is the label's first word that names one:
            # "force at the largest velocity (N)" is a force
            words = label[1].lower()
            found = sorted((words.find(w), q) for w, q in
                           QUANTITY_WORDS.items() if w in words)
            if found:
                units.setdefault(found[0][1], {}).setdefault(label[2], text)
    assert {"length", "velocity", "force", "time"} <= set(units), units
    mixed = {q: labels for q, labels in units.items() if len(labels) > 1}
    assert not mixed, mixed


def test_chapter_4_figures_show_the_thesis_values(page):
    """On the page, Figs 4.4-4.6 name Table 4.1's peak of every current and
    Figs 4.7-4.9 Section 4.3's desired and actual peaks, and show the
    commanded current."""
    figures = {f["id"]: " | ".join(_texts(f)) for f in page["figures"]}
    for number in ("4.4", "4.5", "4.6"):
        texts = figures["fig" + number.replace(".", "-")]
        for current, peak in TABLE_4_1_PEAK_N.items():
            assert f"{current} A: {peak:.1f} N" in texts, (number, current)
    for thesis in TRACKING.values():
        texts = figures["fig" + thesis["figure"].replace(".", "-")]
        assert f"desired peak {thesis['desired_peak_N']:.1f} N" in texts
        assert f"actual peak {thesis['actual_peak_N']:.1f} N" in texts
        assert "Current i (A)" in texts and "Time (s)" in texts


def test_start_up_stroke_is_explained_under_figs_4_2_to_4_5(page):
    """Figs 4.2-4.5 show a vertical stroke at x = 0, xdot = 1 m/s: their
    captions say it is the start from rest, and what they say holds for a
    fresh Bouc-Wen run at 0 A (the first force, the travel until z is
    within 1 % of its bound)."""
    from mrdamper.engine.runs import run
    figures = {f["id"]: " ".join(f["caption"].split())
               for f in page["figures"]}
    response = run(scenarios.BW_VS_MBW["bw"])
    p = BOUC_WEN
    z_max = (p["A"] / (p["beta"] + p["gamma"])) ** (1 / p["n"])
    z, x = response.outputs["z"], response.outputs["x"]
    k = int(np.argmax(z >= 0.99 * z_max))
    travel_mm = 1000 * np.interp(0.99 * z_max, z[k - 1:k + 1], x[k - 1:k + 1])
    assert response.outputs["F"][0] == pytest.approx(p["c0a"])
    for number in ("4.2", "4.3", "4.4", "4.5"):
        caption = figures["fig" + number.replace(".", "-")]
        assert "start of the run" in caption and "z = 0" in caption, number
        assert "x = 0 m and xdot = 1 m/s" in caption, number
    explained = [n for n in ("4.2", "4.3", "4.4", "4.5")
                 if "within" in figures["fig" + n.replace(".", "-")]]
    assert len(explained) == 1
    for number in {"4.2", "4.3", "4.4", "4.5"} - set(explained):
        assert f"Figure {explained[0]}" in figures[
            "fig" + number.replace(".", "-")], number
    caption = figures["fig" + explained[0].replace(".", "-")]
    assert f"({p['c0a']:g} N at 0 A)" in caption
    stated = float(re.search(r"within ([\d.]+) mm", caption).group(1))
    assert stated == pytest.approx(travel_mm, abs=0.6)
    for number in ("4.1", "4.6"):
        assert "start of the run" not in figures["fig" + number.replace(
            ".", "-")]


def _boxes_overlap(a, b):
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def _legends_clear_of_axes(fig):
    """Every legend's box, as drawn, lies outside every axes' plot area."""
    fig.canvas.draw()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    legends += fig.legends
    assert legends, "the figure has no legend"
    for legend in legends:
        box = legend.get_window_extent()
        for ax in fig.axes:
            assert not _boxes_overlap(box, ax.get_window_extent()), \
                f"a legend covers the axes {ax.get_ylabel()!r}"


def test_table_4_1_peaks_are_marked_where_the_curves_peak():
    """Figs 4.4-4.6 drawn from fresh runs: for each current a marker at
    Table 4.1's peak (thesis.py), placed at the abscissa of the run's own
    largest force; legends clear of the plot."""
    import matplotlib.pyplot as plt
    from mrdamper.engine.runs import run
    from mrdamper.reports.figures import PEAK_GID, force_figure
    responses = {current: run(s) for current, s in scenarios.TABLE_4_1.items()}
    curves = [(f"{current} A", r) for current, r in responses.items()]
    for number, abscissa in (("4.4", "x"), ("4.5", "xdot"), ("4.6", "t")):
        fig = force_figure(number, curves, abscissa)
        lines = {line.get_gid(): line for line in fig.axes[0].get_lines()}
        for current, peak in TABLE_4_1_PEAK_N.items():
            marker = lines[PEAK_GID.format(current=current)]
            response = responses[current]
            at = int(np.argmax(response.outputs["F"]))
            where = (response.time if abscissa == "t"
                     else response.outputs[abscissa])[at]
            assert list(marker.get_ydata()) == [pytest.approx(peak)]
            assert list(marker.get_xdata()) == [pytest.approx(where)]
        _legends_clear_of_axes(fig)
        plt.close(fig)


def test_tracking_figures_mark_section_4_3_and_show_the_current(
        tracking_runs):
    """Figs 4.7-4.9 drawn from fresh runs: dashed lines at Section 4.3's
    desired and actual peaks, and an axes with the commanded current i of
    the run; legends clear of the plots."""
    import matplotlib.pyplot as plt
    from mrdamper.reports.figures import (ACTUAL_GID, DESIRED_GID,
                                          tracking_figure)
    for waveform, thesis in TRACKING.items():
        response = tracking_runs[waveform]
        fig = tracking_figure(thesis["figure"], response)
        lines = {line.get_gid(): line for ax in fig.axes
                 for line in ax.get_lines()}
        for gid, key in ((DESIRED_GID, "desired_peak_N"),
                         (ACTUAL_GID, "actual_peak_N")):
            np.testing.assert_allclose(lines[gid].get_ydata(), thesis[key],
                                       err_msg=f"{waveform} {key}")
        current_axes = [ax for ax in fig.axes
                        if ax.get_ylabel() == "Current i (A)"]
        assert len(current_axes) == 1
        drawn = [line.get_ydata() for line in current_axes[0].get_lines()
                 if len(line.get_ydata()) == len(response.time)]
        assert any(np.allclose(y, response.outputs["i"]) for y in drawn)
        _legends_clear_of_axes(fig)
        plt.close(fig)


def test_figure_captions_name_the_thesis_figure_and_the_builder(page):
    figures = {f["id"]: f for f in page["figures"]}
    for number, caption in CHAPTER_3_CAPTIONS.items():
        fid = "fig" + number.replace(".", "-")
        if fid not in figures:
            continue
        text = " ".join(figures[fid]["caption"].split())
        assert text.startswith(f"Figure {number} {caption}")
        assert "built by" in text
    assert "mrdamper.blocks.dynamics.current_filter" in figures["fig3-6"]["caption"]
    assert "mrdamper.diagrams.bouc_wen.bouc_wen_model" in figures["fig3-11"]["caption"]
    assert "mrdamper.diagrams.modified_bouc_wen.modified_bouc_wen_model" in \
        figures["fig3-19"]["caption"]


def _float(cell):
    return float(cell.replace("−", "-").replace("%", "").strip())


def test_table_4_1_on_the_page(page):
    rows = page["tables"]["table-4-1"]
    assert [int(r[0]) for r in rows] == list(TABLE_4_1_PEAK_N)
    for row, (current, thesis) in zip(rows, TABLE_4_1_PEAK_N.items()):
        ours = saturated_peak(current)
        assert _float(row[1]) == pytest.approx(thesis, abs=0.05)
        assert _float(row[2]) == pytest.approx(ours, abs=0.05)
        assert _float(row[3]) == pytest.approx(ours - thesis, abs=0.05)
        assert _float(row[4]) == pytest.approx(
            100 * (ours - thesis) / thesis, abs=0.01)
        verdict = ("reproduced" if abs(ours - thesis) / thesis <= 5e-4
                   else "not reproduced")
        assert row[6] == verdict
    # 0 A is the one row the equations give.
    assert [r[6] for r in rows].count("reproduced") == 1


def test_table_3_1_on_the_page(page):
    rows = {r[1]: r for r in page["tables"]["table-3-1"]}
    for key, value in BOUC_WEN.items():
        assert _float(rows[key][4]) == pytest.approx(value), key
    for key, value in MODIFIED_BOUC_WEN.items():
        assert _float(rows[key][5]) == pytest.approx(value), key
    assert rows["alpha_a"][2] == "N" and rows["c0a"][2] == "N s/m"
    assert rows["k0a"][2] == "N/m" and rows["k0a"][3] == "kN s/m"


def test_tracking_tables_on_the_page(page, tracking_peaks):
    rows = {r[0]: r for r in page["tables"]["tracking-peaks"]}
    assert set(rows) == set(TRACKING)
    for waveform, thesis in TRACKING.items():
        row = rows[waveform]
        desired, actual = tracking_peaks[waveform]
        assert row[1] == thesis["figure"]
        assert _float(row[2]) == pytest.approx(thesis["gain_b"])
        assert _float(row[3]) == pytest.approx(thesis["gain_g"])
        assert _float(row[4]) == pytest.approx(thesis["desired_peak_N"])
        assert _float(row[5]) == pytest.approx(desired, abs=0.05)
        assert _float(row[7]) == pytest.approx(thesis["actual_peak_N"])
        assert _float(row[8]) == pytest.approx(actual, abs=0.05)
        off = abs(actual - thesis["actual_peak_N"]) / thesis["actual_peak_N"]
        assert row[10] == ("reproduced" if off <= 5e-4 else "not reproduced")


def test_trials_and_tuned_tables_on_the_page(page):
    trials = page["tables"]["trials"]
    printed = {(w, no): (b, g) for w, rows in APPENDIX_TRIALS.items()
               for no, b, g in rows}
    assert len(trials) == len(printed)
    for row in trials:
        b, g = printed[(row[0], int(row[1]))]
        assert _float(row[2]) == pytest.approx(b)
        assert _float(row[3]) == pytest.approx(g)
        assert _float(row[4]) > 0
    tuned = {r[0]: r for r in page["tables"]["tuned"]}
    assert set(tuned) == set(TRACKING)
    for row in tuned.values():
        better = _float(row[3]) < _float(row[6])
        assert row[9] == ("better than the thesis's gains" if better
                          else "no better than the thesis's gains")


def test_page_text_holds_errata_solver_and_versions(page):
    text = page["text"]
    assert "beta xdot |z|^n" in text           # the Eq 2.2 misprint
    assert "< Imin" in text                    # the Eq 3.1 misprint
    assert "1 - exp(-pi/2)" in text            # Table 4.1 evidence
    assert "LSODA" in text and "max_step" in text
    assert "largest change of a peak (N)" in text
    import control
    import rerun
    assert f"control\t{control.__version__}" in text
    assert f"rerun-sdk\t{rerun.__version__}" in text


# -- the PDF ----------------------------------------------------------------

def test_pdf_pages_render(built, tmp_path):
    pdf = built["out"] / "report.pdf"
    info = subprocess.run([tool("pdfinfo"), str(pdf)], capture_output=True,
                          text=True, timeout=60)
    assert info.returncode == 0, info.stderr
    pages = int(re.search(r"^Pages:\s+(\d+)", info.stdout, re.M).group(1))
    assert pages >= 10
    done = subprocess.run([tool("pdftoppm"), "-r", "30", "-png", str(pdf),
                           str(tmp_path / "page")], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    images = sorted(tmp_path.glob("page-*.png"))
    assert len(images) == pages
    for image in images:
        pixels = np.asarray(Image.open(image).convert("L"))
        assert (pixels < 160).mean() > 0.001, f"{image.name} is blank"


def test_pdf_figures_are_vectors(built):
    """Every figure is a vector drawing, but for the data lines of the
    measured overlays (50,000 samples a line, drawn as images inside
    vector axes, legends and labels: mrdamper.reports.validation): the pages
    with
    an image are those overlays' pages, their legend's words in the
    page's text, no more pages than there are overlays."""
    pdf = str(built["out"] / "report.pdf")
    done = subprocess.run([tool("pdfimages"), "-list", pdf],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    rows = done.stdout.strip().splitlines()[2:]      # below the header
    pages = sorted({int(row.split()[0]) for row in rows})
    overlays = built["results"]["measured_damper"]["figures"]
    assert len(pages) <= len(overlays), done.stdout
    for page in pages:
        text = subprocess.run([tool("pdftotext"), "-f", str(page), "-l",
                               str(page), pdf, "-"], capture_output=True,
                              text=True, timeout=60).stdout
        assert "Displacement (m)" in text and "measured" in text, page


FIGURE_IMAGE = re.compile(
    r'<img class="figure" alt="" src="data:image/svg\+xml;base64,([^"]+)">')


def _page_images(pdf, folder):
    done = subprocess.run([tool("pdftoppm"), "-r", "50", "-png", str(pdf),
                           str(folder / "page")], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return [np.asarray(Image.open(p).convert("L"), float)
            for p in sorted(folder.glob("page-*.png"))]


def test_the_pdf_typesets_the_figures_the_page_inlines(built, tmp_path):
    """The PDF is typeset from the page with each inline SVG figure given
    as an image of the same SVG (mrdamper.reports.report.figure_image):
    the two pages are the same HTML but for that, and a page of a Chapter
    3 drawing and a Chapter 4 figure prints the same either way."""
    import base64
    from mrdamper.reports.report import (context, figure_image,
                                         render_html, write_pdf)
    ctx = context(built["out"], built["results"])
    inline, image = render_html(ctx), render_html(ctx, figures="image")
    svgs = [base64.b64decode(m).decode() for m in
            FIGURE_IMAGE.findall(image)]
    assert len(svgs) >= 20
    assert FIGURE_IMAGE.sub(lambda m: base64.b64decode(m.group(1)).decode(),
                            image) == inline
    head = inline[:inline.index("<body")]
    chosen = [svgs[0], next(s for s in svgs if "matplotlib" in s[:2000])]
    pages = {}
    for form, put in (("inline", str), ("image", figure_image)):
        body = "".join(f"<figure>{put(svg)}</figure>" for svg in chosen)
        folder = tmp_path / form
        folder.mkdir()
        write_pdf(f"{head}<body>{body}</body></html>", folder / "x.pdf")
        pages[form] = _page_images(folder / "x.pdf", folder)
    assert len(pages["inline"]) == len(pages["image"]) >= 1
    for a, b in zip(pages["inline"], pages["image"]):
        assert a.shape == b.shape
        assert (a < 160).mean() > 0.01                  # not blank
        assert np.abs(a - b).max() <= 8


def test_pdf_text_holds_every_table(pdf_text, tracking_peaks):
    text = " ".join(pdf_text.split())
    for current, thesis in TABLE_4_1_PEAK_N.items():
        assert f"{thesis:.1f}" in text
        assert f"{saturated_peak(current):.2f}" in text
    for key, value in BOUC_WEN.items():
        assert f"{value:g}" in text, key
    for waveform, thesis in TRACKING.items():
        desired, actual = tracking_peaks[waveform]
        assert f"{thesis['actual_peak_N']:.1f}" in text
        assert f"{actual:.1f}" in text and f"{desired:.1f}" in text
    for rows in APPENDIX_TRIALS.values():
        for no, b, g in rows:
            assert f"{b:g}" in text and f"{g:g}" in text
    assert "du/dt = -eta (u - i)" in text      # diagram text is text
    assert "Errata" in text and "Solver and convergence" in text


WORD = re.compile(r'<word xMin="([\d.]+)" yMin="([\d.]+)" xMax="([\d.]+)" '
                  r'yMax="([\d.]+)">([^<]*)</word>')
PAGE = re.compile(r'<page width="([\d.]+)" height="([\d.]+)">(.*?)</page>', re.S)

#: The least margin (pt) a word keeps to the page's edges: 8 mm, less than
#: any page margin the report sets, so only text pushed over a margin fails.
LEAST_MARGIN_PT = 8 / 25.4 * 72


@pytest.fixture(scope="module")
def pdf_pages(built):
    """Every page of report.pdf as (width, height, words), each word a
    (x_min, y_min, x_max, y_max, text) from poppler's own layout."""
    done = subprocess.run([tool("pdftotext"), "-bbox-layout",
                           str(built["out"] / "report.pdf"), "-"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    pages = []
    for width, height, body in PAGE.findall(done.stdout):
        words = [(float(a), float(b), float(c), float(d), html.unescape(w))
                 for a, b, c, d, w in WORD.findall(body)]
        pages.append((float(width), float(height), words))
    return pages


def test_pdf_every_word_lies_inside_the_page(pdf_pages):
    """No table (or anything) runs off the page: each word's box, as
    poppler places it, keeps at least 8 mm to the left and right edges
    (the page footer stands in the bottom margin, inside the page)."""
    assert len(pdf_pages) >= 10
    outside = []
    for number, (width, height, words) in enumerate(pdf_pages, start=1):
        for x0, y0, x1, y1, text in words:
            if (x0 < LEAST_MARGIN_PT or x1 > width - LEAST_MARGIN_PT
                    or y0 < 0 or y1 > height):
                outside.append((number, text, round(x0), round(x1)))
    assert not outside, f"words over the margins (page, word, x): {outside[:20]}"


def test_pdf_solver_settings_are_all_visible(pdf_pages):
    """Each solver setting, name and value, is a word on the page of the
    solver table (a cell pushed off the page is no word at all)."""
    from mrdamper.engine.simulation import DEFAULT_SOLVER
    def texts_of(words):
        return [w[4] for w in words]

    texts = next(texts_of(words) for _, _, words in pdf_pages
                 if ("Solver", "settings") in zip(texts_of(words),
                                                  texts_of(words)[1:]))
    for key, value in DEFAULT_SOLVER.as_dict().items():
        assert key in texts, key
        shown = value if isinstance(value, str) else f"{value:g}"
        assert any(shown in t for t in texts), (key, shown)


# -- the Chapter 3 drawings, as Simulink draws them --------------------------

def _points(text):
    values = [float(v) for v in re.findall(r"-?[\d.]+", text)]
    return list(zip(values[0::2], values[1::2]))


def _svg_layout(svg):
    """Graphviz's SVG of a drawing: node -> (x_min, x_max) of its shapes,
    and per edge (tail, head, first point of its path, its arrowhead's
    points)."""
    nodes, edges = {}, []
    for kind, title, body in re.findall(
            r'<g id="[^"]+" class="(node|edge)">\s*<title>([^<]*)</title>'
            r'(.*?)</g>', svg, re.S):
        title = html.unescape(title)
        if kind == "node":
            shapes = re.findall(r'<polygon[^>]*points="([^"]+)"', body) + \
                re.findall(r'<path[^>]*d="([^"]+)"', body)
            xs = [x for shape in shapes for x, _ in _points(shape)]
            nodes[title] = (min(xs), max(xs))
        else:
            tail, head = (end.split(":")[0] for end in title.split("->"))
            start = _points(re.search(r'<path[^>]*d="M([^C"]+)', body).group(
                1))[0]
            arrow = _points(re.search(r'<polygon[^>]*points="([^"]+)"',
                                      body).group(1))
            edges.append((tail, head, start, arrow))
    return nodes, edges


def _simulink_figures():
    """The Chapter 3 figures that are Simulink drawings (all but the flow
    chart of Fig 3.20)."""
    from mrdamper.reports.block_diagrams import FIGURES, FLOW_CHART
    return [f for f in FIGURES if f.diagram != FLOW_CHART]


def test_chapter_3_drawings_read_left_to_right_port_to_port():
    """Every Chapter 3 Simulink drawing as the report shows it (graphviz's
    own layout): each wire leaves its block on the right edge and ends,
    arrow first, on its target's left edge; the In ports stand leftmost
    and the Out ports rightmost (in a complete diagram, the blocks no wire
    enters stand leftmost too)."""
    from mrdamper.reports.block_diagrams import INPORT, OUTPORT, figure_svg
    for figure in _simulink_figures():
        svg, _ = figure_svg(figure)
        nodes, edges = _svg_layout(svg)
        assert edges, figure.number
        for tail, head, (x0, _), arrow in edges:
            assert abs(x0 - nodes[tail][1]) <= 3, (figure.number, tail, head)
            tip = max(x for x, _ in arrow)
            assert abs(tip - nodes[head][0]) <= 3, (figure.number, tail, head)
        centre = {n: (a + b) / 2 for n, (a, b) in nodes.items()}
        entered = {head for _, head, _, _ in edges}
        if figure.blocks:
            sources = [n for n in nodes if "__in_" in n]
            sinks = [n for n in nodes if "__out_" in n]
            assert sinks, figure.number
        else:
            sources = [n for n in nodes if n not in entered]
            assert all(n in sources for n in nodes
                       if n.startswith(INPORT.format(""))), figure.number
            sinks = [n for n in nodes if n.startswith(OUTPORT.format(""))]
        assert sources, figure.number
        for n in sources:
            assert centre[n] == pytest.approx(min(centre.values()), abs=1), \
                (figure.number, n)
        for n in sinks:
            assert centre[n] == pytest.approx(max(centre.values()), abs=1), \
                (figure.number, n)


def test_chapter_3_wires_name_their_ports_and_signals():
    """In the graphviz source of each drawing, every wire runs from an
    east side to a west side. In a complete diagram it runs from an output
    port ``out_<signal>`` to an input port ``in_<signal>`` of the same
    signal, and the sources are ranked first (``rank=min``); in a
    subsystem drawing it enters a block of several inputs at its port
    ``in<k>``, and each Integrator's state names the first wire out of it.
    No wire is labelled with an ``xlabel``, which dot may set over a
    port's text."""
    from mrdamper.reports.block_diagrams import DIAGRAMS, draw
    from mrdamper.reports.subsystem_drawings import draw_subsystems
    from mrdamper.reports.simulink_blocks import decomposition
    from mrdamper.engine.interconnects import subsystems
    edge = re.compile(r"^\s*(\S+) -> (\S+)(?: \[(.*)\])?$")
    for figure in _simulink_figures():
        diagram = DIAGRAMS[figure.diagram]()
        source = (draw_subsystems(diagram, figure.blocks) if figure.blocks
                  else draw(diagram, ())).source
        lines = [line for line in source.splitlines() if " -> " in line
                 and "invis" not in line]
        assert lines, figure.number
        assert "xlabel" not in source, figure.number
        for line in lines:
            tail, head, attrs = edge.match(line).groups()
            tail, head = tail.strip('"').split(":"), head.strip('"').split(":")
            assert (tail[-1], head[-1]) == ("e", "w"), line
            if figure.blocks:
                assert len(tail) == 2 and len(head) in (2, 3), line
                continue
            (t_node, t_port, _), (h_node, h_port, _) = tail, head
            assert t_port.startswith("out_") and h_port.startswith("in_"), line
            assert h_port == "in_" + t_port[len("out_"):], line
            for node, port in ((t_node, t_port), (h_node, h_port)):
                assert re.search(rf'^\s*"?{re.escape(node)}"? \[label=<.*'
                                 rf'port="{port}"', source, re.M), (line, port)
        if figure.blocks:
            blocks = {b.name: b for b in subsystems(diagram)}
            for name in figure.blocks:
                for e in decomposition(blocks[name]).of_kind("Integrator"):
                    assert re.search(rf'^\s*"?{name}__{e.id}"?:e -> .*'
                                     rf'label={re.escape(e.signal)}\b',
                                     source, re.M), (figure.number, e.id)
        else:
            assert re.search(r"subgraph sources \{\s*rank=min", source)


TEXT = re.compile(r'<text([^>]*)>([^<]*)</text>')


def _text_boxes(svg):
    """Each SVG text element's box, approximated from its x, y,
    font-size and length (a character 0.61 em wide in DejaVu Sans Mono,
    0.63 em in bold DejaVu Sans, 0.56 em in DejaVu Sans, a little over
    their average widths; the box from 0.75 em above the baseline to
    0.2 em below)."""
    boxes = []
    for attrs, text in TEXT.findall(svg):
        text = html.unescape(text).replace("\xa0", " ")
        if not text.strip():
            continue
        value = dict(re.findall(r'([\w-]+)="([^"]*)"', attrs))
        x, y = float(value["x"]), float(value["y"])
        size = float(value.get("font-size", 14))
        em = (0.61 if "Mono" in value.get("font-family", "") else
              0.63 if value.get("font-weight") == "bold" else 0.56)
        width = em * size * len(text.rstrip())
        anchor = value.get("text-anchor", "start")
        left = x - width / 2 if anchor == "middle" else (
            x - width if anchor == "end" else x)
        boxes.append((left, y - 0.75 * size, left + width, y + 0.2 * size,
                      text.strip(), size))
    return boxes


def test_chapter_3_text_does_not_overlap_and_prints_at_8_pt():
    """In every Chapter 3 drawing no two texts overlap (a wire's label on
    a port's name, a sign on a block's name), and every text printed at
    the drawing's scale on the landscape page is 8 pt or more, the drawing
    no taller than the page's text block."""
    from mrdamper.reports.block_diagrams import (FIGURES, LEAST_PRINTED_PT,
                                                 PAGE_HEIGHT_PT, figure_svg,
                                                 print_scale, svg_height_pt)
    for figure in FIGURES:
        svg, _ = figure_svg(figure)
        boxes = _text_boxes(svg)
        assert boxes, figure.number
        overlaps = []
        for k, a in enumerate(boxes):
            for b in boxes[k + 1:]:
                if (min(a[2], b[2]) - max(a[0], b[0]) > 1.0 and
                        min(a[3], b[3]) - max(a[1], b[1]) > 1.0):
                    overlaps.append((a[4], b[4]))
        assert not overlaps, (figure.number, overlaps)
        scale = print_scale(svg)
        smallest = min(size for *_, size in boxes) * scale
        assert smallest >= LEAST_PRINTED_PT, (figure.number, smallest)
        assert svg_height_pt(svg) * scale <= PAGE_HEIGHT_PT, figure.number


def test_chapter_3_subsystems_draw_their_decompositions():
    """A subsystem drawing shows each Simulink block of its decomposition
    (a node each, the In and Out ports between two drawn blocks joined),
    each Gain by its value; Fig 3.18 flags that it is not the printed
    Eq 2.5, naming the printed form and the erratum."""
    from mrdamper.reports.block_diagrams import DIAGRAMS, figure_svg
    from mrdamper.reports.subsystem_drawings import draw_subsystems
    from mrdamper.reports.simulink_blocks import decomposition
    from mrdamper.engine.interconnects import subsystems
    for figure in _simulink_figures():
        if not figure.blocks:
            continue
        diagram = DIAGRAMS[figure.diagram]()
        blocks = {b.name: b for b in subsystems(diagram)}
        source = draw_subsystems(diagram, figure.blocks).source
        for name in figure.blocks:
            for e in decomposition(blocks[name]).elements:
                shown = re.search(rf'^\s*"?{name}__{e.id}"? \[', source, re.M)
                if e.kind not in ("Inport", "Outport"):
                    assert shown, (figure.number, e.id)
                if e.kind == "Gain":
                    assert f'label="{e.value}"' in shown.group(0) or \
                        f"label={e.value} " in source, (figure.number, e.id)
    svg, _ = figure_svg(next(f for f in _simulink_figures()
                             if f.number == "3.18"))
    text = " ".join(html.unescape(t) for _, t in TEXT.findall(svg))
    assert "Not the printed Eq 2.5" in text and "Erratum" in text
    assert "k0 (x - y) + k1 (x - y)" in " ".join(text.split())


def test_fig_3_20_is_the_flow_chart_with_its_code():
    """Fig 3.20 is the thesis's flow chart: Start to End through the
    desired force, the Bouc-Wen damper, Eq 3.1's steps and the tuning loop
    back to the gains, each step naming code that exists."""
    import importlib
    from mrdamper.reports.flow_chart import ARROWS, STEPS
    ids = [s.id for s in STEPS]
    assert ids[0] == "start" and ids[-1] == "end"
    assert ("tune", "gains", "") in ARROWS
    assert {label for *_, label in ARROWS} >= {"yes", "no"}
    reached, todo = set(), ["start"]
    while todo:
        node = todo.pop()
        if node not in reached:
            reached.add(node)
            todo += [h for t, h, _ in ARROWS if t == node]
    assert reached == set(ids)
    for step in STEPS:
        assert step.code or step.kind == "terminal", step.id
        for name in step.code:
            module, _, attr = name.rpartition(".")
            assert hasattr(importlib.import_module(module), attr), name


#: The report's page footer ("N / M") is set in 8 pt (the template's
#: ``@bottom-center``): poppler's word boxes on it give the box height of
#: one point of text.
FOOTER_PT = 8.0


def test_chapter_3_pages_print_at_8_pt_or_more(pdf_pages):
    """The Chapter 3 pages as printed in the PDF: every word (the
    drawings' text, the captions) is at least 8 pt tall, measured against
    the page footer's 8 pt; the block equations of the complete diagrams
    (Figs 3.11 and 3.19) are among them."""
    from mrdamper.engine.interconnects import subsystems
    from mrdamper.reports.block_diagrams import (DIAGRAMS, FIGURES,
                                                 block_equation)
    pages = {}
    for number in [f.number for f in FIGURES]:
        for k, (width, height, words) in enumerate(pdf_pages):
            texts = [w[4] for w in words]
            if any(a == "Figure" and b == number
                   for a, b in zip(texts, texts[1:])):
                pages[number] = k
    assert set(pages) == {f.number for f in FIGURES}
    small = []
    for k in sorted(set(pages.values())):
        width, height, words = pdf_pages[k]
        footer = [w for w in words if w[1] > height - 40 and w[4] == "/"]
        assert footer, "no page footer"
        per_pt = (footer[0][3] - footer[0][1]) / FOOTER_PT
        for w in words:
            size = (w[3] - w[1]) / per_pt
            if size < 8.0 - 0.05 and w[1] < height - 40:
                small.append((k + 1, w[4], round(size, 2)))
    assert not small, small[:30]
    for number in ("3.11", "3.19"):
        figure = next(f for f in FIGURES if f.number == number)
        words = {w[4] for w in pdf_pages[pages[number]][2]}
        firsts = {line.split()[0] for b in subsystems(
            DIAGRAMS[figure.diagram]()) for line in block_equation(b)}
        firsts = {w for w in firsts if "(" in w or "/" in w}
        assert firsts and firsts <= words, (number, firsts - words)


def test_every_page_prints_at_8_pt_or_more(pdf_pages):
    """Every word of the PDF, tables, figures and captions, is at least
    8 pt tall (against the page footer's 8 pt); a word of one character
    is left out: an axis label set on its side (``i (A)``) gives poppler
    a box as tall as the letter is wide."""
    small = []
    for k, (width, height, words) in enumerate(pdf_pages):
        footer = [w for w in words if w[1] > height - 40 and w[4] == "/"]
        if not footer:
            continue
        per_pt = (footer[0][3] - footer[0][1]) / FOOTER_PT
        small += [(k + 1, w[4], round((w[3] - w[1]) / per_pt, 2))
                  for w in words if w[1] < height - 40 and len(w[4]) > 1
                  and (w[3] - w[1]) / per_pt < 8.0 - 0.05]
    assert not small, small[:30]


# -- traces of the reproduction --------------------------------------------

def test_reproduction_traces_hold_every_run(built):
    from rerun.chunk import RrdReader
    from test_traces import read_rrd
    from mrdamper.engine.runs import scenario_diagram
    from mrdamper.engine.simulation import simulate

    path = built["out"] / "traces.rrd"
    done = subprocess.run([tool("rerun"), "rrd", "verify", str(path)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert len(RrdReader(path).blueprints()) == 1
    series, strips = read_rrd(path)
    names = [s.name for s in list(scenarios.BW_VS_MBW.values())
             + list(scenarios.TABLE_4_1.values())]
    for name in names:
        for signal in ("F", "x", "xdot", "i", "u", "z"):
            assert f"/{name}/{signal}" in series, (name, signal)
    # The runs are the thesis's: a fresh run of 3 A (on the backend the
    # session's reproduce runs, conftest.COMPILED), and the saturated peak.
    three = scenarios.TABLE_4_1[3]
    fresh = simulate(scenario_diagram(three), three, backend="compiled")
    logged = series["/table_4_1/current_3A/F"]["scalars"]
    np.testing.assert_allclose(logged, fresh.outputs["F"], rtol=0, atol=1e-9)
    assert logged.max() == pytest.approx(saturated_peak(3), abs=0.05)
    for waveform in TRACKING:
        assert f"/tracking/{waveform}/Fc" in series
    # One force-velocity and one force-displacement curve per run of
    # Figs 4.1-4.6.
    for name in names:
        assert f"/{name}/F_vs_xdot" in strips and f"/{name}/F_vs_x" in strips


# -- failures leave no half-written output ----------------------------------

def test_a_failing_scenario_exits_non_zero_and_keeps_the_old_folder(
        tmp_path, tmp_path_factory, monkeypatch, capsys):
    from conftest import private_cache
    # a section cache of its own, so that the thesis section runs
    monkeypatch.setenv("MRDAMPER_CACHE", private_cache(
        tmp_path_factory.mktemp("cache"))["MRDAMPER_CACHE"])
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.json").write_text("previous")
    import mrdamper.pipelines.thesis as reproduce_module
    real_run, calls = reproduce_module.run, []

    def failing(scenario):
        calls.append(scenario.name)
        if len(calls) == 3:
            raise SimulationError(f"scenario {scenario.name!r}: forced")
        return real_run(scenario)

    monkeypatch.setattr(reproduce_module, "run", failing)
    status = cli.main(["reproduce", "--out", str(out)])
    assert status == 1
    assert "forced" in capsys.readouterr().err
    assert os.listdir(out) == ["results.json"]
    assert (out / "results.json").read_text() == "previous"
    assert os.listdir(tmp_path) == ["out"]


def test_staged_folder_replaces_only_on_success(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.json").write_text("old")
    (out / "figures").mkdir()
    (out / "figures" / "stale.svg").write_text("stale")
    with pytest.raises(RuntimeError):
        with staged_directory(out, OUTPUTS) as build:
            (build / "results.json").write_text("new")
            raise RuntimeError("stage failed")
    assert (out / "results.json").read_text() == "old"
    assert os.listdir(tmp_path) == ["out"]
    with staged_directory(out, OUTPUTS) as build:
        (build / "results.json").write_text("new")
        (build / "figures").mkdir()
    assert (out / "results.json").read_text() == "new"
    assert os.listdir(out / "figures") == []          # stale files gone
    assert os.listdir(tmp_path) == ["out"]


def test_staged_folder_keeps_files_it_does_not_own(tmp_path):
    out = tmp_path / "work"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    (out / "results.json").write_text("old")
    with staged_directory(out, OUTPUTS) as build:
        (build / "results.json").write_text("new")
        (build / "figures").mkdir()
        (build / "figures" / "fig4_1.svg").write_text("<svg/>")
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "results.json").read_text() == "new"
    assert (out / "figures" / "fig4_1.svg").exists()
    assert sorted(os.listdir(tmp_path)) == ["work"]
    assert sorted(os.listdir(out)) == ["figures", "notes.txt", "results.json"]


def test_bad_input_table_is_linked_not_repeated(page, pdf_text):
    """The report names docs/bad-input.md for the bad inputs and does not
    repeat its table (some 8 pages of the PDF)."""
    assert "bad-input" not in page["tables"]
    assert "docs/bad-input.md" in page["text"]
    assert "simulate --current -1" not in pdf_text
    assert "docs/bad-input.md" in pdf_text
