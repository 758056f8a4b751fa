"""One run written to a Rerun recording as it proceeds
(:class:`RunStream`: ``simulate --rrd``, ``track --rrd``, ``ride
--rrd``), chunk by chunk, with the pieces :mod:`.writer` logs a whole
run with."""

import numpy as np
import rerun as rr

from mrdamper.engine.simulation import signal_values
from mrdamper.reports import live
from mrdamper.reports.styles import PALETTE
from mrdamper.reports.traces.blueprint import about_text, blueprint
from mrdamper.reports.traces.layout import SIGNALS, Run, curve_path, xy_scale
from mrdamper.reports.traces.views import run_views
from mrdamper.reports.traces.writer import (log_axes, log_curve, log_series,
                                            scale_curve, staged)


class RunStream:
    """The traces of one run written as the run proceeds (``mrdamper
    simulate --rrd``, ``track --rrd``): each chunk's series, and each
    chunk's piece of the force-velocity and force-displacement curves as a
    line strip ``F_vs_xdot/part_NNNNN``; the views of
    :func:`write_run_traces`, whose bounds need the whole run, at the end.
    Memory does not grow with the run. Written to a temporary file and
    renamed when complete.

    Viewers (``urls``) get each chunk as it is logged (``path`` None: they
    alone), and from the second chunk on, the views of the first; ``lost``
    says why they missed part of the run (None if they did not).

    Use as ``with RunStream(path, name, title) as stream:
    stream.log(chunk)`` for each ``control.TimeResponseData`` chunk.
    """

    CURVES = ("xdot", "x")

    def __init__(self, path, name, title="mrdamper traces", views=None,
                 colours=None, urls=()):
        self.path, self.title = path, title
        self.urls = tuple(dict.fromkeys(urls))
        self.views = views or (lambda runs: run_views(runs, group="runs"))
        # one run: its filtered current beside the commanded one in the
        # colour a ride gives it (RIDE_COLOURS), unless told otherwise
        self.run = Run(name, name, None, PALETTE[0],
                       colours={"u": PALETTE[1]} if colours is None
                       else colours)
        self.extent = {"samples": 0, "end": 0.0}
        self.ranges = {}
        self.parts, self.last = 0, None
        self.lost = None

    def __enter__(self):
        self._staged = staged(self.path)
        tmp = self._staged.__enter__()
        try:
            self.rec = live.recording(tmp, self.urls)
        except BaseException as error:
            self._staged.__exit__(type(error), error, error.__traceback__)
            raise
        return self

    def log(self, response):
        """Log the next chunk of the run."""
        if self.parts == 1 and self.urls:
            # the first chunk's views, for viewers to show the run as it
            # streams (in the data's stream: before the final ones)
            self._log_views(make_default=False)
        run = Run(self.run.name, self.run.label, response, self.run.colour,
                  colours=self.run.colours)
        log_series(self.rec, run, None, first=self.parts == 0)
        for signal in SIGNALS:
            values = signal_values(response, signal)
            if values is not None and len(values):
                self.extent[signal] = max(self.extent.get(signal, 0.0),
                                          float(np.max(np.abs(values))))
                low, high = self.ranges.get(signal, (np.inf, -np.inf))
                self.ranges[signal] = (min(low, float(np.min(values))),
                                       max(high, float(np.max(values))))
        points = {a: np.column_stack([signal_values(response, a),
                                      signal_values(response, "F")])
                  for a in self.CURVES}
        for abscissa, chunk in points.items():
            joined = chunk if self.last is None else np.vstack(
                [self.last[abscissa], chunk])
            log_curve(self.rec, curve_path(self.run.name, abscissa), run,
                       abscissa, joined, np.concatenate(
                           [[self.last["t"]] if self.last else [],
                            response.time]), part=self.parts)
        self.last = {a: p[-1:] for a, p in points.items()}
        self.last["t"] = float(response.time[-1])
        self.extent["samples"] += len(response.time)
        self.extent["end"] = float(response.time[-1])
        self.parts += 1

    def _log_views(self, make_default):
        """The run so far's curve scales, about text and blueprint."""
        run = Run(self.run.name, self.run.label, None, self.run.colour,
                  dict(self.extent), self.run.colours, dict(self.ranges))
        views = self.views([run])
        for view in (v for v in views if v.abscissa != "t"):
            scale_curve(self.rec, curve_path(run.name, view.abscissa),
                         run, xy_scale([run], view))
            log_axes(self.rec, view, [run])
        self.rec.log("/about", rr.TextDocument(
            about_text(views, [run], self.title),
            media_type="text/markdown"), static=True, strict=True)
        self.rec.send_blueprint(blueprint(views, [run]),
                                make_default=make_default)

    def __exit__(self, kind, error, trace):
        try:
            if kind is None:
                self._log_views(make_default=True)
                self.lost = live.finish(self.rec, self.urls)
        finally:
            self.rec.disconnect()
            self._staged.__exit__(kind, error, trace)
        return False
