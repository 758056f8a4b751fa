"""From a scenario to its diagram, and a run: the dispatch by the model and
waveform keys the command line and the scenarios name. The diagrams
themselves take their subsystems (:mod:`mrdamper.diagrams`); only here are keys
turned into builders."""

from functools import partial

from mrdamper.blocks.sources import sine_excitation
from mrdamper.diagrams.bouc_wen import bouc_wen_damper, bouc_wen_model
from mrdamper.diagrams.force_tracking import force_tracking_loop
from mrdamper.diagrams.modified_bouc_wen import (modified_bouc_wen_damper,
                                                 modified_bouc_wen_model)
from mrdamper.diagrams.recorded import driven_damper
from mrdamper.diagrams.reviewed import FORCE_MAPS, damper_builder
from mrdamper.constants.errors import InputError
from mrdamper.engine.simulation import prepare, simulate

#: Model key -> builder of the complete diagram (Fig 3.11, Fig 3.19).
MODELS = {"bw": bouc_wen_model, "mbw": modified_bouc_wen_model}

#: Model key -> builder of the damper alone (inputs i, x, xdot; and xddot
#: for the models that switch on the acceleration's sign): the two of the
#: thesis and those its Chapter 2 reviews (:mod:`mrdamper.diagrams.reviewed`),
#: each giving every signal it has (the CLI's columns, the figures and the
#: traces show them), where a user's default is F alone.
DAMPERS = {model: partial(builder, outputs="all") for model, builder in
           {"bw": bouc_wen_damper, "mbw": modified_bouc_wen_damper,
            **{model: damper_builder(model) for model in FORCE_MAPS}}.items()}


def diagram_for(model, waveform=None, excitation=None, current=None):
    """The complete diagram of a run: the open-loop damper model, or the
    force-tracking loop of Fig 3.21 around it when ``waveform`` is given.

    ``excitation`` (a :class:`mrdamper.files.inputs.Excitation`) replaces the
    Sine Wave; ``current`` (a :class:`mrdamper.files.inputs.Current`) drives
    the
    open-loop damper's current input.
    """
    if waveform is not None:
        if current is not None:
            raise ValueError("the force-tracking loop commands the current; "
                             "it takes no current profile")
        return force_tracking_loop(
            DAMPERS[model](), waveform,
            excitation=None if excitation is None else excitation.source())
    sources = [] if current is None else [current.source()]
    if excitation is None and model in MODELS:
        damper = MODELS[model]()
    elif excitation is None:
        # a model beside the thesis's two under the Sine Wave of Fig 3.11
        damper = DAMPERS[model]()
        if "xddot" in damper.input_labels:
            raise InputError(f"the {model} model switches on the "
                             f"acceleration, which the Sine Wave does not "
                             f"give: drive it by a motion (--motion)")
        sources.insert(0, sine_excitation())
    else:
        damper = DAMPERS[model]()
        sources.insert(0, excitation.source())
    return driven_damper(damper, *sources) if sources else damper


def scenario_diagram(scenario):
    """The diagram ``scenario`` names (model, waveform, inputs)."""
    return diagram_for(scenario.model, scenario.waveform,
                       scenario.excitation, scenario.current)


def run(scenario):
    """Simulate ``scenario`` on its diagram (a module-level function, so
    sweeps can send it to worker processes)."""
    return simulate(scenario_diagram(scenario), scenario)


def prepare_run(scenario):
    """:func:`mrdamper.engine.simulation.prepare` for ``scenario`` on its
    diagram (module-level, for worker processes)."""
    return prepare(scenario_diagram(scenario), scenario)
