"""report.md names every condition; report.json and the figures are written and readable."""

from __future__ import annotations

import io
import json
from pathlib import Path

import matplotlib.image

from sapomdp.studies.drivers import SimulatedDriver, StudyIO
from sapomdp.studies.report import FIGURES, write_report
from sapomdp.studies.runner import run_study
from tests.studies.conftest import write_protocol


def test_report_with_answered_and_unanswered_questionnaires(tmp_path: Path) -> None:
    spec = write_protocol(tmp_path)
    study = tmp_path / "study"
    driver = SimulatedDriver("rational")
    run_study(spec, "P01", study, driver, StudyIO(io.StringIO(), io.StringIO()))
    tlx = "".join(f"{v}\n" * 6 for v in (70, 40, 20))  # P02's order: blend, pomcp, teleop
    answers = io.StringIO(tlx + "B C A\n")
    run_study(spec, "P02", study, driver, StudyIO(io.StringIO(), io.StringIO(), answers))
    report = write_report(study)
    text = report.read_text()
    for name in ("teleop", "blend", "pomcp"):
        assert f"| {name} |" in text
    assert "## Paired comparisons against teleop" in text
    assert "not asked" in text  # P01's questionnaires
    assert "NASA-TLX subscales" in text  # P02 answered
    assert "The questionnaire answers of P02 are **scripted**" in text
    payload = json.loads((study / "report.json").read_text())
    by_name = {c["name"]: c for c in payload["conditions"]}
    assert by_name["blend"]["raw_tlx"]["estimate"] == 70.0
    assert by_name["teleop"]["raw_tlx"]["estimate"] == 20.0
    assert by_name["blend"]["preference_rank"]["estimate"] == 1.0
    assert len(payload["trials"]) == 2 * 3 * 2
    for figure in FIGURES:
        pixels = matplotlib.image.imread(study / figure)
        assert pixels.shape[0] > 300 and pixels.shape[1] > 600
        assert pixels[..., :3].std() > 0.05  # not a blank canvas
        assert f"]({figure})" in text
