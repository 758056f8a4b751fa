"""README.md and the reference pages in docs/, against what they describe:
the misprints (docs/errata.md) and the bad-input table (docs/bad-input.md)
are :mod:`mrdamper.studies.errata`, which the report shows, and the report's
errata entries come from that module alone, with no README or docs beside
the package; every option of every subcommand's parser is on
docs/options.md; the README is short, links every page, and every
relative link of the README and the pages resolves."""

import argparse
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from documented import first_table
from mrdamper.studies import errata
from mrdamper.cli import build_parser
from mrdamper.reports.report import errata_context

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"

#: The reference pages, each linked from the README.
PAGES = ("options.md", "bad-input.md", "conventions.md", "errata.md",
         "simulink.md", "fmu.md", "quarter-car.md", "characterisation.md",
         "compiled-backend.md", "measured-damper.md", "evidence.md", "traces-and-report.md",
         "python-api.md", "structures.md", "layout.md", "README.md")

#: The README's set-up commands, verbatim (``.ci/run`` runs the second).
SETUP_COMMANDS = (
    "bash .ci/setup && .venv/bin/mrdamper reproduce",
    "bash .ci/setup && .venv/bin/python -m pytest -q",
)

README_MAX_LINES = 250


def page(name):
    return (DOCS / name).read_text(encoding="utf-8")


def _section(text, heading, level=2):
    """The body of the section whose heading starts with ``## heading``
    (``level`` hashes), up to the next heading of that level or higher."""
    hashes = "#" * level
    match = re.search(
        rf"^{hashes} {re.escape(heading)}[^\n]*\n(.*?)(?=^#{{1,{level}}} |\Z)",
        text, flags=re.S | re.M)
    assert match, f"no section '{hashes} {heading}'"
    return match.group(1)


def bullets(text):
    """The top-level bullets of ``text``, each joined into one line."""
    found = []
    current = None
    for line in text.splitlines():
        if line.startswith("- "):
            current = [line[2:].strip()]
            found.append(current)
        elif not line.strip():
            current = None
        elif current is not None:
            current.append(line.strip())
    return [" ".join(parts) for parts in found]


def misprints(text):
    return bullets(_section(text, "Known misprints"))


def test_misprints_are_the_errata():
    found = misprints(page("errata.md"))
    assert found, "docs/errata.md's 'Known misprints' section has no bullets"
    assert tuple(found) == errata.MISPRINTS, (
        "docs/errata.md's 'Known misprints' bullets differ from "
        "mrdamper/studies/errata.py's MISPRINTS: update whichever is out of date "
        "(the report shows MISPRINTS)")


def test_bad_input_table_is_a_table_of_one_line_answers():
    """docs/bad-input.md's table: two columns, input and answer, most
    answers quoting their message."""
    rows = first_table(page("bad-input.md"))
    assert rows and rows[0] == ("input", "answer (exit 2)"), rows[:1]
    assert len(rows) > 20
    for row in rows[1:]:
        assert len(row) == 2 and all(row), row
    quoting = sum(row[1].count("`") >= 2 for row in rows[1:])
    assert quoting >= 0.9 * (len(rows) - 1), quoting


def test_the_check_sees_an_edited_page():
    """An edit to one misprint bullet is caught."""
    text = page("errata.md")
    edited = text.replace("they are stiffnesses", "they are dampings")
    assert edited != text
    assert tuple(misprints(edited)) != errata.MISPRINTS


def test_errata_data_shape():
    assert errata.MISPRINTS
    assert all(isinstance(m, str) and "\n" not in m
               for m in errata.MISPRINTS)


def test_report_errata_context_without_a_readme(tmp_path):
    """The packages copied without README.md or docs/ beside them (as
    installed) give the report the same errata as the checkout does:
    the misprints of :mod:`mrdamper.studies.errata`."""
    shutil.copytree(ROOT / "mrdamper", tmp_path / "mrdamper",
                    ignore=shutil.ignore_patterns("__pycache__"))
    for package in ("blocks", "diagrams", "reports"):
        shutil.copytree(ROOT / package, tmp_path / "mrdamper" / package,
                        ignore=shutil.ignore_patterns("__pycache__"))
    assert not (tmp_path / "README.md").exists()
    assert not (tmp_path / "docs").exists()
    code = (
        "import json, sys; sys.path.insert(0, sys.argv[1]); "
        "import mrdamper.reports.report as r; "
        "print(json.dumps([r.__file__, r.errata_context()]))")
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path)],
                          cwd=tmp_path, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    module_file, ctx = json.loads(done.stdout)
    assert Path(module_file).resolve().is_relative_to(tmp_path.resolve())
    assert ctx["misprints"] == list(errata.MISPRINTS)
    assert ctx == json.loads(json.dumps(errata_context()))


# --- the README ------------------------------------------------------------


def test_readme_is_short():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= README_MAX_LINES, (
        f"README.md has {len(lines)} lines, more than {README_MAX_LINES}: "
        f"move reference to a page in docs/")


def test_readme_keeps_the_setup_commands():
    lines = [line.strip() for line in
             README.read_text(encoding="utf-8").splitlines()]
    for command in SETUP_COMMANDS:
        assert command in lines, f"README.md lost the line {command!r}"
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert SETUP_COMMANDS[1] in ci, ".ci/run no longer runs the README's " \
                                    "test command"


def test_every_page_exists_and_is_linked_from_the_readme():
    targets = {target.split("#")[0] for target in links(README)}
    for name in PAGES:
        assert (DOCS / name).is_file(), f"docs/{name} is missing"
        assert f"docs/{name}" in targets, \
            f"README.md does not link docs/{name}"


