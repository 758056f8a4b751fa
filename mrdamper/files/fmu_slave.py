"""The damper inside an FMU built by :func:`mrdamper.files.fmu.write_fmu`:
the FMI 2.0 co-simulation slave pythonfmu's binary loads into the host's
Python. It is copied into the FMU's ``resources/``, beside the damper's
specification (:data:`mrdamper.files.fmu.SPEC_FILE`: the model, its
parameters and units), and imports the project from the host's Python.

Inputs x (m), xdot (m/s) and i (the command, A or V) are held over each
communication step; ``doStep`` advances the damper's states by
:class:`mrdamper.engine.stepper.Stepper`. Outputs F (N), z and u are the
damper's at the current state under the inputs last set, so F feeds x,
xdot and i through, and at t = 0 is the initial output (the damper at
rest, z = 0, u = 0, under the initial inputs). Parameters are fixed: set
before initialisation, Table 3.1's values or the file's as start values.
"""

import json
from pathlib import Path

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class MRDamper(Fmi2Slave):
    """The Bouc-Wen (Fig 3.11) or modified Bouc-Wen (Fig 3.19) damper of
    the thesis, Eqs 2.1-2.8."""

    author = "mrdamper"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        spec = json.loads((Path(self.resources) / "damper.json").read_text())
        self.model = spec["model"]
        self.description = spec["description"]
        self.inputs = {name: 0.0 for name in spec["inputs"]}
        self.params = dict(spec["params"])
        self.stepper = None
        for name in spec["inputs"]:
            self._register(name, Fmi2Causality.input,
                           Fmi2Variability.continuous, self.inputs)
        for name in spec["params"]:
            self._register(name, Fmi2Causality.parameter,
                           Fmi2Variability.fixed, self.params)
        for name in spec["outputs"]:
            self.register_variable(Real(
                name, causality=Fmi2Causality.output,
                variability=Fmi2Variability.continuous,
                getter=lambda name=name: self._output(name)))

    def _register(self, name, causality, variability, values):
        """A variable held in ``values`` (the inputs or the parameters);
        a parameter set anew rebuilds the damper."""
        def setter(value):
            values[name] = float(value)
            if values is self.params:
                self.stepper = None
        self.register_variable(Real(name, causality=causality,
                                    variability=variability,
                                    getter=lambda: values[name],
                                    setter=setter))

    def _damper(self):
        if self.stepper is None:
            try:
                from mrdamper.engine.runs import DAMPERS
                from mrdamper.engine.stepper import Stepper
            except ImportError as err:
                raise ImportError(
                    f"this FMU runs mrdamper's damper in the host's Python, "
                    f"which cannot import it ({err}): install mrdamper into "
                    f"the Python the FMU loads (docs/fmu.md)") from err
            self.stepper = Stepper(DAMPERS[self.model](), self.params)
        return self.stepper

    def _input_vector(self, stepper):
        return [self.inputs[name] for name in stepper.system.input_labels]

    def _output(self, name):
        stepper = self._damper()
        values = stepper.outputs(self._input_vector(stepper))
        return float(values[list(stepper.system.output_labels).index(name)])

    def exit_initialization_mode(self):
        self._damper()

    def do_step(self, current_time, step_size):
        stepper = self._damper()
        stepper.advance(self._input_vector(stepper), step_size)
        return True
