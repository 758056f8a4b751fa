"""Leaf blocks: one Simulink subsystem of the thesis each, as a
python-control ``NonlinearIOSystem`` with named signals.

Grouped by role, as Simulink's library groups them:

- :mod:`blocks.sources`: signals that depend on time only (the excitation).
- :mod:`blocks.dynamics`: blocks with states (current filter, hysteresis,
  internal displacement of the modified model).
- :mod:`blocks.static_maps`: memoryless maps (parameter scheduling, sums,
  force equations).

Blocks hold equations and no wiring; :mod:`diagrams` wires them.
"""
