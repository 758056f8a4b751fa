"""README.md against the data it repeats: the "Known misprints" bullets and
the "Bad input" table are :mod:`mrdamper.studies.errata`, which the report shows,
and the report's errata entries come from that module alone, with no
README beside the package."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

from mrdamper.studies import errata
from reports.report import errata_context

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def _section(text, heading):
    """The body of the README's section whose heading starts with
    ``## heading``, up to the next ``## `` heading."""
    match = re.search(rf"^## {re.escape(heading)}[^\n]*\n(.*?)(?=^## |\Z)",
                      text, flags=re.S | re.M)
    assert match, f"README.md has no section '## {heading}'"
    return match.group(1)


def readme_bullets(text, heading):
    """The section's top-level bullets, each joined into one line."""
    bullets = []
    current = None
    for line in _section(text, heading).splitlines():
        if line.startswith("- "):
            current = [line[2:].strip()]
            bullets.append(current)
        elif not line.strip():
            current = None
        elif current is not None:
            current.append(line.strip())
    return [" ".join(parts) for parts in bullets]


def readme_table(text, heading):
    """The rows of the first table in the section (cell texts, markdown
    source), header row first, the ``| --- |`` rule dropped."""
    rows = []
    for line in _section(text, heading).splitlines():
        if line.startswith("|"):
            cells = tuple(c.strip()
                          for c in line.strip().strip("|").split(" | "))
            if not all(set(c) <= set("-: ") for c in cells):
                rows.append(cells)
        elif rows:
            break
    return rows


def test_readme_misprints_are_the_errata():
    bullets = readme_bullets(README.read_text(encoding="utf-8"),
                             "Known misprints")
    assert bullets, "README.md's 'Known misprints' section has no bullets"
    assert tuple(bullets) == errata.MISPRINTS, (
        "README.md's 'Known misprints' bullets differ from "
        "mrdamper/studies/errata.py's MISPRINTS: update whichever is out of date "
        "(the report shows MISPRINTS)")


def test_readme_bad_input_table_is_the_errata():
    rows = readme_table(README.read_text(encoding="utf-8"), "Bad input")
    assert rows, "README.md's 'Bad input' section has no table"
    assert rows[0] == errata.BAD_INPUT_HEADER, (
        "README.md's 'Bad input' table header differs from "
        "mrdamper/studies/errata.py's BAD_INPUT_HEADER: update whichever is out of "
        "date")
    assert tuple(rows[1:]) == errata.BAD_INPUT, (
        "README.md's 'Bad input' table rows differ from mrdamper/studies/errata.py's "
        "BAD_INPUT: update whichever is out of date (the report shows "
        "BAD_INPUT)")


def test_the_check_sees_an_edited_readme():
    """An edit to one cell or one bullet of the README is caught."""
    text = README.read_text(encoding="utf-8")
    edited = text.replace("`track --model lugre`", "`track --model spencer`")
    assert edited != text
    assert tuple(readme_table(edited, "Bad input")[1:]) != errata.BAD_INPUT
    edited = text.replace("they are stiffnesses", "they are dampings")
    assert edited != text
    assert tuple(readme_bullets(edited, "Known misprints")) != \
        errata.MISPRINTS


def test_errata_data_shape():
    assert errata.MISPRINTS and errata.BAD_INPUT
    assert all(isinstance(m, str) and "\n" not in m
               for m in errata.MISPRINTS)
    assert len(errata.BAD_INPUT_HEADER) == 2
    assert all(len(row) == 2 and all(isinstance(c, str) and c for c in row)
               for row in errata.BAD_INPUT)


def _expected_context():
    return {"misprints": list(errata.MISPRINTS),
            "bad_input": [list(errata.BAD_INPUT_HEADER)]
                         + [list(row) for row in errata.BAD_INPUT]}


def test_report_errata_context_is_the_errata():
    """What the template gets: misprints as lines, the bad-input table as
    rows of cells with the header row first."""
    ctx = errata_context()
    assert ctx["misprints"] and len(ctx["bad_input"]) > 1
    assert ctx == _expected_context()


def test_report_errata_context_without_a_readme(tmp_path):
    """The packages copied without README.md beside them (as installed)
    still give the report its misprints and bad-input table."""
    for package in ("blocks", "diagrams", "mrdamper", "reports"):
        shutil.copytree(ROOT / package, tmp_path / package,
                        ignore=shutil.ignore_patterns("__pycache__"))
    assert not (tmp_path / "README.md").exists()
    code = (
        "import json, sys; sys.path.insert(0, sys.argv[1]); "
        "import reports.report as r; "
        "print(json.dumps([r.__file__, r.errata_context()]))")
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path)],
                          cwd=tmp_path, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    module_file, ctx = json.loads(done.stdout)
    assert Path(module_file).resolve().is_relative_to(tmp_path.resolve())
    assert ctx == _expected_context()
