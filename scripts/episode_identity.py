"""Run a fixed set of kinematic-arm episodes (every planner, several scenarios, fixed seeds) and
write their run directories, so two versions of the code can be compared byte for byte.

    PYTHONPATH=<checkout A>/src python scripts/episode_identity.py run OUT_A
    PYTHONPATH=<checkout B>/src python scripts/episode_identity.py run OUT_B
    python scripts/episode_identity.py compare OUT_A OUT_B

``run`` also writes ``configs.json``: the loaded configuration (as ``config.json`` holds it) of
every shipped scenario at several seeds, so the loaders are compared too. ``compare`` checks
``episode.jsonl`` and ``config.json`` of every run and ``configs.json`` byte for byte, and
``summary.json`` without its wall-clock fields; it prints one line per difference and exits 1
if there is any.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

PLANNERS = ("teleop", "blend", "hindsight", "pomcp", "pbvi")
#: (scenario, extra overrides): the paper, a clutter table, a planar one, a family of layouts
#: (the seed draws the table), and the adaptive silence model with a reactive operator.
CASES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("paper", ()),
    ("clutter", ()),
    ("paper-2d", ()),
    ("family-clutter", ()),
    ("paper", ('belief.silence="reactive"', 'operator.kind="reactive"')),
)
SEEDS = (0, 1)
#: PBVI's offline solve stops at ``planner.pbvi_time_s`` of wall-clock time, so on a loaded
#: machine the same config solves to different values (its episodes differ run to run, on any
#: version). Unless ``--pbvi-as-configured``, PBVI runs uncapped on a coarser grid, where the
#: solve ends on its own iteration and tolerance rules and the episode is reproducible.
PBVI_REPRODUCIBLE = ("planner.pbvi_time_s=3600", "planner.pbvi_resolution=0.04")
CONFIG_SEEDS = (0, 1, 7)
WALL_CLOCK = ("wall_time_s", "setup_s", "real_time_factor", "planning_ms_mean", "planning_ms_max")


def _loader() -> Any:
    """The version's one loader: ``sapomdp.config.load``, or before it the scenario loader."""
    try:
        from sapomdp.config import load  # type: ignore[import-not-found, unused-ignore]
    except ImportError:
        from sapomdp.config.scenarios import (  # type: ignore[import-not-found, unused-ignore]
            load_scenario as load,
        )
    return load


def _config_json(config: Any) -> dict[str, Any]:
    try:
        from sapomdp.config import config_to_json  # type: ignore[import-not-found, unused-ignore]
    except ImportError:
        from sapomdp.autonomy.run_directory import (  # type: ignore[attr-defined, unused-ignore]
            config_to_json,
        )
    result: dict[str, Any] = config_to_json(config)
    return result


def run(out: Path, planners: tuple[str, ...], pbvi_as_configured: bool) -> None:
    from sapomdp.assembly import run_config
    from sapomdp.resources import ConfigKind, available

    load = _loader()
    configs: dict[str, Any] = {}
    for name in available(ConfigKind.SCENARIOS):
        for seed in CONFIG_SEEDS:
            configs[f"{name}@{seed}"] = _config_json(load(name, [f"episode.seed={seed}"]))
    out.mkdir(parents=True, exist_ok=True)
    (out / "configs.json").write_text(json.dumps(configs, indent=1, sort_keys=True))
    for scenario, extra in CASES:
        tag = scenario + ("-reactive" if extra else "")
        for planner in planners:
            for seed in SEEDS:
                overrides = [
                    'episode.backend="kinematic"',
                    f'planner.kind="{planner}"',
                    f"episode.seed={seed}",
                    *extra,
                ]
                if planner == "pbvi" and not pbvi_as_configured:
                    overrides.extend(PBVI_REPRODUCIBLE)
                run_dir = out / f"{tag}-{planner}-s{seed}"
                result = run_config(load(scenario, overrides), run_dir)
                print(f"{run_dir.name}: {result.summary.steps} steps", flush=True)


def compare(a: Path, b: Path) -> int:
    differences = 0
    if (a / "configs.json").read_bytes() != (b / "configs.json").read_bytes():
        print("configs.json differs")
        differences += 1
    runs = sorted(p.name for p in a.iterdir() if p.is_dir())
    if runs != sorted(p.name for p in b.iterdir() if p.is_dir()):
        print("the two outputs hold different runs")
        return 1
    for name in runs:
        for file in ("episode.jsonl", "config.json"):
            if (a / name / file).read_bytes() != (b / name / file).read_bytes():
                print(f"{name}/{file} differs")
                differences += 1
        summaries = [json.loads((d / name / "summary.json").read_text()) for d in (a, b)]
        for s in summaries:
            for key in WALL_CLOCK:
                s.pop(key, None)
        if summaries[0] != summaries[1]:
            print(f"{name}/summary.json differs (beyond wall-clock fields)")
            differences += 1
    print(f"{len(runs)} runs compared, {differences} differences")
    return 1 if differences else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    runner = sub.add_parser("run")
    runner.add_argument("out", type=Path)
    runner.add_argument("--planners", nargs="+", choices=PLANNERS, default=PLANNERS)
    runner.add_argument("--pbvi-as-configured", action="store_true")
    cmp = sub.add_parser("compare")
    cmp.add_argument("a", type=Path)
    cmp.add_argument("b", type=Path)
    args = parser.parse_args()
    if args.what == "run":
        run(args.out, tuple(args.planners), args.pbvi_as_configured)
        return 0
    return compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())