def subcommands():
    """Subcommand name -> its argparse parser, from the real parser."""
    parser = build_parser()
    (sub,) = [a for a in parser._actions
              if isinstance(a, argparse._SubParsersAction)]
    return dict(sub.choices)


def test_readme_names_every_command():
    text = README.read_text(encoding="utf-8")
    for name in subcommands():
        assert re.search(rf"`mrdamper {name}\b", text), \
            f"README.md's table of commands does not name {name}"


# --- docs/options.md ---------------------------------------------------------


def options(parser):
    """Every option string of a subcommand's parser, but help's."""
    return sorted({s for s, action in parser._option_string_actions.items()
                   if not isinstance(action, argparse._HelpAction)})


def undocumented(text, name, parser):
    """The options of subcommand ``name`` that its ``## name`` section of
    docs/options.md does not name (as a whole option, not a prefix)."""
    section = _section(text, name)
    return [opt for opt in options(parser)
            if not re.search(rf"(?<![\w-]){re.escape(opt)}(?![\w-])",
                             section)]


@pytest.mark.parametrize("name", sorted(subcommands()))
def test_every_option_is_on_the_options_page(name):
    parser = subcommands()[name]
    assert options(parser), name
    missing = undocumented(page("options.md"), name, parser)
    assert not missing, (f"docs/options.md's section '## {name}' does not "
                         f"describe {', '.join(missing)}")


def test_the_options_check_sees_a_missing_option():
    """An option dropped from its section, or named only as the prefix of a
    longer one, is caught."""
    text = page("options.md")
    parser = subcommands()["simulate"]
    section = _section(text, "simulate")
    edited = text.replace(section, section.replace("--current-profile",
                                                   "--current-recording"))
    assert "--current-profile" in undocumented(edited, "simulate", parser)
    edited = text.replace(section, section.replace("--current ", "--amps "))
    assert "--current" in undocumented(edited, "simulate", parser)


def test_help_is_on_the_options_page():
    assert "--help" in page("options.md")


# --- links -------------------------------------------------------------------


def _without_fences(text):
    """``text`` without its fenced code blocks."""
    return re.sub(r"^(```|~~~).*?^\1", "", text, flags=re.S | re.M)


def _prose(text):
    """``text`` without fenced code blocks and inline code spans."""
    return re.sub(r"`[^`\n]*`", "", _without_fences(text))


def links(path):
    """The link targets of a markdown file ([text](target) and images)."""
    return re.findall(r"\[[^\]\n]*\]\(([^)\s]+)\)",
                      _prose(path.read_text(encoding="utf-8")))


def anchors(path):
    """GitHub's anchors of a markdown file's headings."""
    found, seen = set(), {}
    for heading in re.findall(r"^#{1,6} (.+)$",
                              _without_fences(path.read_text("utf-8")),
                              flags=re.M):
        slug = re.sub(r"[^\w\- ]", "", heading.strip().lower())
        slug = slug.replace(" ", "-")
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        found.add(slug if n == 0 else f"{slug}-{n}")
    return found


def broken_links(path):
    """The relative links of ``path`` whose file, or heading, is missing."""
    broken = []
    for target in links(path):
        if re.match(r"[a-z][a-z0-9+.-]*:", target):       # http:, mailto:
            continue
        file, _, anchor = target.partition("#")
        linked = (path.parent / file).resolve() if file else path
        if not linked.exists():
            broken.append(target)
        elif anchor and linked.suffix == ".md" and \
                anchor not in anchors(linked):
            broken.append(target)
    return broken


def markdown_files():
    return [README, *sorted(DOCS.glob("*.md"))]


@pytest.mark.parametrize("path", markdown_files(),
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(path):
    broken = broken_links(path)
    assert not broken, f"{path.relative_to(ROOT)}: broken links {broken}"


def test_the_link_check_sees_a_broken_link(tmp_path):
    (tmp_path / "there.md").write_text("# A heading\n", encoding="utf-8")
    page_ = tmp_path / "page.md"
    page_.write_text(
        "[ok](there.md) [ok](there.md#a-heading) [web](https://example.com)\n"
        "[gone](missing.md) [no heading](there.md#another) "
        "`[code](not-a-link.md)`\n", encoding="utf-8")
    assert broken_links(page_) == ["missing.md", "there.md#another"]


# --- pointers from the code ----------------------------------------------------


def section_pointers(text):
    """The (page, section) pairs a text names as ``docs/PAGE.md, section
    "NAME"`` (across line breaks)."""
    flat = re.sub(r"\s+", " ", text)
    return re.findall(r"docs/([\w-]+\.md), section \"([^\"]+)\"", flat)


def test_the_code_points_at_sections_that_exist():
    """A module that says where its evidence is names a page and a heading
    that exist."""
    pointers = [(path, page_name, heading)
                for package in ("blocks", "diagrams", "mrdamper", "reports")
                for path in sorted((ROOT / package).rglob("*.py"))
                for page_name, heading in
                section_pointers(path.read_text(encoding="utf-8"))]
    assert len(pointers) >= 3
    for path, page_name, heading in pointers:
        headings = re.findall(r"^#{1,6} (.+)$",
                              _without_fences(page(page_name)), flags=re.M)
        assert heading in [h.strip() for h in headings], (
            f"{path.relative_to(ROOT)} points at docs/{page_name}, section "
            f"'{heading}', which is not a heading there")


def test_the_pointer_check_reads_a_wrapped_pointer():
    assert section_pointers('see docs/evidence.md, section "The\n    compiled '
                            'integrator".') == [("evidence.md",
                                                 "The compiled integrator")]
