"""Measured records of a real MR damper the project carries, each with its
source, its columns and their units, and its known defects; and the scores
others published on them.

The records are two white-noise characterisation tests of the prototype
damper of Spencer, Dyke, Sain and Carlson (1997), the damper the modified
Bouc-Wen model was built for:

    S. Dyke, "Prototype MR Damper Characterization Tests Using White
    Noise", NEES-2012-1158 Experiment 3, DesignSafe-CI,
    DOI 10.4231/D3V11VM6X.

The files here are the converted CSV files of the public GitHub
repository ``Abhay3757/PSO-Optimized-Dual-Attention-LSTM-for-MR-Damper-
Force-Prediction`` (folder ``Dataset/``), gzip-compressed, byte for byte as
published there. ``dyke_nees/README.md`` repeats this beside the files.

Nothing in a record is corrected in the file: the reader
(:mod:`mrdamper.files.measured`) rebuilds the rounded time, clips the
command to the driver's range and leaves the saturated force out of any
score, each with a warning, every time it reads one.
"""

from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

#: Where the carried files are.
FOLDER = Path(__file__).resolve().parent

#: The source every record here comes from.
CITATION = ('S. Dyke, "Prototype MR Damper Characterization Tests Using '
            'White Noise", NEES-2012-1158 Experiment 3, DesignSafe-CI')
DOI = "10.4231/D3V11VM6X"
REPOSITORY = ("github.com/Abhay3757/PSO-Optimized-Dual-Attention-LSTM-for-"
              "MR-Damper-Force-Prediction, folder Dataset/")

#: The published layout's columns: header -> (the project's signal, unit,
#: what it is). ``fs`` holds the sampling rate in its first row only; the
#: files end every row with an empty column.
DYKE_COLUMNS = MappingProxyType({
    "t": ("t", "s", "time, printed to 5 significant digits (the steps "
                    "read 0.3 or 0.4 ms)"),
    "A": ("xddot", "cm/s^2", "actuator acceleration (unit inferred from "
                             "the displacement's: D and V are in cm)"),
    "D": ("x", "cm", "piston displacement"),
    "Y": ("v", "V", "command voltage to the current driver"),
    "fs": ("fs", "Hz", "sampling rate, first row only"),
    "V": ("xdot", "cm/s", "piston velocity"),
    "F": ("F", "N", "damper force"),
})

#: The unit of the records' command (their ``Y`` column): a driver voltage.
COMMAND_UNIT = DYKE_COLUMNS["Y"][1]


@dataclass(frozen=True)
class Record:
    """One measured record the project carries.

    Attributes
    ----------
    name : str
        How commands name it (``--csv ranran_50``).
    file : str
        The file, in :data:`FOLDER`.
    description : str
    sample_rate_hz : float
        As its ``fs`` column gives it.
    defects : tuple of str
        What is known to be wrong with it, as found in the file.
    """
    name: str
    file: str
    description: str
    sample_rate_hz: float
    defects: tuple

    @property
    def path(self):
        return FOLDER / self.file


#: The command voltage the damper's current driver is characterised over
#: (V): Spencer et al. 1997 test the damper at 0 to 2.25 V, and the
#: records' command switches between those two levels (its "on" level
#: reads 2.255 V; the rest is ringing at the switches, down to -0.44 V and
#: up to 2.71 V). The reader clips a measured command to this range.
COMMAND_RANGE_V = (0.0, 2.25)

RECORDS = MappingProxyType({
    "ranran_50": Record(
        "ranran_50", "dyke_nees/ranran_50_converted.csv.gz",
        "24.6 s, displacement band-limited white noise 0-50 Hz, random "
        "command voltage switching between 0 and 2.25 V",
        3004.8,
        ("time printed to 5 significant digits: steps read 0.3 or 0.4 ms",
         "the command dips below 0 V (to -0.43 V, 114 samples) and "
         "overshoots 2.25 V (to 2.69 V)",
         "the force has an offset: its mean is -124 N under a zero-mean "
         "motion")),
    "ransim_u": Record(
        "ransim_u", "dyke_nees/ransim_u_converted.csv.gz",
        "20 s, band-limited white-noise displacement and command voltage",
        3004.8,
        ("time printed to 5 significant digits",
         "the command dips below 0 V (to -0.44 V)",
         "the force sits at 4545.4545 N, the transducer's full scale, for "
         "217 samples after t = 19.55 s")),
})

#: The split every model is fitted and scored on, in seconds of ranran_50
#: (the time-ordered 70/15/15 split of the repository's LSTM, so that its
#: score below stands on the same window): fitted before FIT_END_S, scored
#: from HELD_OUT_START_S to the end.
FIT_RECORD = "ranran_50"
FIT_END_S = 17.25
HELD_OUT_START_S = 20.95
#: And on all of ransim_u before its saturation.
SECOND_RECORD = "ransim_u"
SECOND_END_S = 19.5

#: The dual-attention LSTM of the repository the files come from, quoted
#: (not retrained) from its PERFORMANCE_COMPARISON.md: RMSE and R² on the
#: last 15 % of ranran_50 (inputs D, A, Y, V; a 20-sample look-back).
LSTM_ANCHOR = MappingProxyType({"rms_N": 49.46, "r2": 0.9496,
                                "window": "ranran_50, last 15 %"})


def record(name):
    """The :class:`Record` named ``name``; ``KeyError`` if none."""
    return RECORDS[name]
