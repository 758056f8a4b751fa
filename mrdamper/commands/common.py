"""What the subcommands share: output paths checked before anything runs,
the model keys, parameter files."""

import os
from pathlib import Path

from mrdamper.errors import CommandError
from mrdamper.thesis import TABLE_3_1

#: ``--csv -`` and the like: standard output.
STDOUT = "-"


def model_choices():
    """The model keys (``bw``, ``mbw``), without importing the diagrams."""
    return sorted(TABLE_3_1)


def check_output(option, path, folder=False, stdout=False):
    """Raise :class:`CommandError` unless ``path`` can be written as the
    output of ``option``: its folder exists and is a folder, and ``path``
    is not a folder (or, with ``folder``, not a file). ``-`` is standard
    output where ``stdout`` allows it. Nothing is created."""
    if path is None:
        return
    if path == STDOUT:
        if stdout:
            return
        raise CommandError(f"argument {option}: '-' (standard output) is not "
                           f"possible here; give a file name")
    target = Path(path)
    if str(path) == "":
        raise CommandError(f"argument {option}: empty path")
    if target.is_dir() and not folder:
        raise CommandError(f"argument {option}: {path} is a folder; expected "
                           f"a file name")
    if folder and target.exists() and not target.is_dir():
        raise CommandError(f"argument {option}: {path} is a file; expected "
                           f"a folder")
    parent = target.parent if str(target.parent) else Path(".")
    for above in [parent, *parent.parents]:
        if above.exists():
            if not above.is_dir():
                raise CommandError(f"argument {option}: {above} is a file, so "
                                   f"{path} cannot be written")
            break
    if not parent.is_dir():
        raise CommandError(f"argument {option}: folder {parent} does not "
                           f"exist (create it first)")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise CommandError(f"argument {option}: cannot write in folder "
                           f"{parent}")
