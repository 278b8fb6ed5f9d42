"""``sapomdp report RESULTS.csv``: per-configuration statistics (:mod:`.summary`), a Markdown
table (:mod:`.markdown`) and plots (:mod:`.plots`), written by :func:`.write.write_report`.

Writes to the output directory:

- ``report.md``: one row per configuration: means with 95 % Student-t intervals, proportions
  with 95 % Wilson intervals (metric definitions in :mod:`sapomdp.experiments.metrics`); when
  ``planner.kind`` is swept and includes ``teleop``, paired differences against direct
  teleoperation (same scenario, other keys and seed).
- ``report.json``: the same numbers, machine-readable.
- ``curves.png``: entropy and cross-entropy per step, mean and 95 % band across seeds (needs the
  ``.curves.jsonl`` sidecar). Episodes end with a grasp; past its end an episode
  holds its last value, so every seed contributes to every step. Both metrics are ≥ 0, so
  bands are clipped at 0.
- ``beta.png`` (when ``belief.temperature`` is swept): success rate and time to goal against β.
- ``planners.png`` (when ``planner.kind`` is swept): success, operator inputs and time to goal
  per planner.
"""
