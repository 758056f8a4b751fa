"""The one reader of python-control's internals: the layout it reads is
checked, and a changed layout fails with a message saying so."""

import re
from pathlib import Path
from types import SimpleNamespace

import control as ct
import numpy as np
import pytest

from mrdamper.diagrams.force_tracking import force_tracking_loop
from mrdamper.diagrams.recorded import recorded_damper
from mrdamper.engine import interconnects
from mrdamper.engine.interconnects import LayoutError, layout, resolve_params
from mrdamper.files.recordings import Recording
from mrdamper.engine.runs import DAMPERS, MODELS


def project_diagrams():
    t = np.linspace(0.0, 1.0, 11)
    recorded = recorded_damper(DAMPERS["bw"](), Recording(t, {
        "i": np.ones_like(t), "x": np.sin(t), "xdot": np.cos(t)}))
    return ([MODELS[m]() for m in MODELS]
            + [force_tracking_loop(DAMPERS[m](), w) for m in MODELS
               for w in ("sine", "square")] + [recorded])


def _levels(system):
    if interconnects.is_interconnect(system):
        yield system
        for sub in system.syslist:
            yield from _levels(sub)


@pytest.mark.parametrize("diagram", project_diagrams(), ids=lambda d: d.name)
def test_every_level_of_every_diagram_has_the_layout_read(diagram):
    for level in _levels(diagram):
        wiring = layout(level)
        assert [s for _, s in wiring.subsystems] == level.syslist
        assert [n for n, _ in wiring.subsystems] == [s.name
                                                     for s in level.syslist]


def test_parameters_resolve_as_python_control_passes_them():
    diagram = force_tracking_loop(DAMPERS["mbw"](), "square")
    passed = {"eta": 33.0, "gain_b": 0.01}
    diagram._update_params(passed)
    leaves = [s for level in _levels(diagram) for s in level.syslist
              if not interconnects.is_interconnect(s)]
    assert resolve_params(diagram, passed) == [
        leaf._current_params for leaf in leaves]


def fake(**changes):
    """An object laid out like a small interconnect, with ``changes``."""
    diagram = MODELS["bw"]()
    attributes = {name: getattr(diagram, name) for name in (
        "syslist", "syslist_index", "input_offset", "state_offset",
        "connect_map", "input_map", "output_map", "ninputs", "noutputs")}
    attributes.update(changes)
    return SimpleNamespace(**{k: v for k, v in attributes.items()
                              if v is not None})


@pytest.mark.parametrize("changes, words", [
    ({"connect_map": None}, "no attribute 'connect_map'"),
    ({"syslist_index": None}, "no attribute 'syslist_index'"),
    ({"output_map": np.zeros((2, 3))}, "output_map has shape (2, 3)"),
    ({"state_offset": [0, 0, 0, 0, 0, 0, 0]}, "state_offset is"),
    ({"syslist_index": {"x": 0}}, "does not number every subsystem"),
])
def test_a_changed_layout_fails_naming_what_changed(changes, words):
    with pytest.raises(LayoutError) as err:
        layout(fake(**changes))
    message = str(err.value)
    assert words in message
    assert f"python-control {ct.__version__}" in message
    assert f"{interconnects.TESTED_VERSION}.x" in message


def test_the_dependency_is_capped_at_the_tested_minor_version():
    root = Path(__file__).resolve().parents[1]
    text = (root / "pyproject.toml").read_text(encoding="utf-8")
    control = re.search(r'"(control[^"]*)"', text).group(1)
    major, minor = map(int, interconnects.TESTED_VERSION.split("."))
    assert f"<{major}.{minor + 1}" in control.replace(" ", ""), control
    assert ct.__version__.startswith(interconnects.TESTED_VERSION + ".")
