"""The reproduction report: ``report.html`` (one self-contained file) and
``report.pdf``, both from the Jinja2 template ``templates/report.html.j2``.

Everything shown comes from ``results.json`` (as
:func:`mrdamper.pipelines.reproduce.
reproduce` computes it), the figures it wrote, Table 3.1 in
:mod:`mrdamper.constants.thesis`, the misprints in
:mod:`mrdamper.studies.errata` (which docs/errata.md repeats), and drawings of
the
Chapter 3 diagrams generated from the interconnect objects
(:mod:`mrdamper.reports.block_diagrams`), and Section 4.3's settings from
:mod:`mrdamper.studies.tracking`. Figures are inline SVG, so their text is
text in the HTML page and vectors in the PDF (WeasyPrint).
"""

import datetime
import importlib.metadata
import platform
import re
import time
from pathlib import Path

import jinja2
import numpy as np

from mrdamper.studies import errata
from mrdamper.files.staging import atomic_path
from mrdamper.constants.thesis import (BOUC_WEN, CHAPTER_3_CAPTIONS,
                                       FIGURE_CAPTIONS, MODIFIED_BOUC_WEN,
                                       TABLE_3_1_PRINTED_UNITS)
from mrdamper.constants.units import UNITS
from mrdamper.reports import block_diagrams

TEMPLATES = Path(__file__).with_name("templates")

#: Table 3.1's parameters in the report's order, with their symbols.
SYMBOLS = [
    ("alpha_a", "α<sub>a</sub>"), ("alpha_b", "α<sub>b</sub>"),
    ("c0a", "c<sub>0a</sub>"), ("c0b", "c<sub>0b</sub>"),
    ("c1a", "c<sub>1a</sub>"), ("c1b", "c<sub>1b</sub>"),
    ("k0", "k<sub>0</sub>"), ("k0a", "k<sub>0a</sub>"),
    ("k0b", "k<sub>0b</sub>"), ("k1", "k<sub>1</sub>"),
    ("x0", "x<sub>0</sub>"), ("gamma", "γ"), ("beta", "β"), ("A", "A"),
    ("n", "n"), ("eta", "η"),
]

#: Libraries whose versions the report lists.
LIBRARIES = ["mrdamper", "control", "numpy", "scipy", "matplotlib",
             "rerun-sdk", "jinja2", "weasyprint", "graphviz"]


def inline_svg(text, prefix):
    """An SVG document as an element to inline in HTML: the XML prolog
    dropped and every id (and reference to one) prefixed, so several
    drawings on one page cannot share an id."""
    svg = text[text.index("<svg"):]
    svg = re.sub(r'\bid="([^"]+)"', rf'id="{prefix}-\1"', svg)
    svg = re.sub(r"url\(#([^)]+)\)", rf"url(#{prefix}-\1)", svg)
    svg = re.sub(r'href="#([^"]+)"', rf'href="#{prefix}-\1"', svg)
    return svg


def _figure_id(number):
    return "fig" + number.replace(".", "-")


def diagram_figures():
    """Figs 3.6-3.21 as drawn from the interconnect objects."""
    figures = []
    for figure in block_diagrams.FIGURES:
        svg, built_by = block_diagrams.figure_svg(figure)
        figures.append({
            "id": _figure_id(figure.number), "number": figure.number,
            "caption": CHAPTER_3_CAPTIONS[figure.number],
            "built_by": built_by, "svg": inline_svg(svg, _figure_id(
                figure.number))})
    return figures


#: The Chapter 4 figures that show the start of the run as a stroke at
#: x = 0 (force against displacement) or xdot = 1 m/s (against velocity).
START_UP_FIGURES = ("4.2", "4.3", "4.4", "4.5")
#: The one of them whose caption explains it (not the first: Fig 4.2 has
#: to fit under Fig 4.1 on the first page of Chapter 4 with a short caption).
START_UP_EXPLAINED = "4.3"
#: The note under the others.
START_UP_SEE = ("The vertical stroke at x = 0 m and xdot = 1 m/s is the start of "
                "the run from rest (z = 0), as under Figure {}.")


