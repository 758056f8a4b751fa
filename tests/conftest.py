import sys
from pathlib import Path

# The tests import the project's packages from the checkout.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import json
import os
import subprocess
import sysconfig

import pytest

# The commands the tests start (``mrdamper``, ``rerun``) are the ones of the
# environment the tests run in: the README runs ``.venv/bin/python -m
# pytest`` without activating ``.venv``, so its scripts folder goes first.
os.environ["PATH"] = os.pathsep.join(
    [sysconfig.get_path("scripts"), os.environ.get("PATH", "")])


#: ``reproduce --ride-duration`` and ``--measured-models`` in the tests: a
#: short quarter-car study (4 s of road C, a 10 s sweep) and one quick
#: model fitted to the measured record (Bingham's), so that the suite does
#: not run the report's 100 s study and its eight fits (the network and
#: the review's models are checked by their own tests); every test that
#: runs ``reproduce`` passes :data:`SHORT_STUDY`.
RIDE_DURATION_S = "4"
SHORT_STUDY = ("--ride-duration", RIDE_DURATION_S, "--measured-models", "bingham")



def shared_folder(tmp_path_factory):
    """A folder every worker process of the session sees (pytest-xdist's
    workers each have a base folder of their own, below one parent)."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


#: The scenarios the session's ``reproduce --reference`` folder holds an
#: export of (made by ``simulate`` and ``track`` on the Python backend,
#: while reproduce runs the compiled one), and a file named after none.
REFERENCE_EXPORTS = {
    "table_4_1__current_2A.csv": ("simulate", "--current", "2", "--sdi-csv"),
    "tracking__sine.mat": ("track", "--waveform", "sine", "--mat"),
}
UNMATCHED_REFERENCE = "notes.txt"


def write_reference_folder(folder):
    """The exports of :data:`REFERENCE_EXPORTS` in ``folder``."""
    folder.mkdir()
    for name, (command, *options) in REFERENCE_EXPORTS.items():
        done = subprocess.run(
            [sys.executable, "-m", "mrdamper.cli", command, "--backend",
             "python", *options, str(folder / name)],
            capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr
    (folder / UNMATCHED_REFERENCE).write_text("not a reference\n")


def reproduce_command(out, references):
    """The session's ``reproduce``: the README's first command with the
    short study and a folder of references."""
    return [sys.executable, "-m", "mrdamper.cli", "reproduce", "--out",
            str(out), "--reference", str(references), *SHORT_STUDY]


def private_cache(folder):
    """The environment of a command whose ``$MRDAMPER_CACHE`` is
    ``folder/cache``: ``reproduce``'s cached sections its own (the tests
    neither read nor fill the user's), the compiled diagrams the user's
    (``native`` a link to them, so that nothing is compiled again)."""
    from mrdamper.engine.codegen import cache_directory
    root = Path(folder) / "cache"
    root.mkdir(parents=True, exist_ok=True)
    link = root / "native"
    if not link.is_symlink():
        native = cache_directory()
        native.mkdir(parents=True, exist_ok=True)
        link.symlink_to(native, target_is_directory=True)
    return {**os.environ, "MRDAMPER_CACHE": str(root)}


def session_folder(base):
    """The folder of the session's ``reproduce`` below ``base`` (a folder
    every worker sees, :func:`shared_folder`): its output alone in
    ``run/`` (a test checks that reproduce leaves nothing beside it), the
    lock, the process's record, the references and the cache beside it.
    Returns (folder, output folder, record)."""
    folder = Path(base) / "reproduce"
    folder.mkdir(exist_ok=True)
    out, record = folder / "run" / "out", folder / "process.json"
    out.parent.mkdir(exist_ok=True)
    return folder, out, record


def run_session_reproduce(base):
    """Run the session's ``reproduce`` (:func:`session_run`) unless a
    process of the session already has: under a file lock, so that it runs
    once whoever asks first (a test, or the process that
    :func:`start_session_reproduce` started). Returns (output folder, the
    finished process, its environment)."""
    from filelock import FileLock
    folder, out, record = session_folder(base)
    env = private_cache(folder)
    with FileLock(str(folder / "lock")):
        if not record.exists():
            write_reference_folder(folder / "references")
            done = subprocess.run(
                reproduce_command(out, folder / "references"),
                capture_output=True, text=True, timeout=1800, env=env)
            staged = record.with_suffix(".tmp")
            staged.write_text(json.dumps({"args": done.args,
                                          "returncode": done.returncode,
                                          "stdout": done.stdout,
                                          "stderr": done.stderr}))
            staged.replace(record)
    done = subprocess.CompletedProcess(**json.loads(record.read_text()))
    return out, done, env


def session_run(tmp_path_factory):
    """One ``mrdamper reproduce`` run for the whole session, shared by the
    worker processes (the first to need it runs it, under a file lock;
    :func:`start_session_reproduce` has usually started it already),
    with the short quarter-car study (:data:`SHORT_STUDY`) on the default
    backend, the compiled one, as the README's first command runs it,
    ``--reference`` a folder of exports (:func:`write_reference_folder`),
    and a section cache of the session's own (:func:`private_cache`,
    empty before it, so every section runs): (output folder, the finished
    process, its environment), however it ended."""
    return run_session_reproduce(shared_folder(tmp_path_factory))


#: The fixtures that read the session's ``reproduce``: a test that uses one
#: runs after every test that uses none (:func:`pytest_collection_modifyitems`).
SESSION_FIXTURES = {"reproduced", "session_cache", "reproduced_references"}

#: Test modules whose tests start ``reproduce`` runs of their own beside
#: reading the session's: the longest of the tests that wait for it, run
#: first among them, so that neither worker is left with one at the end.
LONG_AFTER_THE_SESSION = ("test_hardening.py", "test_sections.py")


def module_fixtures(item):
    """The names of the module-scoped fixtures ``item`` uses."""
    info = getattr(item, "_fixtureinfo", None)
    if info is None:
        return set()
    return {name for name, defs in info.name2fixturedefs.items()
            if defs and defs[-1].scope == "module"}


def pytest_collection_modifyitems(config, items):
    """The tests that need the session's ``reproduce`` after every other
    test, the longest of them (:data:`LONG_AFTER_THE_SESSION`) first: the
    run, started with the session (:func:`start_session_reproduce`), goes
    on beside the others, and no worker waits for it. The order is the
    same in every worker process, as pytest-xdist requires.

    The tests of a module that share a module-scoped fixture are one
    group for pytest-xdist (``--dist loadgroup``, pyproject.toml), so that
    one worker makes the fixture once; the tests that need the session's
    run are a group apart from the others of their module, so that a
    group taken early never waits for the run."""
    def rank(item):
        if not SESSION_FIXTURES & set(getattr(item, "fixturenames", ())):
            return 0
        return 1 if item.path.name in LONG_AFTER_THE_SESSION else 2
    items[:] = sorted(items, key=rank)      # stable: collection order kept
    for item in items:
        if module_fixtures(item):
            item.add_marker(pytest.mark.xdist_group(
                f"{item.path.stem}-{'after' if rank(item) else 'any'}"))


@pytest.fixture(scope="session", autouse=True)
def start_session_reproduce(tmp_path_factory, request):
    """Start the session's ``reproduce`` (:func:`run_session_reproduce`) in
    a process of its own as the session's first test starts, when a test
    of the session needs it: it runs while the other tests do, and has
    usually finished when the first test that reads it starts. Each worker
    process starts one; the second finds the run done or running (the
    lock) and only waits. At the session's end the process is waited
    for, since another worker may still read what it writes."""
    if not any(SESSION_FIXTURES & set(getattr(item, "fixturenames", ()))
               for item in request.session.items):
        yield None
        return
    base = shared_folder(tmp_path_factory)
    process = subprocess.Popen(
        [sys.executable, "-c",
         "import sys; sys.path.insert(0, sys.argv[1]); import conftest; "
         "conftest.run_session_reproduce(sys.argv[2])",
         str(Path(__file__).resolve().parent), str(base)],
        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL)
    yield process
    try:
        process.wait(timeout=1800)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


@pytest.fixture(scope="session")
def reproduced(tmp_path_factory):
    """The session's ``reproduce`` (:func:`session_run`), which must have
    succeeded: (output folder, parsed results.json, the finished
    process)."""
    out, done, _ = session_run(tmp_path_factory)
    assert done.returncode == 0, done.stderr
    return out, json.loads((out / "results.json").read_text()), done


@pytest.fixture(scope="session")
def session_cache(tmp_path_factory):
    """The environment whose section cache the session's ``reproduce``
    filled with what it finished (:func:`session_run`, which need not have
    succeeded: a section it did not finish runs again)."""
    return session_run(tmp_path_factory)[2]


@pytest.fixture(scope="session")
def reproduced_references(reproduced, tmp_path_factory):
    """The folder of references the session's reproduce compared with."""
    return shared_folder(tmp_path_factory) / "reproduce" / "references"
