"""Rerun traces of simulated runs: one ``.rrd`` file, opened with
``rerun FILE``, with a default blueprint of the thesis's figures.

Layout of the recording:

- ``/<scenario name>/<signal>``: every signal of every run, a scalar series
  against the timeline ``time`` (seconds), e.g. ``/table_4_1/current_3A/F``.
  Signals: ``F`` force (N), ``x`` displacement (m), ``xdot`` velocity (m/s),
  ``i`` commanded current (A), ``u`` filtered current (A), ``z`` hysteretic
  variable (-), ``y`` internal displacement (m), ``Fc`` desired force (N),
  each logged when the run has it.
- ``/<scenario name>/F_vs_<abscissa>``: the force against velocity
  (``xdot``) or displacement (``x``) as one 2D line strip in N and m/s or m,
  for the force-velocity and force-displacement views, and below it
  ``.../now``, the point of that curve at the time cursor.

Rerun has no x-y plot view, so the force-velocity and force-displacement
figures are 2D spatial views. Those draw the y axis downwards and with equal
scales; each ``F_vs_...`` entity therefore carries a transform that flips
the force axis up and scales it so that the loop fills a landscape view.
The logged points stay in SI units. The writers also stream to Rerun
viewers (``urls``, :mod:`mrdamper.reports.live`), with the file or without it.

The modules: :mod:`.layout` (a run to log, a view, the entity paths),
:mod:`.blueprint` (the tabs, the views' ranges, the about text),
:mod:`.views` (the views of a few runs, a ride, any response, the
thesis's figures, the quarter car), :mod:`.writer` (runs written whole)
and :mod:`.stream` (a run written as it proceeds).
"""
