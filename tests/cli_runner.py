"""Run the ``mrdamper`` command line in a fresh process, as a user would."""

import subprocess
import sys


def mrdamper(*args, cwd=None, timeout=900):
    """``python -m mrdamper.cli ARGS``: the finished process, output text."""
    return subprocess.run([sys.executable, "-m", "mrdamper.cli", *args],
                          capture_output=True, text=True, cwd=cwd,
                          timeout=timeout)
