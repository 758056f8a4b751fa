"""The report's section "Against a measured damper", from the session's
``mrdamper reproduce`` (``conftest.reproduced``: one model fitted,
Bingham's, beside the anchors)."""

import re

import pytest

from mrdamper.constants.records import (FIT_END_S, HELD_OUT_START_S,
                                        LSTM_ANCHOR, SECOND_END_S)


@pytest.fixture(scope="module")
def section(reproduced):
    out, results, _ = reproduced
    return out, results["measured_damper"]


def test_the_windows_are_the_split_of_the_anchors(section):
    _, md = section
    w = md["windows"]
    assert w["training"]["end_s"] == FIT_END_S
    assert w["held_out"]["start_s"] == HELD_OUT_START_S
    assert w["second"]["record"] == "ransim_u"
    assert w["second"]["end_s"] == SECOND_END_S


def test_the_anchors_stand_first(section):
    """Spencer et al.'s set run by the project (the issue measured the
    same windows independently: 60.2 N, R² 0.927 and 164.5 N, R² 0.949),
    then the LSTM as quoted."""
    _, md = section
    spencer, lstm = md["rows"][:2]
    assert spencer["kind"] == lstm["kind"] == "anchor"
    assert spencer["held_out"]["rms_N"] == pytest.approx(60.2, rel=0.05)
    assert spencer["second"]["rms_N"] == pytest.approx(164.5, rel=0.05)
    assert spencer["second"]["r2"] == pytest.approx(0.949, abs=0.01)
    assert lstm["held_out"] == {"rms_N": LSTM_ANCHOR["rms_N"],
                                "r2": LSTM_ANCHOR["r2"]}


def test_the_fitted_model_is_scored_on_every_window(section):
    _, md = section
    fitted = [r for r in md["rows"] if r["kind"] != "anchor"]
    assert [r["model"].split(":")[0] for r in fitted] == ["bingham"]
    row = fitted[0]
    for key in ("training", "held_out", "second"):
        score = row[key]
        assert score["samples"] > 1000
        assert 0 < score["rms_N"] < 1000 and score["r2"] < 1
        # NRMSE² = 1 - R² on the same samples
        assert score["nrmse"] ** 2 == pytest.approx(1 - score["r2"])
    assert row["parameters"] >= 3
    assert "fit_time_s" not in row       # a time: the report's, not here
    assert md["best"]["parametric"] == row["model"]


def test_the_section_is_on_the_page(section):
    out, md = section
    html = (out / "report.html").read_text(encoding="utf-8")
    assert 'id="measured-damper"' in html
    table = re.search(r'<table id="measured-damper-table">(.*?)</table>',
                      html, re.S).group(1)
    assert table.count("<tr>") == len(md["rows"]) + 1     # and the header
    for figure in md["figures"]:
        assert (out / figure["file"]).stat().st_size > 10_000
        assert figure["file"] in html
    assert html.count('<figure class="measured">') == len(md["figures"])


def test_the_section_runs_the_local_fits_its_starts_say(monkeypatch):
    """``fitted`` hands :data:`STARTS` to ``identify`` (one local fit of
    the Bouc-Wen model), and ``identify``'s own default (None) to the
    models it does not name."""
    from types import SimpleNamespace

    import mrdamper.studies.identification as identification
    from mrdamper.studies import measured
    asked = {}

    def identify(trace, model, **options):
        asked[model] = options["starts"]
        return SimpleNamespace(params={"k": 1.0}, fitted=["k"],
                               converged=True, undetermined=[])
    monkeypatch.setattr(identification, "identify", identify)
    records = measured.read_records()
    for model in ("bw", "mbw", "tanh"):
        measured.fitted(model, records)
    assert asked == {"bw": measured.STARTS["bw"], "mbw": None, "tanh": None}
    assert measured.STARTS["bw"] < 2   # fewer than identify's default


def test_the_car_model_and_the_network_go_to_the_pool_first():
    """The fits are submitted with the car's model and the network first
    (the quarter car waits for the one, the other is among the longest),
    and the table keeps the order asked for."""
    from concurrent.futures import Future

    from mrdamper.studies import measured

    class Recording:
        def __init__(self):
            self.calls = []

        def submit(self, function, *args):
            self.calls.append((function.__name__,) + args[:1])
            return Future()

    pool = Recording()
    models = ("tanh", "nn", "bw", "mbw")
    submitted = measured.submit(pool, models)
    fits = [args[1] for args in pool.calls if args[0] == "model_row"]
    assert fits == ["mbw", "nn", "tanh", "bw"]
    assert list(submitted.tasks) == list(models)
    assert sorted(fits) == sorted(models)   # each fitted once
    assert [c[0] for c in pool.calls].count("anchor_row") == 1
    # a list without them keeps its order
    pool = Recording()
    measured.submit(pool, ("tanh", "bw"))
    assert [c[1] for c in pool.calls if c[0] == "model_row"] == ["tanh", "bw"]
