"""What ``import mrdamper`` offers a python-control user, for any system
or interconnect of their own: :func:`traces` (the response to Rerun),
:func:`plot` (its signals against time) and :func:`fmu` (the system as a
native FMU). ``mrdamper`` loads this module
on first use of one of its names, so ``import mrdamper`` stays light."""


def traces(response, path=None, *, name="run", units=None, spawn=False,
           connect=None):
    """Log every signal of ``response`` (a ``control.TimeResponseData``:
    every output, input and state, with its own name) to the Rerun file
    ``path`` and/or viewers: ``spawn=True`` starts one, ``connect`` is the
    URL of a running one. ``units`` (signal -> unit string) labels the
    user's signals; the project's own (F, x, xdot, i, u, z, ...) have
    theirs. Returns what was logged
    (:class:`mrdamper.reports.traces.layout.Traces`)."""
    from mrdamper.reports import live
    from mrdamper.reports.traces.writer import write_response_traces
    if path is None and not spawn and connect is None:
        raise ValueError("traces: give a path (a .rrd file), spawn=True or "
                         "connect=URL, or nothing is logged")
    urls = ([live.spawn()] if spawn else []) + (
        [live.check_url(connect)] if connect is not None else [])
    return write_response_traces(path, response, name=name, units=units,
                                 urls=urls)


def plot(response, signals=None, *, units=None, path=None):
    """The signals of ``response`` against time, an axes per unit
    (:func:`mrdamper.reports.figures.response_figure`); saved to ``path`` (its
    suffix the format, written whole or not at all) when given. Returns
    the matplotlib figure."""
    from mrdamper.reports.figures import response_figure, save_figure_as
    fig = response_figure(response, signals, units)
    if path is not None:
        save_figure_as(fig, path, close=False)
    return fig


def fmu(sys, path, params=None, *, inputs=None, outputs=None,
        platforms=None, extrapolate=()):
    """Write ``sys`` (a python-control interconnect of the project's
    blocks and diagrams, as :func:`mrdamper.simulate` compiles it) as a
    native FMI 2.0 FMU at ``path``: model exchange and co-simulation, its
    C sources and a binary for each of ``platforms`` (of linux64, win64,
    darwin64; all a toolchain here builds by default), no Python needed
    on the host. ``params`` set the parameters' start values; ``inputs``
    and ``outputs`` choose the FMU's (all by default); ``extrapolate``
    names the inputs a co-simulation step extrapolates from the host's
    last two values (those that move continuously), the others held.
    Returns the platforms built.

    Raises
    ------
    ValueError
        Before anything is written: a leaf that is not a block of
        :mod:`mrdamper.blocks` (it runs only in Python, or is the user's
        own ``StateSpace``/``NonlinearIOSystem``, not printed as C), a
        platform no toolchain here builds, a path that cannot be
        written.
    """
    from pathlib import Path
    from mrdamper.files.fmu_export import (check_platforms, check_writable,
                                           fmu_model, write_fmu)
    if not str(path).lower().endswith(".fmu"):
        raise ValueError(f"path: {path}: expected a file name ending in "
                         f".fmu")
    check_writable(path)
    platforms = check_platforms(platforms)
    model = fmu_model(sys, params, inputs, outputs,
                      name=Path(path).stem.replace("-", "_"))
    unknown = [s for s in extrapolate if s not in model.inputs]
    if unknown:
        raise ValueError(f"extrapolate: {unknown[0]!r} is not an input of "
                         f"the FMU ({', '.join(model.inputs)})")
    model.extrapolated = tuple(extrapolate)
    return write_fmu(path, model, platforms)