def start_up_note(params=BOUC_WEN):
    """Why Figs 4.2-4.5 have a vertical stroke at x = 0 and xdot = 1 m/s:
    the run starts at rest (z = 0) while x = sin t m starts with its full
    velocity. With gamma = beta and n = 2 (Table 3.1's Bouc-Wen column),
    loading from z = 0 follows z = z_max tanh(sqrt(A (beta + gamma)) x),
    which gives the travel over which z reaches 99 % of z_max."""
    p = params
    z_max = (p["A"] / (p["beta"] + p["gamma"])) ** (1 / p["n"])
    text = (
        "The vertical stroke at x = 0 m and xdot = 1 m/s is the start of the "
        "run, not part of the periodic loop: the run starts at rest with z = 0 "
        "while x = sin t m already moves at 1 m/s, so the force starts at "
        f"c0 xdot ({p['c0a']:g} N at 0 A) and rises as z loads towards "
        f"z_max = (A / (beta + gamma))^(1/n) = {z_max:.3g}")
    if p["n"] == 2 and p["gamma"] == p["beta"]:
        rate = (p["A"] * (p["beta"] + p["gamma"])) ** 0.5
        travel_mm = 1000 * np.arctanh(0.99) / rate
        text += (f", reaching 99 % of it within {travel_mm:.1f} mm of travel "
                 f"(z = z_max tanh({rate:.1f} x) for the Bouc-Wen column)")
    return text + "; from then on the curve is the periodic loop."


def _thesis_number(key):
    """Whether a key of ``results["figures"]`` is a thesis figure's number
    (``4.1``), not a figure of the quarter-car study."""
    return re.fullmatch(r"\d+(\.\d+)*", key) is not None


def result_figures(out_dir, results):
    """The Chapter 4 figures ``reproduce`` wrote, in thesis order."""
    figures = []
    thesis = {k: v for k, v in results.get("figures", {}).items()
              if _thesis_number(k)}
    for number, entry in sorted(thesis.items(),
                                key=lambda kv: [int(p) for p in
                                                kv[0].split(".")]):
        svg_file = next(f for f in entry["files"] if f.endswith(".svg"))
        text = (Path(out_dir) / svg_file).read_text(encoding="utf-8")
        figures.append({
            "id": _figure_id(number), "number": number,
            "caption": FIGURE_CAPTIONS.get(number, ""),
            "built_by": entry.get("built_by", ""), "file": svg_file,
            "note": (start_up_note() if number == START_UP_EXPLAINED
                     else START_UP_SEE.format(START_UP_EXPLAINED)
                     if number in START_UP_FIGURES else ""),
            "svg": inline_svg(text, _figure_id(number))})
    return figures


#: The quarter-car tables' columns: (key of a run's entry or of its
#: ``metrics``, heading, unit, scale from SI, decimals, whether the lowest
#: value is the best and marked).
RIDE_COLUMNS = [
    ("body_acceleration_rms", "RMS body acceleration", "m/s²", 1.0, 3, True),
    ("body_acceleration_wk_rms", "Wk-weighted RMS body acceleration",
     "m/s²", 1.0, 3, True),
    ("suspension_travel_rms", "RMS suspension travel", "mm", 1e3, 2, True),
    ("suspension_travel_max", "largest suspension travel", "mm", 1e3, 2,
     True),
    ("tyre_load_rms", "RMS dynamic tyre load", "N", 1.0, 1, True),
    ("force_peak_N", "peak damper force", "N", 1.0, 1, False),
    ("command_mean", "mean command", "A; V measured", 1.0, 2, False),
]

#: The roads of the quarter-car tables, by key, with their captions.
RIDE_TABLE_ROADS = {"C": "ISO 8608 road C", "bump": "the bump"}

#: The units of the controllers' gains.
GAIN_UNITS = {"c_sky": "N s/m", "c_ground": "N s/m", "hybrid_weight": "",
              "gain_b": "A/N", "gain_g": "", "i_min": "A", "i_max": "A",
              "k_travel": "N/m", "k_body": "N s/m", "k_tyre": "N/m",
              "k_wheel": "N s/m", "force_band": "N"}

#: Captions of the quarter-car figures, by key of ``results["figures"]``
#: (``{start}``, ``{end}``: the window of road C drawn).
QUARTER_CAR_CAPTIONS = {
    "quarter_car.bump": (
        "The bump: body acceleration, suspension travel (zs - zu from the "
        "static deflection), dynamic tyre load, damper force and filtered "
        "current u against time, every variant (the linear damper has no "
        "current)."),
    "quarter_car.road_C": (
        "Road C: the body acceleration of five of the variants from {start:g} "
        "to {end:g} s, on one scale; each label gives the run's RMS and "
        "Wk-weighted RMS over the whole run."),
    "quarter_car.transmissibility": (
        "Transmissibility |Zs/Zr| from the sine sweep (H1, the ratio of the "
        "record's Fourier transforms), every variant; dashed, the closed "
        "form of the linear quarter car with the linear damper, "
        "kt (c s + ks) / [(ms s² + c s + ks)(mu s² + c s + ks + kt) "
        "- (c s + ks)²]. The MR damper is not linear: below its yield "
        "force it is a stiff spring (z short of its bound), above it it "
        "slides, so its curves hold for this sweep's amplitude only; the "
        "linear car's holds for any."),
}


