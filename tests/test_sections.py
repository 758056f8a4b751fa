"""``reproduce``'s sections (:mod:`mrdamper.pipelines.sections`): the
digest of what each depends on, the cache, and the command run section
by section (``--only``), again with nothing changed, with a changed
option, and on a corrupt cached file. Every run has a section cache of
its own, the session's or a copy of the session's
(:func:`conftest.private_cache`), never the user's."""

import json
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import SHORT_STUDY, private_cache, shared_folder
from mrdamper.pipelines import sections
from mrdamper.pipelines.sections import SECTIONS

#: The entries of results.json each section gives.
ENTRIES = {"thesis": ("table_4_1", "tracking", "tuned", "forensics",
                      "convergence"),
           "identification": ("identification",),
           "quarter-car": ("quarter_car",),
           "measured": ("measured_damper",)}


def reproduce(out, env, *options):
    """``mrdamper reproduce --out OUT OPTIONS`` in ``env``."""
    out.parent.mkdir(parents=True, exist_ok=True)
    return subprocess.run([sys.executable, "-m", "mrdamper.cli", "reproduce",
                           "--out", str(out), *options], capture_output=True,
                          text=True, timeout=1800, env=env)


def said(done, state):
    """The sections the run's progress says are ``state`` (cached,
    running)."""
    return [line.split()[1].rstrip(":") for line in done.stderr.splitlines()
            if line.startswith("section ") and f": {state} (" in line]


# -- the digest ----------------------------------------------------------------

def test_a_changed_module_changes_the_digests_of_the_sections_that_run_it(
        tmp_path):
    known = sections.project_modules()
    before = {name: sections.digest(name, {}, known) for name in SECTIONS}
    # forensics runs in the thesis section alone; the report in none
    for module, touched in (("mrdamper.studies.forensics", {"thesis"}),
                            ("mrdamper.reports.report", set())):
        copy = tmp_path / f"{module}.py"
        copy.write_text(known[module].read_text() + "\n# changed\n")
        after = {name: sections.digest(name, {}, {**known, module: copy})
                 for name in SECTIONS}
        assert {n for n in SECTIONS if after[n] != before[n]} == touched


def test_a_changed_figure_module_draws_the_figures_again_alone(tmp_path):
    """The figures' digest follows the drawing code; the section's does
    not."""
    known = sections.project_modules()
    module = "mrdamper.reports.figures"
    copy = tmp_path / "figures.py"
    copy.write_text(known[module].read_text() + "\n# changed\n")
    changed = {**known, module: copy}
    assert sections.digest("thesis", {}, changed) == \
        sections.digest("thesis", {}, known)
    assert sections.figures_digest("thesis", "k", changed) != \
        sections.figures_digest("thesis", "k", known)
    assert sections.figures_digest("thesis", "k", known) != \
        sections.figures_digest("thesis", "other", known)


def test_the_closure_follows_an_import_inside_a_function(tmp_path):
    known = sections.project_modules()
    root = tmp_path / "root.py"
    root.write_text("def later():\n    from mrdamper.studies.roads import "
                    "MAX_SAMPLES\n")
    found = sections.closure(["root"], {**known, "root": root})
    assert {"mrdamper.studies.roads", "mrdamper.studies",
            "mrdamper"} <= found
    assert "mrdamper.studies.forensics" not in found


def test_the_registry_brings_every_model_and_block():
    known = sections.project_modules()
    found = sections.closure(SECTIONS["measured"], known)
    models = {m for m in known if m.startswith("mrdamper.models.")}
    blocks = {m for m in known if m.startswith("mrdamper.blocks.")}
    assert models and blocks and models | blocks <= found


def test_the_options_and_the_records_key_the_digest(tmp_path):
    known = sections.project_modules()
    assert sections.digest("measured", {"models": ["bingham"]}, known) != \
        sections.digest("measured", {"models": []}, known)
    files = sections.data_files(
        sections.closure(SECTIONS["measured"], known), known)
    assert any(name.endswith("ranran_50_converted.csv.gz") for name in files)


# -- the cache -----------------------------------------------------------------

@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MRDAMPER_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache" / "sections"


