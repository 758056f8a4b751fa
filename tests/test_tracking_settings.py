"""Section 4.3's settings as data (:func:`mrdamper.studies.tracking.
tracking_settings`): what the runs use, checked against the runs' own
desired force and against the table of ``docs/errata.md``."""

from math import pi
from pathlib import Path

import numpy as np
import pytest

from mrdamper.blocks.sources import DESIRED_FORCES
from mrdamper.studies.scenarios import TRACKING_RUNS
from mrdamper.studies.tracking import SETTING_SOURCES, tracking_settings

ERRATA = Path(__file__).resolve().parents[1] / "docs" / "errata.md"


def test_the_settings_are_the_runs_and_keep_the_velocitys_sign():
    t = np.linspace(0.05, 4 * pi - 0.05, 4001)
    for row in tracking_settings():
        run = TRACKING_RUNS[row["waveform"]]
        assert run.params["Fc_period"] == row["period_s"]
        assert run.duration == row["duration_s"]
        force = DESIRED_FORCES[row["waveform"]](
            t, row["amplitude_N"], row["period_s"], row["phase_rad"])
        # away from the velocity's reversals (pi/2 + k pi) the desired
        # force has the sign of xdot = cos t
        away = np.abs(np.cos(t)) > 0.05
        assert np.all(np.sign(force[away]) == np.sign(np.cos(t[away])))
        assert np.max(force) == pytest.approx(row["amplitude_N"], rel=1e-3)


def test_the_sawtooth_is_shifted_by_three_half_pi_not_half_pi():
    phases = {r["waveform"]: r["phase_over_pi"] for r in tracking_settings()}
    assert phases == {"sine": 0.5, "square": 0.5, "sawtooth": 1.5}


def test_only_the_square_wave_has_one_number_for_two():
    assert [r["waveform"] for r in tracking_settings()
            if r["one_number_for_two"]] == ["square"]


def test_every_setting_has_a_source():
    keys = set(tracking_settings()[0]) - {"waveform", "figure",
                                           "phase_over_pi",
                                           "one_number_for_two"}
    keys = {k if not k.startswith("gain_") else "gains" for k in keys}
    assert keys == set(SETTING_SOURCES)


def test_docs_errata_shows_the_settings():
    text = ERRATA.read_text(encoding="utf-8")
    section = text.split("## Force tracking: the settings the runs use")[1]
    rows = [line.split("|")[1:-1] for line in section.splitlines()
            if line.startswith("| ") and not line.startswith("| waveform")]
    rows = [[c.strip() for c in r] for r in rows
            if not r[0].strip().startswith("---")][:3]

    def in_pi(text):
        text = text.replace(" ", "")
        number, _, divisor = text.partition("/")
        factor = float(number[:-2] or 1) if number.endswith("pi") else None
        return factor * pi / (float(divisor) if divisor else 1.0)
    for row, cells in zip(tracking_settings(), rows):
        assert cells[0] == row["waveform"] and cells[1] == row["figure"]
        assert float(cells[2]) == row["amplitude_N"]
        assert in_pi(cells[3]) == pytest.approx(row["period_s"])
        assert in_pi(cells[4]) == pytest.approx(row["phase_rad"])
        assert (float(cells[5]), float(cells[6]), float(cells[7])) == (
            row["i_min_A"], row["i_max_A"], row["duration_s"])
        assert ("one printed number" in cells[8]) == row["one_number_for_two"]