def _ride_cell(run, key, scale, digits):
    value = run["metrics"].get(key, run.get(key))
    if value is None:
        return None
    return round(scale * value, digits)


def ride_tables(entry):
    """The quarter-car metrics, one table per road of
    :data:`RIDE_TABLE_ROADS`: a row per variant, a cell per column of
    :data:`RIDE_COLUMNS` (the shown value, rounded), the lowest value of
    each marked column marked ``best``."""
    tables = []
    for road, title in RIDE_TABLE_ROADS.items():
        runs = [r for r in entry["runs"] if r["road"] == road]
        values = {key: [_ride_cell(r, key, scale, digits) for r in runs]
                  for key, _, _, scale, digits, _ in RIDE_COLUMNS}
        best = {key: min(v for v in values[key] if v is not None)
                for key, *_, lowest in RIDE_COLUMNS if lowest}
        rows = []
        for k, run in enumerate(runs):
            cells = []
            for key, _, _, _, digits, _ in RIDE_COLUMNS:
                value = values[key][k]
                cells.append({"value": value, "digits": digits,
                              "best": key in best and value == best[key]})
            rows.append({"variant": run["variant"], "cells": cells})
        tables.append({"road": road, "id": f"quarter-car-{road}",
                       "title": title, "description": entry["roads"][road],
                       "rows": rows})
    return tables


def natural_frequencies(vehicle):
    """The undamped quarter car's two natural frequencies (Hz), body mode
    and wheel hop: the eigenvalues of M^-1 K."""
    ms, mu, ks, kt = (vehicle[k] for k in ("ms", "mu", "ks", "kt"))
    stiffness = np.array([[ks, -ks], [-ks, ks + kt]])
    omega2 = np.linalg.eigvals(np.diag([1 / ms, 1 / mu]) @ stiffness)
    return sorted(float(np.sqrt(w.real)) / (2 * np.pi) for w in omega2)


def quarter_car_context(out_dir, results):
    """What the section "The damper in a quarter car" shows, from
    ``results["quarter_car"]`` and its figures; None without the study."""
    from mrdamper.reports.figures import road_window
    entry = results.get("quarter_car")
    if entry is None:
        return None
    start, end = road_window(entry["roads"]["C"]["duration_s"])
    figures = []
    for key, found in results.get("figures", {}).items():
        if _thesis_number(key):
            continue
        svg_file = next(f for f in found["files"] if f.endswith(".svg"))
        text = (Path(out_dir) / svg_file).read_text(encoding="utf-8")
        fid = _figure_id(key)
        figures.append({
            "id": fid, "key": key, "file": svg_file,
            "built_by": found.get("built_by", ""),
            "caption": QUARTER_CAR_CAPTIONS.get(key, "").format(
                start=start, end=end),
            "svg": inline_svg(text, fid)})
    from mrdamper.blocks import block_of
    from mrdamper.studies.ridestudy import VARIANTS
    from mrdamper.studies.suspension import controller_blocks
    controllers = []
    on_c = {r["variant"]: r for r in entry["runs"] if r["road"] == "C"}
    for variant, params in entry["controller_params"].items():
        run = on_c[variant]
        if run["damper"] == "linear":
            from mrdamper.blocks.static_maps import viscous_damper
            equations = list(block_of(viscous_damper()).equation)
        elif run["controller"] == "passive":
            equations = [f"i = {VARIANTS[variant][2]:g} "
                         f"{run['command_unit']}"]
        else:
            equations = [line for b in controller_blocks(run["controller"])
                         for line in block_of(b).equation]
        controllers.append({
            "variant": variant, "equations": equations,
            "crossings": run.get("located_crossings", []),
            "gains": [f"{k} = {_number(v)}" + (f" {GAIN_UNITS[k]}"
                                                if GAIN_UNITS.get(k) else "")
                      for k, v in params.items()]})
    body_hz, wheel_hz = natural_frequencies(entry["vehicle"])
    on_road = [r for r in entry["runs"] if r["road"] == "C"]
    smoothest = min(on_road,
                    key=lambda r: r["metrics"]["body_acceleration_wk_rms"])
    linear = next(r for r in on_road if r["damper"] == "linear")
    largest = max(entry["runs"], key=lambda r: r["force_peak_N"])
    held = [r for r in entry["runs"] if r["road"] == "bump"
            and abs(r.get("suspension_travel_end_m", 0.0)) > 1e-3]
    return {"entry": entry, "tables": ride_tables(entry),
            "columns": RIDE_COLUMNS, "figures": figures,
            "controllers": controllers, "body_hz": body_hz,
            "wheel_hz": wheel_hz, "largest_force": largest, "held": held,
            "smoothest": smoothest, "linear": linear,
            "window": (start, end)}


