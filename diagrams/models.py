"""The damper diagrams by model key, as the command line names them."""

from diagrams.bouc_wen import bouc_wen_damper, bouc_wen_model
from diagrams.modified_bouc_wen import (modified_bouc_wen_damper,
                                        modified_bouc_wen_model)

#: Model key -> builder of the complete diagram (Fig 3.11, Fig 3.19).
MODELS = {"bw": bouc_wen_model, "mbw": modified_bouc_wen_model}

#: Model key -> builder of the damper alone (inputs i, x, xdot).
DAMPERS = {"bw": bouc_wen_damper, "mbw": modified_bouc_wen_damper}
