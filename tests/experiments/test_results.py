"""Reading a sweep's results file back."""

from __future__ import annotations

from pathlib import Path

import pytest

from sapomdp.errors import UserError
from sapomdp.experiments.results import read_results


def test_report_errors_are_user_errors(tmp_path: Path) -> None:
    with pytest.raises(UserError, match="does not exist"):
        read_results(tmp_path / "nope.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(UserError, match="not a sapomdp sweep results file"):
        read_results(bad)
