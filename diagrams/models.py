"""The damper diagrams by model key, as the command line names them."""

from diagrams.bouc_wen import bouc_wen_damper, bouc_wen_model
from diagrams.modified_bouc_wen import (modified_bouc_wen_damper,
                                        modified_bouc_wen_model)

#: Model key -> builder of the complete diagram (Fig 3.11, Fig 3.19).
MODELS = {"bw": bouc_wen_model, "mbw": modified_bouc_wen_model}

#: Model key -> builder of the damper alone (inputs i, x, xdot).
DAMPERS = {"bw": bouc_wen_damper, "mbw": modified_bouc_wen_damper}


def diagram_for(model, waveform=None):
    """The complete diagram of a run: the open-loop damper model, or the
    force-tracking loop of Fig 3.21 around it when ``waveform`` is given."""
    if waveform is None:
        return MODELS[model]()
    from diagrams.force_tracking import force_tracking_loop
    return force_tracking_loop(waveform, model)
