"""The sections of ``mrdamper reproduce`` and their cache.

``reproduce`` is four sections and the report built from them:

- ``thesis``: the thesis's Chapter 4 beside its numbers
  (:mod:`mrdamper.pipelines.thesis`);
- ``identification``: Section 3.5 at work
  (:mod:`mrdamper.studies.identification.study`);
- ``quarter-car``: the damper in a quarter car
  (:mod:`mrdamper.studies.ridestudy`), the measured damper in it as the
  section ``measured`` fitted it when that section is part of the run,
  else with its published parameters;
- ``measured``: every model against a real damper's measured records
  (:mod:`mrdamper.studies.measured`).

Each section is keyed by a digest (:func:`digest`) of everything its
result depends on: the source of every module of the project it runs (its
module, the project's modules it imports, transitively, imports inside
functions counted, with their packages' data files: the measured
records), its options, the versions of Python and of the numerical
packages (:data:`VERSIONED`), and the digests of the sections it takes
results from. Its result is kept in :func:`folder` (``sections/`` in the
cache root of the compiled diagrams, ``$MRDAMPER_CACHE``), one file per
section and digest; a run whose section has the same digest takes the
result from there (:func:`load`), and the report is built again from it.
"""

import ast
import hashlib
import importlib.util
import json
import os
import pickle
import platform
import sys
import tempfile
from importlib import metadata
from pathlib import Path

from mrdamper.files.staging import atomic_path

#: The sections in the order ``results.json`` holds them: name -> the
#: modules whose code the section runs (with all they import).
SECTIONS = {
    "thesis": ("mrdamper.pipelines.thesis",),
    "identification": ("mrdamper.studies.identification.study",),
    "quarter-car": ("mrdamper.studies.ridestudy",),
    "measured": ("mrdamper.studies.measured",),
}

#: The modules that draw each section's figures for the report from its
#: result: the figures are cached beside the result, under a digest of the
#: result's and of these modules' code (:func:`figures_digest`), so that
#: a rerun copies them and a change of a figure draws them again without
#: running the section.
FIGURES = {"thesis": ("mrdamper.reports.figures",),
           "quarter-car": ("mrdamper.reports.figures",),
           "measured": ("mrdamper.reports.validation",)}

#: Packages that import modules by name rather than by an import
#: statement (the models' registry loads every module of its package and
#: the blocks their descriptions name): a section that imports the package
#: depends on every module of these.
BY_NAME = {"mrdamper.models": ("mrdamper.models", "mrdamper.blocks")}

#: The packages whose versions key every section (their numbers are the
#: results' numbers).
VERSIONED = ("numpy", "scipy", "control", "numba", "llvmlite", "mrdamper")

#: The layout of a cached section's file; a file of another layout is
#: discarded with a warning and its section run again.
CACHE_FORMAT = 1

#: How many results (digests) of each section the cache keeps, the most
#: recently used.
KEPT_PER_SECTION = 3


def folder():
    """Where the sections' results are cached: ``sections/`` beside the
    compiled diagrams (:func:`mrdamper.engine.codegen.cache_directory`)."""
    from mrdamper.engine.codegen import cache_directory
    return cache_directory().parent / "sections"


def unwritable():
    """Why :func:`folder` cannot be written (one line), or None when it
    can: made if missing, and a file written in it and removed."""
    from mrdamper.engine.codegen import CACHE_VARIABLE
    where = folder()
    try:
        where.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".probe.", dir=where)
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        reason = err.strerror or type(err).__name__
        return (f"${CACHE_VARIABLE}: the cache folder {where} cannot be "
                f"written ({reason}); expected a folder reproduce may "
                f"write its cached sections to (set ${CACHE_VARIABLE} to "
                f"one)")
    return None


# -- what a section's code is ------------------------------------------------

def project_modules():
    """Dotted name -> source path of every module of the project
    (``mrdamper`` and the packages installed inside it: ``blocks``,
    ``diagrams``, ``reports``)."""
    found = {}
    for top in ("mrdamper", "mrdamper.blocks", "mrdamper.diagrams",
                "mrdamper.reports"):
        root = Path(importlib.util.find_spec(top)
                    .submodule_search_locations[0])
        for path in root.rglob("*.py"):
            parts = path.relative_to(root).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            name = ".".join((top,) + parts)
            found.setdefault(name, path)
    return found


