"""The Rerun recording opened in the real Rerun viewer, headless: Xvfb for
the window, Mesa's software Vulkan (lavapipe) for the rendering, and the
viewer's own ``--screenshot-to``. The screenshot, at 1600 x 1000, must
show the blueprint's plots: the first tab's views (Figs 4.1-4.3 of the
thesis), the force against time across the window's width on top, against
velocity and against displacement side by side below, each with both
runs' curves in the runs' colours, and the 2D views' own axes.

``.ci/setup`` installs ``xvfb``, ``xauth`` and ``mesa-vulkan-drivers``; the
test is skipped only where ``xvfb-run`` is missing.
"""

import os
import shutil
import subprocess

import numpy as np
import pytest
from PIL import Image

from mrdamper.studies import scenarios
from mrdamper.engine.runs import run
from mrdamper.reports.traces.views import thesis_views
from mrdamper.reports.traces.writer import write_traces

XVFB_RUN = shutil.which("xvfb-run")

pytestmark = pytest.mark.skipif(
    XVFB_RUN is None,
    reason="xvfb-run is missing (Debian package xvfb, see .ci/setup): the "
           "Rerun viewer needs an X display to take its screenshot")

#: The viewer's window, logical points (the screenshot may be at a higher
#: pixel density).
WINDOW = (1600, 1000)


def _close(image, colour, tolerance=40):
    """Pixels of ``image`` within ``tolerance`` (sum of channel differences)
    of ``colour``."""
    return np.abs(image - np.asarray(colour)).sum(axis=2) < tolerance


def _separators(image, top, bottom):
    """Columns drawn as one colour from ``top`` to ``bottom`` that is not the
    viewer's background: the edges of panels and views. Returns the centre
    of each run of such columns."""
    band = image[top:bottom]
    background = np.median(image.reshape(-1, 3), axis=0)
    columns = []
    for x in range(band.shape[1]):
        column = band[:, x]
        uniform = np.all(column == column[0], axis=1).mean() > 0.97
        dark = column[0].sum() < 300          # not the white time cursor
        if uniform and dark and np.abs(column[0] - background).sum() > 6:
            columns.append(x)
    runs, start = [], None
    for a, b in zip([None] + columns, columns + [None]):
        if start is None:
            start = b
        elif b is None or b != a + 1:
            runs.append((start + a) / 2)
            start = b
    return runs


@pytest.fixture(scope="module")
def screenshot(tmp_path_factory):
    """The viewer's screenshot of a recording of Figs 4.1-4.3's runs (BW and
    MBW at 0 A, 10 s) with the reproduction's blueprint."""
    work = tmp_path_factory.mktemp("viewer")
    responses = {s.name: run(s) for s in scenarios.BW_VS_MBW.values()}
    runs, views = thesis_views(responses)
    path = work / "traces.rrd"
    write_traces(path, runs, views)
    shot = work / "shot.png"
    home = work / "home"
    runtime = work / "runtime"
    for folder in (home, runtime):
        folder.mkdir(mode=0o700)
    env = {**os.environ, "HOME": str(home), "XDG_RUNTIME_DIR": str(runtime),
           "XDG_DATA_HOME": str(home / "data"),
           "XDG_CONFIG_HOME": str(home / "config")}
    done = subprocess.run(
        [XVFB_RUN, "-a", "-s", "-screen 0 2560x1600x24", "rerun",
         "--renderer", "vulkan", "--port", "auto", "--hide-welcome-screen",
         "--window-size", f"{WINDOW[0]}x{WINDOW[1]}",
         "--screenshot-to", str(shot), str(path)],
        capture_output=True, text=True, timeout=300, env=env, cwd=work)
    assert done.returncode == 0 and shot.exists(), done.stderr[-3000:]
    return np.asarray(Image.open(shot).convert("RGB"), dtype=int), runs


def test_viewer_screenshot_is_not_blank(screenshot):
    image, _ = screenshot
    assert image.shape[1] >= WINDOW[0] and image.shape[0] >= WINDOW[1]
    colours = np.unique(image.reshape(-1, 3), axis=0)
    assert len(colours) > 200, "the window is (nearly) one colour"
    background = np.median(image.reshape(-1, 3), axis=0)
    drawn = np.abs(image - background).sum(axis=2) > 30
    assert drawn.mean() > 0.03


def test_viewer_shows_each_view_of_the_first_tab_with_both_runs(screenshot):
    """The time plot has the window's width: both runs' curves span most
    of it in the top half. Below, the separators space out two equal
    views, each holding a curve of each run, in the run's colour, across a
    good part of its width, and its frame and tick labels in the axes'
    grey."""
    image, runs = screenshot
    height, width = image.shape[:2]
    top = image[int(0.08 * height):int(0.45 * height)]
    for r in runs:
        spread = _close(top, r.colour).any(axis=0).mean()
        assert spread > 0.8, (r.label, spread)
    low, high = int(0.55 * height), int(0.92 * height)
    edges = np.array(_separators(image, low, high))
    assert len(edges) >= 1, edges
    # the two 2D views share the width: a separator near its middle
    middle = edges[np.argmin(np.abs(edges - width / 2))]
    assert abs(middle - width / 2) < 0.05 * width, edges
    from mrdamper.reports.traces.writer import AXIS_COLOUR
    for left, right in ((0, middle), (middle, width)):
        area = image[low:high, int(left) + 2:int(right) - 2]
        for r in runs:
            curve = _close(area, r.colour)
            assert curve.sum() > 200, (r.label, left, right)
            spread = curve.any(axis=0).mean()
            assert spread > 0.3, (r.label, left, right, spread)
        assert _close(area, AXIS_COLOUR, 30).sum() > 500, (left, right)
