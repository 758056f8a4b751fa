"""The fixed choices of a run that more than one layer names, named once
and light to import (``--help`` imports no numerical library)."""

#: How a recorded commanded current is played back between its samples:
#: held from each sample to the next (``"zoh"``, the default, as Simulink's
#: From Workspace without interpolation or a DAC holds a command), joined
#: linearly, or by the cubic spline the motion is played back by
#: (``"cubic"``: a command measured as an analog signal, as the records of
#: :mod:`mrdamper.constants.records` carry it, sampled at 3 kHz with its
#: switches' ringing; no restart at its samples, where a held command
#: makes one at each of its jumps)
#: (:func:`mrdamper.diagrams.recorded.driven_damper`).
CURRENT_HOLDS = ("zoh", "linear", "cubic")

#: How the velocity of a recorded motion that gives x only is derived
#: (:mod:`mrdamper.files.velocity`): the derivative of a smoothing spline
#: whose smoothing follows the recording's noise (the default), or of the
#: cubic spline through every sample (a clean record).
MOTION_FILTERS = ("smoothing", "interpolating")

#: The hold of a measured record's command (:data:`CURRENT_HOLDS`).
MEASURED_COMMAND_HOLD = "cubic"

#: The backends that integrate a run (:mod:`mrdamper.engine.backends`):
#: the compiled one first, the default wherever numba imports.
BACKENDS = ("compiled", "python")

#: The environment variable that may set the default backend, nothing
#: more: a backend passed explicitly always wins.
BACKEND_VARIABLE = "MRDAMPER_BACKEND"
