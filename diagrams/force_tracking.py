"""Force-tracking control of the MR damper, Figure 3.21.

Reading the picture::

    [desired force Fc, Fig 3.20] --Fc--> [controller, Eq 3.1] --i--> [damper] --F--+
                                               ^                       ^ x, xdot  |
                                               +-------- F ------------|----------+
                                                      [Sine Wave] -----+

The damper is one subsystem, given by the caller: the Bouc-Wen diagram of
Fig 3.11 without its source
(:func:`mrdamper.diagrams.bouc_wen.bouc_wen_damper`), the
modified model of Fig 3.19, or any diagram with inputs ``i``, ``x``,
``xdot`` and output ``F``.
"""

import numpy as np
import control as ct

from mrdamper.blocks.control import force_tracking_controller
from mrdamper.blocks.sources import (SIGN_MATCHING_PHASE, desired_force,
                                     sine_excitation)
from mrdamper.diagrams import merge_params
from mrdamper.constants.thesis import (CURRENT_MAX_A, CURRENT_MIN_A,
                                       DESIRED_FORCE_AMPLITUDE_N, EXCITATION,
                                       TRACKING)

#: Signals the loop exposes (the ``track`` CSV columns, after ``t``).
OUTPUTS = ["x", "xdot", "Fc", "F", "i", "u", "z", "force_error"]


def loop_params(waveform, omega=EXCITATION["omega"], gain_b=None, gain_g=None,
                amplitude=DESIRED_FORCE_AMPLITUDE_N, period=None,
                i_min=CURRENT_MIN_A, i_max=CURRENT_MAX_A):
    """The parameters of the desired force and the controller: Section
    4.3's gains for the waveform (unless given), a 950 N desired force with
    the excitation's period 2 pi / omega (unless ``period`` is given) and
    the phase that keeps its sign on the velocity's
    (:data:`mrdamper.blocks.sources.SIGN_MATCHING_PHASE`), currents from 0 A to
    5 A.
    """
    gains = TRACKING[waveform]
    return {
        "Fc_amplitude": amplitude,
        "Fc_period": 2 * np.pi / omega if period is None else period,
        "Fc_phase": SIGN_MATCHING_PHASE[waveform],
        "gain_b": gains["gain_b"] if gain_b is None else gain_b,
        "gain_g": gains["gain_g"] if gain_g is None else gain_g,
        "i_min": i_min, "i_max": i_max,
    }


def force_tracking_loop(damper, waveform="sine", params=None,
                        excitation=None, name="force_tracking"):
    """The closed loop of Fig 3.21 around ``damper``.

    Parameters
    ----------
    damper : control.InterconnectedSystem
        Inputs ``i``, ``x``, ``xdot``; outputs ``F``, ``u``, ``z`` and
        possibly more (``y`` is exposed when it has one).
    waveform : str
        The desired force's, a key of
        :data:`mrdamper.blocks.sources.WAVEFORMS`.
    params : mapping, optional
        Overrides of the damper's parameters, the excitation's ``X`` and
        ``omega``, and :func:`loop_params`' (the defaults).
    excitation : control.NonlinearIOSystem, optional
        The source of ``x`` and ``xdot`` (any excitation or playback of
        :mod:`mrdamper.blocks.sources`); the Sine Wave by default.

    Returns
    -------
    control.InterconnectedSystem
        No inputs; outputs ``x``, ``xdot``, ``Fc``, ``F``, ``i``, ``u``,
        ``z`` (the Bouc-Wen models'), ``force_error`` (Fc - G F) and ``y``
        for the modified model.
    """
    # u, z and y where the damper gives them (a force map has no z or y;
    # a damper built with its default outputs gives F alone)
    outputs = [s for s in OUTPUTS
               if s not in ("u", "z") or s in damper.output_labels]
    outputs += ["y"] if "y" in damper.output_labels else []
    unused = [f"{damper.name}.{s}" for s in damper.output_labels
              if s not in outputs]
    # the Sine Wave's X and omega are the diagram's parameters; a given
    # excitation keeps its own
    sine = EXCITATION if excitation is None else {}
    omega = merge_params(params, EXCITATION)["omega"]
    return ct.interconnect(
        [excitation or sine_excitation(), desired_force(waveform),
         force_tracking_controller(), damper],
        inplist=[], inputs=[], outlist=outputs, outputs=outputs,
        ignore_outputs=unused,
        params=merge_params(params, damper.params, sine,
                            loop_params(waveform, omega)),
        name=name)
