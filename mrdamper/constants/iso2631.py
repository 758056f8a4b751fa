"""Every ISO 2631-1 number the project uses, in one place.

Source: ISO 2631-1:1997, *Mechanical vibration and shock - Evaluation of
human exposure to whole-body vibration - Part 1: General requirements*,
Annex A (normative: the frequency weightings as transfer functions and
their parameters) and Table 3 (the principal frequency weightings in
one-third octaves). ISO 8041-1:2017 defines the same Wk. Nothing here is
computed: these are the printed values;
:func:`mrdamper.blocks.weighting.wk_weighting`
builds the filter from them and ``tests/test_ridemetrics.py`` checks it
against :data:`WK_TABLE`.

Wk weights vertical (z-axis) acceleration of a seated person for health,
comfort and perception (ISO 2631-1 Table 1).
"""

import math
from types import MappingProxyType

#: ISO 2631-1:1997 Annex A, the Wk filter's parameters (frequencies in Hz).
#: Band limiting: high pass f1, low pass f2, both second-order Butterworth
#: (Q1 = Q2 = 1/sqrt 2); acceleration-velocity transition f3, f4, Q4;
#: upward step f5, Q5, f6, Q6.
WK = MappingProxyType({
    "f1": 0.4, "Q1": 1 / math.sqrt(2),
    "f2": 100.0, "Q2": 1 / math.sqrt(2),
    "f3": 12.5, "f4": 12.5, "Q4": 0.63,
    "f5": 2.37, "Q5": 0.91,
    "f6": 3.35, "Q6": 0.91,
})

#: ISO 2631-1:1997 Table 3, column Wk: the weighting factor x 1000 at the
#: one-third-octave band centre frequencies (Hz, the nominal values the
#: table prints), frequency band numbers x = -10 (0.1 Hz) to 26 (400 Hz).
#: The values 0.5 Hz to 80 Hz agree with the tables transcribed in public
#: ride-comfort codes; all of them agree with the Annex A filter evaluated
#: at the nominal frequencies to 0.3 % (at the exact frequencies
#: 10^(x/10) they do not: up to 2.5 % off), so the standard tabulated the
#: filter at the nominal frequencies.
WK_TABLE = (
    (0.1, 31.2), (0.125, 48.6), (0.16, 79.0), (0.2, 121.0), (0.25, 182.0),
    (0.315, 263.0), (0.4, 352.0), (0.5, 418.0), (0.63, 459.0),
    (0.8, 477.0), (1.0, 482.0), (1.25, 484.0), (1.6, 494.0), (2.0, 531.0),
    (2.5, 631.0), (3.15, 804.0), (4.0, 967.0), (5.0, 1039.0),
    (6.3, 1054.0), (8.0, 1036.0), (10.0, 988.0), (12.5, 902.0),
    (16.0, 768.0), (20.0, 636.0), (25.0, 513.0), (31.5, 405.0),
    (40.0, 314.0), (50.0, 246.0), (63.0, 186.0), (80.0, 132.0),
    (100.0, 88.7), (125.0, 54.0), (160.0, 28.5), (200.0, 15.2),
    (250.0, 7.90), (315.0, 3.98), (400.0, 1.95),
)

#: ISO 2631-1:1997 Table 3's scale: the printed factors are x 1000.
WK_TABLE_SCALE = 1000.0

#: The frequency band number of the first row of :data:`WK_TABLE`
#: (IEC 61260 numbering, exact frequency 10^(x/10) Hz).
WK_TABLE_FIRST_BAND = -10
