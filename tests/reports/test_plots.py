from __future__ import annotations

import statistics
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from sapomdp.experiments.results import Results
from sapomdp.reports.plots import MAX_FACETS, _band, plot_curves
from tests.processes import HANG_CEILING_S

T_975_DF1 = 12.706204736  #: t_{0.975, 1} from standard tables


def test_band_pads_with_last_values_and_is_student_t() -> None:
    mean, low, high = _band([[1.0, 2.0, 4.0], [3.0, 2.0]])  # the second holds 2.0 at step 3
    np.testing.assert_allclose(mean, [2.0, 2.0, 3.0])
    half = [T_975_DF1 * statistics.stdev(pair) / np.sqrt(2) for pair in ((1, 3), (2, 2), (4, 2))]
    np.testing.assert_allclose(low, np.subtract(mean, half))
    np.testing.assert_allclose(high, np.add(mean, half))


def test_one_curve_is_its_own_band() -> None:
    mean, low, high = _band([[0.5, 0.25]])
    for arr in (mean, low, high):
        assert arr.tolist() == pytest.approx([0.5, 0.25])


def _results_with_configurations(n: int, path: Path) -> Results:
    rows: list[dict[str, str]] = []
    curves: dict[tuple[str, int], dict[str, Any]] = {}
    for i in range(n):
        for seed in (0, 1):
            ids = {"config_id": f"c{i}", "config_index": str(i), "seed": str(seed)}
            rows.append({**ids, "n": str(i), "planner": "pomcp"})
            curves[(f"c{i}", seed)] = {
                "entropy_bits": [1.5, 1.0 - 0.1 * seed, 0.5],
                "cross_entropy_bits": [1.5, 1.2, 0.4 + 0.1 * seed],
            }
    header = ["config_id", "config_index", "seed", "n", "planner"]
    return Results(path, header, rows, ["n", "planner"], curves, {})


def test_curves_show_at_most_max_facets_rows_and_say_how_many_are_left_out(
    tmp_path: Path,
) -> None:
    out = tmp_path / "curves.png"
    assert plot_curves(_results_with_configurations(MAX_FACETS + 1, tmp_path / "r.csv"), out)
    title_strip = tmp_path / "title.png"
    with Image.open(out) as image:
        width, height = image.size
        # OCR only the figure's title band (its top 0.6 in = 60 px, with a margin): reading
        # the whole tall figure took tesseract 110 s on a loaded machine
        image.crop((0, 0, width, 90)).save(title_strip)
    assert height == round(100 * (2.8 * MAX_FACETS + 0.6))  # MAX_FACETS rows at 100 dpi
    title = subprocess.run(
        ["tesseract", str(title_strip), "-", "--psm", "6", "-c", "tessedit_do_invert=0"],
        capture_output=True, text=True, check=True, timeout=HANG_CEILING_S,
    ).stdout  # fmt: skip
    assert f"first {MAX_FACETS} of {MAX_FACETS + 1} configurations; 1 left out" in " ".join(
        title.split()
    )
