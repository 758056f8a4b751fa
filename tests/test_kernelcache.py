"""numba's disk cache of the engine's kernels keyed by every module they
compile from (mrdamper.engine.kernelcache): a cached kernel whose helper
lives in another module of its folder is recompiled when only the helper
changes, where numba's own stamp (the kernel's file alone) would load the
stale machine code."""

import subprocess
import sys
import textwrap

from mrdamper.engine import integrator, kernelcache, stepping
from mrdamper.studies import stepkernel

RUN = textwrap.dedent("""
    import sys
    from pathlib import Path
    folder = Path(sys.argv[1])
    sys.path.insert(0, str(folder))
    import mrdamper.engine.kernelcache as kc
    if sys.argv[2] == "keyed":
        kc.FOLDERS.append(folder)
    import caller
    print(caller.twice(1.0))
""")

CALLER = textwrap.dedent("""
    import numba
    from helper import step

    @numba.njit(cache=True)
    def twice(v):
        return 2.0 * step(v)
""")


def run(folder, mode):
    done = subprocess.run([sys.executable, "-c", RUN, str(folder), mode],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return float(done.stdout.split()[-1])


def edited_helper(folder, mode):
    """The kernel's result before and after an edit of its helper's file
    alone (the caller's file untouched), each in a fresh process."""
    (folder / "caller.py").write_text(CALLER)
    (folder / "helper.py").write_text(
        "import numba\n\n@numba.njit(cache=True)\ndef step(v):\n"
        "    return v + 1.0\n")
    first = run(folder, mode)
    (folder / "helper.py").write_text(
        "import numba\n\n@numba.njit(cache=True)\ndef step(v):\n"
        "    return v + 10.0\n")
    return first, run(folder, mode)


def test_an_edited_helper_recompiles_the_kernel_that_calls_it(tmp_path):
    keyed = tmp_path / "keyed"
    keyed.mkdir()
    assert edited_helper(keyed, "keyed") == (4.0, 22.0)


def test_numbas_own_stamp_would_load_the_stale_kernel(tmp_path):
    """The reason for the locator, shown: without it the edit is not
    seen (if this ever fails, numba mended it and the locator can go)."""
    plain = tmp_path / "plain"
    plain.mkdir()
    assert edited_helper(plain, "plain") == (4.0, 4.0)


def test_the_engines_kernels_take_the_keyed_locator():
    for dispatcher in (integrator.solve_segment,
                       integrator.solve_observed_segment,
                       stepping.explicit_attempt, stepkernel.observe_step):
        locator = dispatcher._cache._impl.locator
        assert isinstance(locator, kernelcache.LOCATORS), dispatcher
        assert locator.get_source_stamp()[1] == kernelcache.kernel_digest()


def test_processes_compiling_one_kernel_at_once_compile_it_once(tmp_path):
    """``compiled_alone`` in two processes released together on an empty
    cache: one compiles the kernel, the other waits on its lock and loads
    it from numba's disk cache (a cache hit; without the lock, none)."""
    from together import cache_hits_of_two_at_once
    # long enough to compile (about a second) that the two overlap
    body = "".join(f"    s = s * 0.5 + math.sin(v * {k} + s)\n"
                   for k in range(400))
    (tmp_path / "lazy.py").write_text(
        "import math\nimport numba\n\n@numba.njit(cache=True)\n"
        "def step(v):\n    s = 0.0\n" + body + "    return s\n")
    assert cache_hits_of_two_at_once(
        f"import sys\nsys.path.insert(0, {str(tmp_path)!r})\n"
        "from numba import types\n"
        "from mrdamper.engine.kernelcache import compiled_alone\n"
        "import lazy",
        "compiled_alone(lazy.step, types.float64(types.float64))") == [0, 1]


def test_the_step_observers_are_closed_to_other_signatures():
    """Compiled for the integrator's kernel type alone at import, as a
    signature given to ``numba.njit`` makes them."""
    from mrdamper.studies import forensics, screening
    for dispatcher in (stepkernel.observe_step, screening.screen_step,
                       forensics._keep_step_end):
        assert list(dispatcher.overloads) == [tuple(integrator.KERNEL.args)]
        assert not dispatcher._can_compile
