"""The fixed choices of a run that more than one layer names, named once
and light to import (``--help`` imports no numerical library)."""

#: How a recorded commanded current is played back between its samples:
#: held from each sample to the next (``"zoh"``, the default, as Simulink's
#: From Workspace without interpolation or a DAC holds a command), or
#: joined linearly (:func:`diagrams.recorded.driven_damper`).
CURRENT_HOLDS = ("zoh", "linear")

#: The backends that integrate a run (:mod:`mrdamper.engine.backends`):
#: the compiled one first, the default wherever numba imports.
BACKENDS = ("compiled", "python")

#: The environment variable that may set the default backend, nothing
#: more: a backend passed explicitly always wins.
BACKEND_VARIABLE = "MRDAMPER_BACKEND"