def against_figures(out_dir, results):
    """The overlay figures of ``reproduce --reference``'s comparisons
    (:func:`mrdamper.pipelines.reproduce.against_simulink`), inlined."""
    figures = []
    entries = results.get("against_simulink", {}).get("comparisons", [])
    for k, entry in enumerate(entries):
        for j, svg_file in enumerate(entry["figures"]):
            text = (Path(out_dir) / svg_file).read_text(encoding="utf-8")
            figures.append({"run": entry["run"],
                            "reference": entry["reference"],
                            "file": svg_file,
                            "svg": inline_svg(text, f"against-{k}-{j}")})
    return figures


def measured_figures(out_dir, results):
    """The overlay figures of the section "Against a measured damper"
    (``results["measured_damper"]["figures"]``), inlined."""
    figures = []
    entries = results.get("measured_damper", {}).get("figures", [])
    for k, entry in enumerate(entries):
        text = (Path(out_dir) / entry["file"]).read_text(encoding="utf-8")
        figures.append({**entry, "svg": inline_svg(text, f"measured-{k}")})
    return figures


def parameter_rows():
    """Table 3.1 as simulated: one row per parameter, both columns."""
    rows = []
    for key, symbol in SYMBOLS:
        rows.append({"key": key, "symbol": symbol, "unit": UNITS[key],
                     "printed": TABLE_3_1_PRINTED_UNITS[key],
                     "bw": BOUC_WEN.get(key),
                     "mbw": MODIFIED_BOUC_WEN.get(key)})
    return rows


def errata_context():
    """The context's errata entries, from :mod:`mrdamper.studies.errata`:
    ``misprints`` (markdown lines)."""
    return {"misprints": list(errata.MISPRINTS)}


def tracking_context():
    """Section 4.3's settings as the runs use them, where each comes from
    (:func:`mrdamper.studies.tracking.tracking_settings`), and the
    waveforms whose desired and actual peaks the thesis gives as one
    number."""
    from mrdamper.studies.tracking import SETTING_SOURCES, tracking_settings
    settings = tracking_settings()
    return {"tracking_settings": settings,
            "tracking_sources": dict(SETTING_SOURCES),
            "tracking_shared": [r["waveform"] for r in settings
                                if r["one_number_for_two"]]}


def inline_markdown(text):
    """HTML of a line of markdown with only `code` spans."""
    escaped = (text.replace("&", "&amp;").replace("<", "&lt;")
               .replace(">", "&gt;"))
    return jinja2.utils.markupsafe.Markup(
        re.sub(r"`([^`]+)`", r"<code>\1</code>", escaped))


def versions():
    """Python, the libraries and Graphviz's ``dot``, as used for this run."""
    found = [("Python", platform.python_version())]
    for name in LIBRARIES:
        try:
            found.append((name, importlib.metadata.version(name)))
        except importlib.metadata.PackageNotFoundError:
            found.append((name, "not installed"))
    try:
        import graphviz
        found.append(("Graphviz dot",
                      ".".join(str(v) for v in graphviz.version())))
    except Exception as err:  # noqa: BLE001 - reported, not raised
        found.append(("Graphviz dot", f"unavailable ({err})"))
    found.append(("platform", platform.platform()))
    return found


def context(out_dir, results, generated=None):
    """Everything the template shows."""
    generated = generated or datetime.datetime.now(datetime.timezone.utc)
    found = versions()
    return {
        "generated": generated.strftime("%Y-%m-%d %H:%M UTC"),
        "mrdamper_version": dict(found).get("mrdamper", "unknown"),
        "results": results,
        # what the run holds (``reproduce --only``): every section without
        "sections": results.get("sections", []),
        "parameters": parameter_rows(),
        "diagrams": diagram_figures(),
        "figures": result_figures(out_dir, results),
        "against_figures": against_figures(out_dir, results),
        "measured_figures": measured_figures(out_dir, results),
        # what the run measured that results.json leaves out
        "timings": {"measured_fit_s": {}},
        "quarter_car": quarter_car_context(out_dir, results),
        **errata_context(),
        **tracking_context(),
        "versions": found,
    }