def test_a_stored_result_loads_as_it_was(cache, capsys):
    result = {"entries": {"x": [1.0, 0.1 + 0.2]}}
    sections.store("thesis", "k1", result)
    assert sections.load("thesis", "k1") == result
    assert sections.load("thesis", "k2") is None
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("content, problem", [
    (b"not a pickle", "cannot be read"),
    (pickle.dumps({"format": sections.CACHE_FORMAT + 1, "section": "thesis",
                   "digest": "k1", "result": {}}), "is from another version"),
], ids=["corrupt", "another-version"])
def test_a_bad_cached_file_is_one_warning_and_discarded(cache, capsys,
                                                        content, problem):
    sections.store("thesis", "k1", {"entries": {}})
    sections.path("thesis", "k1").write_bytes(content)
    assert sections.load("thesis", "k1") is None
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1
    assert "section thesis" in lines[0] and problem in lines[0]
    assert str(sections.path("thesis", "k1")) in lines[0]
    assert not sections.path("thesis", "k1").exists()


def test_the_cache_keeps_the_most_recent_results_of_a_section(cache):
    for k in range(sections.KEPT_PER_SECTION + 2):
        sections.store("thesis", f"k{k}", {"k": k})
    sections.store("measured", "m", {})
    kept = sorted(p.name for p in cache.glob("thesis-*.pickle"))
    assert len(kept) == sections.KEPT_PER_SECTION
    assert "thesis-k0.pickle" not in kept and "thesis-k4.pickle" in kept
    assert (cache / "measured-m.pickle").exists()


# -- bad input -----------------------------------------------------------------

def test_an_unknown_section_is_one_line_before_anything_runs(tmp_path):
    env = private_cache(tmp_path / "c")
    done = reproduce(tmp_path / "o" / "out", env, "--only", "thesis,chapter5")
    assert done.returncode == 2
    assert done.stderr == (
        "mrdamper reproduce: error: argument --only: chapter5: expected a "
        "comma list of the sections " + ", ".join(SECTIONS) + "\n")
    assert not (tmp_path / "o" / "out").exists()
    assert not (tmp_path / "c" / "cache" / "sections").exists()


def test_a_cache_that_cannot_be_written_is_one_line_before_anything_runs(
        tmp_path):
    blocked = tmp_path / "a-file"
    blocked.write_text("")
    env = {**private_cache(tmp_path / "c"), "MRDAMPER_CACHE": str(blocked)}
    done = reproduce(tmp_path / "o" / "out", env, "--only", "thesis")
    assert done.returncode == 2
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(
        "mrdamper reproduce: error: $MRDAMPER_CACHE: the cache folder "
        f"{blocked}/sections cannot be written")
    assert not (tmp_path / "o" / "out").exists()


# -- the command, section by section -------------------------------------------

def test_the_thesis_alone_is_a_report_of_chapter_4(tmp_path):
    """``--only thesis`` from an empty section cache: Chapter 4 and
    nothing of the other sections."""
    env = private_cache(tmp_path / "c")
    out = tmp_path / "o" / "out"
    done = reproduce(out, env, "--only", "thesis")
    assert done.returncode == 0, done.stderr
    assert said(done, "running") == ["thesis"]
    results = json.loads((out / "results.json").read_text())
    assert results["sections"] == ["thesis"]
    assert all(k in results for k in ENTRIES["thesis"])
    assert not any(k in results for name in ENTRIES if name != "thesis"
                   for k in ENTRIES[name])
    assert sorted(results["figures"]) == [f"4.{k}" for k in range(1, 10)]
    html = (out / "report.html").read_text()
    assert 'id="table-4-1"' in html and 'id="quarter-car"' not in html
    assert (out / "report.pdf").stat().st_size > 0


@pytest.mark.parametrize("section", [s for s in SECTIONS if s != "thesis"])
def test_a_section_alone(tmp_path, session_cache, section):
    """Each section on its own, with the session's options (taken from the
    session's cache when its run finished the section, run here when it
    did not: a failure names its section)."""
    out = tmp_path / "o" / "out"
    done = reproduce(out, session_cache, "--only", section, *SHORT_STUDY)
    assert done.returncode == 0, done.stderr
    results = json.loads((out / "results.json").read_text())
    assert results["sections"] == [section]
    assert all(k in results for k in ENTRIES[section])
    assert not any(k in results for name in ENTRIES if name != section
                   for k in ENTRIES[name])
    assert (out / "report.html").exists() and (out / "report.pdf").exists()


