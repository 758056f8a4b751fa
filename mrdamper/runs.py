"""From a scenario to its diagram, and a run: the dispatch by the model and
waveform keys the command line and the scenarios name. The diagrams
themselves take their subsystems (:mod:`diagrams`); only here are keys
turned into builders."""

from diagrams.bouc_wen import bouc_wen_damper, bouc_wen_model
from diagrams.force_tracking import force_tracking_loop
from diagrams.modified_bouc_wen import (modified_bouc_wen_damper,
                                        modified_bouc_wen_model)
from mrdamper.simulation import simulate

#: Model key -> builder of the complete diagram (Fig 3.11, Fig 3.19).
MODELS = {"bw": bouc_wen_model, "mbw": modified_bouc_wen_model}

#: Model key -> builder of the damper alone (inputs i, x, xdot).
DAMPERS = {"bw": bouc_wen_damper, "mbw": modified_bouc_wen_damper}


def diagram_for(model, waveform=None):
    """The complete diagram of a run: the open-loop damper model, or the
    force-tracking loop of Fig 3.21 around it when ``waveform`` is given."""
    if waveform is None:
        return MODELS[model]()
    return force_tracking_loop(DAMPERS[model](), waveform)


def run(scenario):
    """Simulate ``scenario`` on its diagram (a module-level function, so
    sweeps can send it to worker processes)."""
    return simulate(diagram_for(scenario.model, scenario.waveform), scenario)
