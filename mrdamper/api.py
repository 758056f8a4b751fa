"""What ``import mrdamper`` offers a python-control user, for any system
or interconnect of their own: :func:`traces` (the response to Rerun) and
:func:`plot` (its signals against time). ``mrdamper`` loads this module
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
