"""A diagram advanced one communication step at a time, its inputs held
over each step: what a co-simulation master asks of a model (an FMU's
``doStep``, :mod:`mrdamper.files.fmu`).

The steps are integrated as :func:`mrdamper.engine.simulation.simulate`
integrates a run on the Python backend: SciPy's ``solve_ivp`` with the
run's solver (:data:`mrdamper.engine.simulation.DEFAULT_SOLVER` unless
given), every crossing the blocks declare located and restarted at, and
the same crossings' bookkeeping over the whole run, so a step ends where
``simulate`` would be at the same time under the same held inputs.
"""

from dataclasses import dataclass

import numpy as np

from mrdamper.constants.validation import validate_params
from mrdamper.engine.discontinuities import gather
from mrdamper.engine.fastpath import flatten
from mrdamper.engine.simulation import (DEFAULT_SOLVER, Solver, ZeroCrossings,
                                        pieces)


@dataclass(frozen=True)
class CommunicationStep:
    """[``start``, ``start + size``] as :func:`pieces` takes a scenario:
    its two ends the output times, its end the duration."""
    name: str
    start: float
    size: float
    solver: Solver

    @property
    def duration(self):
        return self.start + self.size

    def times(self):
        return np.array([self.start, self.start + self.size])


class Stepper:
    """``system`` (inputs held between steps, e.g. the damper of
    :func:`mrdamper.diagrams.bouc_wen.bouc_wen_damper`) from rest, stepped by
    :meth:`advance`; :meth:`outputs` are its outputs at the current state
    under the inputs given.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        A diagram whose blocks are time-invariant apart from its inputs.
    params : mapping, optional
        Overrides of the diagram's parameters, checked as a run's are.
    solver : Solver
    """

    def __init__(self, system, params=None, solver=DEFAULT_SOLVER):
        params = dict(params or {})
        validate_params({**system.params, **params})
        self.system, self.solver = system, solver
        compiled = flatten(system)
        self.bound = compiled.bind(params)
        found = gather(compiled, self.bound.params, 0.0)
        self.crossings = ZeroCrossings(
            self.bound.probe([c.combo for c in found.crossings]),
            [c.level for c in found.crossings],
            [c.describe() for c in found.crossings])
        self.time = 0.0
        self.state = np.zeros(system.nstates)

    def advance(self, inputs, size):
        """Integrate ``size`` seconds from the current time and state with
        ``inputs`` (one value per input, in ``system.input_labels``'s
        order) held; returns the new state.

        Raises
        ------
        mrdamper.engine.restarts.SimulationError
            If the solver fails or a crossing chatters.
        """
        if not size > 0.0:
            raise ValueError(f"a communication step must be longer than 0 s, "
                             f"got {size!r}")
        self.bound.set_inputs(inputs)
        step = CommunicationStep(f"{self.system.name} at t = {self.time:g} s",
                                 self.time, float(size), self.solver)
        last = None
        for times, states, _, _ in pieces(self.bound.rhs, self.state, step,
                                          (), self.crossings):
            if len(times):
                last = states[:, -1]
        self.time = step.duration
        self.state = np.array(last, dtype=float)
        return self.state

    def outputs(self, inputs):
        """The outputs (``system.output_labels``'s order) at the current
        time and state under ``inputs``."""
        return self.bound.output(self.time, self.state,
                                 np.asarray(inputs, dtype=float))
