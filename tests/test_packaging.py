"""What the project installs: the ``mrdamper`` package alone at the top
level, with the checkout's ``blocks/``, ``diagrams/`` and ``reports/``
folders inside it as ``mrdamper.blocks``, ``mrdamper.diagrams`` and
``mrdamper.reports`` (pyproject.toml's package-dir), and no package of
the checkout left out of the wheel."""

import json
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def setuptools_config():
    with open(ROOT / "pyproject.toml", "rb") as handle:
        return tomllib.load(handle)["tool"]["setuptools"]


def folder_of(package, package_dir):
    """The checkout folder a dotted package installs from."""
    for prefix in sorted(package_dir, key=len, reverse=True):
        if package == prefix or package.startswith(prefix + "."):
            rest = package[len(prefix):].lstrip(".").split(".")
            return ROOT / package_dir[prefix] / Path(*filter(None, rest))
    return ROOT / Path(*package.split("."))


def test_every_package_of_the_checkout_is_installed_under_mrdamper():
    config = setuptools_config()
    package_dir, listed = config["package-dir"], config["packages"]
    assert all(name == "mrdamper" or name.startswith("mrdamper.")
               for name in listed)
    assert {name.split(".")[0] for name in listed} == {"mrdamper"}
    # every listed package is a folder with an __init__.py ...
    for name in listed:
        assert (folder_of(name, package_dir) / "__init__.py").is_file(), name
    # ... and every package folder of the checkout is listed, so a new
    # subpackage is not silently left out of the wheel
    installed = {folder_of(name, package_dir).resolve() for name in listed}
    for top in ("mrdamper", "blocks", "diagrams", "reports"):
        for init in (ROOT / top).rglob("__init__.py"):
            assert init.parent.resolve() in installed, init.parent


def test_the_checkout_folders_import_only_inside_the_namespace(tmp_path):
    """From a folder other than the checkout (as a user's script runs),
    ``mrdamper.blocks`` is the checkout's ``blocks/``, and the bare names
    ``blocks``, ``diagrams`` and ``reports`` are not installed."""
    code = (
        "import json, importlib, importlib.util\n"
        "import mrdamper.blocks, mrdamper.diagrams.bouc_wen, "
        "mrdamper.reports.styles\n"
        "files = [mrdamper.blocks.__file__, "
        "mrdamper.diagrams.bouc_wen.__file__, "
        "mrdamper.reports.styles.__file__]\n"
        "bare = [n for n in ('blocks', 'diagrams', 'reports') "
        "if importlib.util.find_spec(n) is not None]\n"
        "print(json.dumps([files, bare]))\n")
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    files, bare = json.loads(done.stdout)
    assert bare == []
    assert [Path(f).resolve() for f in files] == [
        ROOT / "blocks" / "__init__.py", ROOT / "diagrams" / "bouc_wen.py",
        ROOT / "reports" / "styles.py"]
