"""The thesis's Chapter 4 runs, as data.

Each scenario names the damper model, the inputs, the excitation, the
duration and the solver; the same objects feed the tests, the traces and the
reports.
"""

from mrdamper.engine.simulation import Scenario
from mrdamper.constants.thesis import APPENDIX_TRIALS, TABLE_4_1_PEAK_N, TRACKING
from mrdamper.studies.tracking import tracking_scenario, trial_scenarios

#: Figs 4.1-4.3: Bouc-Wen against modified Bouc-Wen at 0 A, x = sin(t) m.
BW_VS_MBW = {
    "bw": Scenario("bw_vs_mbw/bw", model="bw", inputs={"i": 0.0}),
    "mbw": Scenario("bw_vs_mbw/mbw", model="mbw", inputs={"i": 0.0}),
}

#: Figs 4.4-4.6 and Table 4.1: the Bouc-Wen damper at constant current.
TABLE_4_1 = {
    current: Scenario(f"table_4_1/current_{current}A", model="bw",
                      inputs={"i": float(current)})
    for current in TABLE_4_1_PEAK_N
}

#: Figs 4.7-4.9: the loop of Fig 3.21 with Section 4.3's gains.
TRACKING_RUNS = {w: tracking_scenario(w) for w in TRACKING}

#: The same runs with B and G exchanged: Section 3.2 names the feedback
#: gain B and the proportional gain G, the reverse of Section 3.6 and Eq 3.1.
SWAPPED_GAIN_RUNS = {
    w: tracking_scenario(w, TRACKING[w]["gain_g"], TRACKING[w]["gain_b"],
                         name=f"tracking_swapped_gains/{w}")
    for w in TRACKING
}

#: The appendix's trial-and-error rows, by waveform.
TRIALS = {w: trial_scenarios(w) for w in APPENDIX_TRIALS}


def by_name():
    """Every run ``reproduce`` makes, by scenario name (what ``mrdamper
    compare --scenario`` takes)."""
    runs = [*BW_VS_MBW.values(), *TABLE_4_1.values(),
            *TRACKING_RUNS.values(), *SWAPPED_GAIN_RUNS.values(),
            *(s for trials in TRIALS.values() for s in trials)]
    return {s.name: s for s in runs}
