"""Straight-line code of numbers, said once and printed many ways: the
schedule (:mod:`mrdamper.printing.schedule`) and the emitter that prints
it as Python, as numba-compiled Python or as C
(:mod:`mrdamper.printing.emitter`).

It sits below the blocks, which print their python-control wrappers with
it, and below the engine, which lowers a flattened diagram to a schedule
(:mod:`mrdamper.engine.schedules`); it imports nothing of the project.
"""