def test_a_rerun_with_nothing_changed_takes_every_section_from_the_cache(
        reproduced, reproduced_references, session_cache, tmp_path):
    first, _, _ = reproduced
    out = tmp_path / "o" / "out"
    done = reproduce(out, session_cache, "--reference",
                     str(reproduced_references), *SHORT_STUDY)
    assert done.returncode == 0, done.stderr
    assert said(done, "cached") == list(SECTIONS)
    assert said(done, "running") == []
    # no worker process started: no section's work was done again
    assert "workers: " not in done.stderr
    assert (out / "results.json").read_bytes() == \
        (first / "results.json").read_bytes()


#: The options of the changed-option run: the measured section without
#: fits where the session fitted bingham, identification as the session's.
CHANGED = ("--only", "identification,measured", "--measured-models", "none")


def copy_of_cache(env, folder):
    """The environment of a command whose section cache is a copy of the one
    ``env`` names, in ``folder`` (:func:`conftest.private_cache`): what it
    caches or spoils there is its own."""
    copy = private_cache(folder)
    shutil.copytree(Path(env["MRDAMPER_CACHE"]) / "sections",
                    Path(copy["MRDAMPER_CACHE"]) / "sections")
    return copy


@pytest.fixture(scope="session")
def changed_option(session_cache, tmp_path_factory):
    """``reproduce`` with :data:`CHANGED` on a copy of the session's cache,
    run once for the session (under a file lock: the tests that read it
    may run in either worker process): (the run's folder, the finished
    process, the cache's environment after it)."""
    from filelock import FileLock
    folder = shared_folder(tmp_path_factory) / "changed-option"
    folder.mkdir(exist_ok=True)
    record = folder / "process.json"
    with FileLock(str(folder / "lock")):
        if not record.exists():
            env = copy_of_cache(session_cache, folder)
            done = reproduce(folder / "o" / "out", env, *CHANGED)
            record.write_text(json.dumps({
                "args": done.args, "returncode": done.returncode,
                "stdout": done.stdout, "stderr": done.stderr}))
    done = subprocess.CompletedProcess(**json.loads(record.read_text()))
    return folder, done, private_cache(folder)


def test_a_changed_option_runs_its_section_again(changed_option):
    """``--measured-models none`` where the session fitted bingham: the
    section measured runs again, identification comes from the cache."""
    folder, done, _ = changed_option
    assert done.returncode == 0, done.stderr
    assert said(done, "cached") == ["identification"]
    assert said(done, "running") == ["measured"]
    rows = json.loads((folder / "o" / "out" / "results.json").read_text())[
        "measured_damper"]["rows"]
    assert {row["kind"] for row in rows} == {"anchor"}


def test_a_corrupt_cached_section_is_run_again_with_one_warning(
        changed_option, tmp_path):
    """The changed-option run's cached measured section, cut short in a
    copy of its cache: the same command runs that section again, with
    one warning naming the file, and writes the same results."""
    folder, first, first_env = changed_option
    assert first.returncode == 0, first.stderr
    (kept,) = [line.rsplit(" cached as ", 1)[1] for line in
               first.stderr.splitlines()
               if line.startswith("section measured: done, cached as ")]
    env = copy_of_cache(first_env, tmp_path / "c")
    cached = Path(env["MRDAMPER_CACHE"]) / "sections" / kept
    cached.write_bytes(cached.read_bytes()[:100])
    again = reproduce(tmp_path / "o" / "two", env, *CHANGED)
    assert again.returncode == 0, again.stderr
    warnings = [line for line in again.stderr.splitlines()
                if "warning" in line]
    assert len(warnings) == 1 and str(cached) in warnings[0]
    assert said(again, "running") == ["measured"]
    assert said(again, "cached") == ["identification"]
    assert (tmp_path / "o" / "two" / "results.json").read_bytes() == \
        (folder / "o" / "out" / "results.json").read_bytes()
