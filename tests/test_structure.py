"""The structure of the code: the packages in layers, each importing only
from the layers below it (imports inside functions counted); no import
cycle between the project's modules; and no module longer than 600
lines."""

import ast
from pathlib import Path

import pytest

from mrdamper.engine.graphs import cycles as tarjan_cycles

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("blocks", "diagrams", "mrdamper", "reports")
#: The folders of the checkout that install inside the mrdamper namespace
#: (pyproject.toml's package-dir).
NAMESPACED = ("blocks", "diagrams", "reports")
LONG = 600


def modules():
    """Dotted name -> path of every module of the project's packages."""
    found = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            if package in NAMESPACED:
                parts = ("mrdamper",) + parts
            found[".".join(parts)] = path
    return found


def imports(path, known):
    """The project modules ``path`` imports, anywhere in it (functions
    included)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names = [f"{node.module}.{alias.name}" for alias in node.names]
            names.append(node.module)
        else:
            continue
        for name in names:
            # the longest prefix that is a project module
            parts = name.split(".")
            for k in range(len(parts), 0, -1):
                candidate = ".".join(parts[:k])
                if candidate in known:
                    found.add(candidate)
                    break
    return found


#: The layers, bottom first: a module may import modules of its own layer
#: and of the layers below it, never above. The printing of straight-line
#: code (``mrdamper.printing``) sits below the blocks, which print their
#: python-control wrappers with it, and the engine, which prints diagrams
#: with it. So ``mrdamper.blocks`` and
#: ``mrdamper.diagrams``
#: import nothing of ``mrdamper`` but the constants and the models'
#: descriptions (data, at the bottom: the constants read them), the
#: simulation engine
#: never imports the studies, the reports or the command line, nothing
#: but the command line imports the command line, and the benchmarks are
#: imported by nothing but their command.
LAYERS = ("mrdamper.models", "mrdamper.constants", "mrdamper.printing",
          "mrdamper.blocks",
          "mrdamper.diagrams", "mrdamper.engine",
          "mrdamper.files", "mrdamper.studies", "mrdamper.reports",
          "mrdamper.pipelines", "mrdamper.api", "mrdamper.bench",
          "mrdamper.cli")


def layer(name):
    """The index in :data:`LAYERS` of module ``name`` (the bare
    ``mrdamper`` package, which holds the version only, is at the
    bottom)."""
    if name == "mrdamper":
        return 0
    for index, prefix in enumerate(LAYERS):
        if name == prefix or name.startswith(prefix + "."):
            return index
    raise AssertionError(f"module {name} is in no layer of LAYERS")


def upward_imports(graph):
    """The imports ``(importer, imported)`` of ``graph`` that reach a
    higher layer."""
    return sorted((name, target) for name, targets in graph.items()
                  for target in targets if layer(target) > layer(name))


def test_every_import_goes_down_the_layers():
    known = modules()
    graph = {name: imports(path, known) - {name}
             for name, path in known.items()}
    assert upward_imports(graph) == []


def test_the_layer_check_sees_an_upward_import():
    assert upward_imports({"mrdamper.blocks.sources": {"mrdamper.engine.simulation"},
                           "mrdamper.cli": {"mrdamper.blocks.sources"},
                           "mrdamper.studies.sweep": {"mrdamper.cli.options"}}
                          ) == [("mrdamper.blocks.sources", "mrdamper.engine.simulation"),
                                ("mrdamper.studies.sweep", "mrdamper.cli.options")]


def test_only_the_bench_command_imports_the_benchmarks():
    known = modules()
    importers = sorted(name for name, path in known.items()
                       if not name.startswith("mrdamper.bench")
                       and any(m.startswith("mrdamper.bench")
                               for m in imports(path, known)))
    assert importers == ["mrdamper.cli.commands.bench"]


def cycles(graph):
    """Import cycles: the loops of the graph (the compiled path's own
    Tarjan search, which also finds a diagram's algebraic loops)."""
    return tarjan_cycles(sorted(graph), {k: sorted(v) for k, v in graph.items()})


def test_no_import_cycle():
    known = modules()
    graph = {name: imports(path, known) - {name}
             for name, path in known.items()}
    # A package's __init__ may import its own submodules, which Python
    # resolves; only cycles between modules of different packages, or
    # between sibling modules, count.
    for name in graph:
        graph[name] = {m for m in graph[name]
                       if not (name in known and m.startswith(name + "."))}
    assert cycles(graph) == []


def test_the_checker_sees_a_cycle():
    assert cycles({"a": {"b"}, "b": {"a"}, "c": set()}) == [["a", "b"]]


@pytest.mark.parametrize("name, path", sorted(modules().items()))
def test_no_module_is_longer_than_600_lines(name, path):
    """No exemption: the two that had one (numba's cache checking only the
    file of the function it caches) are split, the cache keyed by every
    module of the engine (mrdamper.engine.kernelcache)."""
    lines = len(path.read_text(encoding="utf-8").splitlines())
    assert lines <= LONG, f"{name} has {lines} lines; split it"


def private_imports(known):
    """``(importer, module, name)`` for every ``from M import _name`` of a
    project module ``M`` in the project's modules."""
    found = []
    for name, path in sorted(known.items()):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (isinstance(node, ast.ImportFrom) and not node.level
                    and node.module and node.module in known):
                found += [(name, node.module, alias.name)
                          for alias in node.names
                          if alias.name.startswith("_")
                          and not alias.name.startswith("__")]
    return found


def test_no_module_imports_another_modules_private_names():
    assert private_imports(modules()) == []


def test_the_private_import_check_sees_one(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("from mrdamper.engine.codegen import _generate\n")
    assert private_imports({"mrdamper.x": path,
                            "mrdamper.engine.codegen": path}) == [
        ("mrdamper.engine.codegen", "mrdamper.engine.codegen", "_generate"),
        ("mrdamper.x", "mrdamper.engine.codegen", "_generate")]