def _number(value, digits=None):
    """A number for a table: integers plain, others with ``digits``
    decimals, or 6 significant figures."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (list, tuple)):
        return ", ".join(_number(v, digits) for v in value)
    if not isinstance(value, (int, float)):
        return str(value)
    if digits is not None:
        return f"{value:.{digits}f}"
    if float(value).is_integer() and abs(value) < 1e15:
        return f"{int(value)}"
    return f"{value:.6g}"


def figure_image(svg):
    """An inline SVG figure as an image of it (``<img>`` of a data URI),
    as the PDF lays it out. WeasyPrint takes every element of an inline
    SVG through the page's HTML parser and CSS cascade, and an image's SVG
    through its own parser alone: the report's 30 figures typeset in 4 s
    as images against 9.5 s inline, on pages that look the same
    (docs/evidence.md, "The report's tail")."""
    import base64
    data = base64.b64encode(str(svg).encode("utf-8")).decode("ascii")
    return jinja2.utils.markupsafe.Markup(
        f'<img class="figure" alt="" src="data:image/svg+xml;base64,{data}">')


#: How :func:`environment`'s ``safe_svg`` filter puts a figure's SVG in the
#: page: inline (the HTML file: its text selectable, its ids linked) or as
#: an image (the page the PDF is typeset from, :func:`figure_image`).
FIGURE_FORMS = {"inline": jinja2.utils.markupsafe.Markup,
                "image": figure_image}


def environment(figures="inline"):
    """The templates' environment; ``figures``, a key of
    :data:`FIGURE_FORMS`."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        autoescape=jinja2.select_autoescape(["html", "j2"]),
        undefined=jinja2.StrictUndefined, trim_blocks=True,
        lstrip_blocks=True)
    env.filters["num"] = _number
    env.filters["md"] = inline_markdown
    env.filters["safe_svg"] = FIGURE_FORMS[figures]
    return env


def render_html(ctx, figures="inline"):
    """The report page as one HTML string (CSS inline, the SVG figures
    ``figures``: a key of :data:`FIGURE_FORMS`)."""
    return environment(figures).get_template("report.html.j2").render(**ctx)


def write_pdf(html, path):
    """Typeset ``html`` to the PDF ``path`` (atomically) with WeasyPrint."""
    import weasyprint
    with atomic_path(path) as tmp:
        weasyprint.HTML(string=html, base_url=str(TEMPLATES)).write_pdf(
            str(tmp))


def write_report(out_dir, results, stream=None, timings=None):
    """Write ``out_dir/report.html`` and ``out_dir/report.pdf``, each to a
    temporary name first and renamed when complete.

    Parameters
    ----------
    out_dir : path-like
        The folder ``reproduce`` writes to; its ``figures/`` must hold the
        SVG files that ``results["figures"]`` names.
    results : dict
        What ``reproduce`` wrote to ``results.json``.
    stream : file, optional
        Where to print a progress line per stage.
    timings : dict, optional
        What this run measured that ``results.json`` leaves out:
        ``measured_fit_s``, each measured-damper model's fit time (s).
    """
    out_dir = Path(out_dir)
    started = time.perf_counter()
    ctx = context(out_dir, results)
    ctx["timings"].update(timings or {})
    html = render_html(ctx)
    typeset = render_html(ctx, figures="image")
    with atomic_path(out_dir / "report.html") as tmp:
        tmp.write_text(html, encoding="utf-8")
    if stream:
        print(f"report: report.html in {time.perf_counter() - started:.1f} s",
              file=stream, flush=True)
    started = time.perf_counter()
    write_pdf(typeset, out_dir / "report.pdf")
    if stream:
        print(f"report: report.pdf in {time.perf_counter() - started:.1f} s",
              file=stream, flush=True)
    return out_dir / "report.html", out_dir / "report.pdf"


def report_lines(out_dir, results, timings):
    """:func:`write_report` into ``out_dir``; its progress lines (for a
    process of its own: ``mrdamper reproduce`` lays the report out in one,
    :func:`mrdamper.pipelines.reproduce.report_apart`)."""
    import io
    said = io.StringIO()
    write_report(Path(out_dir), results, stream=said, timings=timings)
    return said.getvalue().splitlines()
