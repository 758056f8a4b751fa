"""Force-tracking control of the MR damper, Figure 3.21.

Reading the picture::

    [desired force Fc, Fig 3.20] --Fc--> [controller, Eq 3.1] --i--> [damper] --F--+
                                               ^                       ^ x, xdot  |
                                               +-------- F ------------|----------+
                                                      [Sine Wave] -----+

The damper is one subsystem: the Bouc-Wen diagram of Fig 3.11 (without its
source) by default, or the modified model of Fig 3.19.
"""

import numpy as np
import control as ct

from blocks.control import force_tracking_controller
from blocks.sources import SIGN_MATCHING_PHASE, desired_force, sine_excitation
from diagrams import merge_params
from diagrams.models import DAMPERS
from mrdamper.thesis import (CURRENT_MAX_A, CURRENT_MIN_A,
                             DESIRED_FORCE_AMPLITUDE_N, EXCITATION, TRACKING)

#: Signals the loop exposes (the ``track`` CSV columns, after ``t``).
OUTPUTS = ["x", "xdot", "Fc", "F", "i", "u", "z", "force_error"]


def force_tracking_loop(waveform="sine", model="bw", params=None,
                        name="force_tracking"):
    """The closed loop of Fig 3.21 around the ``model`` damper.

    No inputs; outputs ``x``, ``xdot``, ``Fc``, ``F``, ``i``, ``u``, ``z``,
    ``force_error`` (Fc - G F) and ``y`` for the modified model. Parameters: the damper's Table 3.1
    column, the excitation's ``X`` and ``omega``, the desired force's
    ``Fc_amplitude``, ``Fc_period``, ``Fc_phase``, and the controller's
    ``gain_b``, ``gain_g``, ``i_min``, ``i_max``. Defaults: Section 4.3's
    gains for the waveform, 0 A and 5 A, a 950 N desired force with the
    excitation's period and the phase that keeps its sign on the velocity's
    (:data:`blocks.sources.SIGN_MATCHING_PHASE`).
    """
    damper = DAMPERS[model]()
    outputs = OUTPUTS + (["y"] if "y" in damper.output_labels else [])
    unused = [f"{damper.name}.{s}" for s in damper.output_labels
              if s not in outputs]
    period = 2 * np.pi / merge_params(params, EXCITATION)["omega"]
    defaults = {
        "Fc_amplitude": DESIRED_FORCE_AMPLITUDE_N, "Fc_period": period,
        "Fc_phase": SIGN_MATCHING_PHASE[waveform],
        "gain_b": TRACKING[waveform]["gain_b"],
        "gain_g": TRACKING[waveform]["gain_g"],
        "i_min": CURRENT_MIN_A, "i_max": CURRENT_MAX_A,
    }
    return ct.interconnect(
        [sine_excitation(), desired_force(waveform),
         force_tracking_controller(), damper],
        inplist=[], inputs=[], outlist=outputs, outputs=outputs,
        ignore_outputs=unused,
        params=merge_params(params, damper.params, EXCITATION, defaults),
        name=name)