def imported(path, known):
    """The modules of ``known`` that the source ``path`` imports anywhere
    in it (inside functions too), each as the longest dotted prefix that
    is one of them."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module \
                and not node.level:
            names = [f"{node.module}.{alias.name}" for alias in node.names]
        else:
            continue
        for name in names:
            parts = name.split(".")
            for k in range(len(parts), 0, -1):
                if ".".join(parts[:k]) in known:
                    found.add(".".join(parts[:k]))
                    break
    return found


def closure(roots, known):
    """The modules ``roots`` run: themselves, what they import,
    transitively, the packages above each, and every module of a package
    of :data:`BY_NAME` that one of them imports."""
    seen, todo = set(), list(roots)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        more = imported(known[name], known)
        parts = name.split(".")
        more |= {".".join(parts[:k]) for k in range(1, len(parts))}
        for package, packages in BY_NAME.items():
            if name == package:
                more |= {m for m in known for p in packages
                         if m == p or m.startswith(p + ".")}
        todo.extend(m for m in more if m in known and m not in seen)
    return seen


def data_files(modules, known):
    """The files beside the packages among ``modules`` that are no Python
    source (the measured records, templates), each package's own (below
    its folder, not in a sub-package's): relative name -> path."""
    found = {}
    for name in modules:
        path = known[name]
        if path.name != "__init__.py":
            continue
        for item in sorted(path.parent.rglob("*")):
            inner = item.relative_to(path.parent)
            if (not item.is_file() or item.suffix in (".py", ".pyc")
                    or "__pycache__" in inner.parts
                    or any((path.parent / Path(*inner.parts[:k])
                            / "__init__.py").exists()
                           for k in range(1, len(inner.parts)))):
                continue
            found[f"{name}/{inner.as_posix()}"] = item
    return found


def versions():
    """The installed version of each package of :data:`VERSIONED`, and
    Python's."""
    found = {"python": platform.python_version()}
    for name in VERSIONED:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = None
    return found


def digest(section, options, known=None, roots=None):
    """The SHA-256 (hex) that keys ``section``'s result: its name,
    ``options`` (JSON-able: its options and the digests of the sections
    it takes results from), :func:`versions`, and the bytes of every
    module it runs (:func:`closure` of ``roots``, by default its
    :data:`SECTIONS` entry) and of those modules' packages' data files
    (:func:`data_files`)."""
    known = known or project_modules()
    modules = closure(roots or SECTIONS[section], known)
    files = {name: known[name] for name in modules}
    files.update(data_files(modules, known))
    sha = hashlib.sha256(json.dumps(
        {"section": section, "options": options, "versions": versions()},
        sort_keys=True).encode("utf-8"))
    for name in sorted(files):
        sha.update(b"\0" + name.encode("utf-8") + b"\0")
        sha.update(files[name].read_bytes())
    return sha.hexdigest()


def figures_digest(section, key, known=None):
    """The digest that keys ``section``'s figures: its result's digest
    ``key`` and the code of the modules that draw them
    (:data:`FIGURES`)."""
    return digest(section, {"figures_of": key}, known, FIGURES[section])


# -- the cache ----------------------------------------------------------------

def path(section, key):
    """The file of ``section``'s result under the digest ``key``."""
    return folder() / f"{section}-{key}.pickle"


def load(section, key, stream=None):
    """``section``'s cached result under the digest ``key``, or None when
    there is none. A file that cannot be read, or that another layout or
    another section wrote, is named in one warning on ``stream``
    (standard error by default), removed, and None returned: the section
    runs again."""
    where = path(section, key)
    if not where.exists():
        return None
    try:
        with open(where, "rb") as cached:
            stored = pickle.load(cached)
    except Exception as err:  # noqa: BLE001 - any unreadable file
        problem = f"cannot be read ({type(err).__name__})"
    else:
        if (isinstance(stored, dict) and stored.get("format") == CACHE_FORMAT
                and stored.get("section") == section
                and stored.get("digest") == key and "result" in stored):
            os.utime(where)   # kept as recently used (:func:`store`)
            return stored["result"]
        found = stored.get("format") if isinstance(stored, dict) else None
        problem = (f"is from another version (format {found}, expected "
                   f"{CACHE_FORMAT})")
    print(f"reproduce: warning: the cached section {section} ({where}) "
          f"{problem}; discarded, running it again",
          file=stream or sys.stderr, flush=True)
    try:
        where.unlink()
    except OSError:
        pass
    return None


def store(section, key, result):
    """Keep ``section``'s ``result`` under the digest ``key`` (written to
    a temporary file and renamed), and remove the section's results
    beyond the :data:`KEPT_PER_SECTION` most recently used. Returns the
    file."""
    where = path(section, key)
    with atomic_path(where) as tmp:
        with open(tmp, "wb") as out:
            pickle.dump({"format": CACHE_FORMAT, "section": section,
                         "digest": key, "result": result}, out,
                        protocol=pickle.HIGHEST_PROTOCOL)
    older = sorted(folder().glob(f"{section}-*.pickle"),
                   key=lambda p: p.stat().st_mtime, reverse=True)
    for stale in older[KEPT_PER_SECTION:]:
        try:
            stale.unlink()
        except OSError:
            pass
    return where
