import sys
from pathlib import Path

# The tests import the project's packages from the checkout.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import json
import os
import subprocess

import pytest


#: ``reproduce --ride-duration`` in the tests: a short quarter-car study
#: (4 s of road C, a 10 s sweep), so that the suite does not run the
#: report's 100 s one; every test that runs ``reproduce`` passes
#: :data:`SHORT_STUDY`.
RIDE_DURATION_S = "4"
SHORT_STUDY = ("--ride-duration", RIDE_DURATION_S)



def shared_folder(tmp_path_factory):
    """A folder every worker process of the session sees (pytest-xdist's
    workers each have a base folder of their own, below one parent)."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


@pytest.fixture(scope="session")
def reproduced(tmp_path_factory):
    """One ``mrdamper reproduce`` run for the whole session, shared by the
    worker processes (the first to need it runs it, under a file lock),
    with the short quarter-car study (:data:`SHORT_STUDY`) on the default
    backend, the compiled one, as the README's first command runs it:
    (output folder, parsed results.json, the finished process)."""
    from filelock import FileLock
    folder = shared_folder(tmp_path_factory) / "reproduce"
    folder.mkdir(exist_ok=True)
    # the output alone in its parent folder (a test checks that reproduce
    # leaves nothing beside it), the lock and the process's record apart
    out, record = folder / "run" / "out", folder / "process.json"
    out.parent.mkdir(exist_ok=True)
    with FileLock(str(folder / "lock")):
        if not record.exists():
            done = subprocess.run(
                [sys.executable, "-m", "mrdamper.cli", "reproduce", "--out",
                 str(out), *SHORT_STUDY],
                capture_output=True, text=True, timeout=1800)
            record.write_text(json.dumps({"args": done.args,
                                          "returncode": done.returncode,
                                          "stdout": done.stdout,
                                          "stderr": done.stderr}))
    done = subprocess.CompletedProcess(**json.loads(record.read_text()))
    assert done.returncode == 0, done.stderr
    return out, json.loads((out / "results.json").read_text()), done
