"""The thesis's Chapter 4 runs, as data.

Each scenario names the damper model, the inputs, the excitation, the
duration and the solver; the same objects feed the tests, the traces and the
reports.
"""

from mrdamper.simulation import Scenario
from mrdamper.thesis import TABLE_4_1_PEAK_N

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
