"""Scenario families: every seed draws a new layout, within the family's spacing and region, the
same for the same seed, checked with one-line errors."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sapomdp.cli import main
from sapomdp.config import SAConfig, Space, load
from sapomdp.config.families import (
    FamilySpec,
    FirstGoal,
    GoalChoice,
    family_spec,
)
from sapomdp.config.scenarios import (
    read_scenario_mapping,
    resolve_scenario_path,
)
from sapomdp.errors import UserError
from sapomdp.experiments.spec import expand, load_spec, tasks
from tests.experiments.conftest import cli_command, cli_env, write_spec

FAMILIES = ("family-spread", "family-clutter", "family-inline", "family-many")
#: hypothesis: no deadline and no too_slow check on a loaded machine
RELAXED = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _family(name: str) -> FamilySpec:
    return family_spec(read_scenario_mapping(resolve_scenario_path(name))["family"])


def _points(config: SAConfig) -> np.ndarray:
    pos = np.array([o.position for o in config.scene.objects])
    return pos[:, :2] if config.scene.space is Space.TWO_D else pos


def _goal_points(config: SAConfig) -> np.ndarray:
    pos = np.array([o.position for o in config.scene.objects])
    if config.scene.space is Space.TWO_D:
        return pos[:, :2]
    return pos + np.array([0.0, 0.0, config.scene.hover_height])


def _check_invariants(config: SAConfig, spec: FamilySpec) -> None:
    """Everything the family promises of one drawn layout."""
    n = len(config.scene.objects)
    assert spec.n_objects[0] <= n <= spec.n_objects[1]
    assert config.object_names == tuple(f"o{i + 1}" for i in range(n))
    pts = _points(config)
    d = np.linalg.norm(pts[:, None] - pts[None], axis=2) + np.diag(np.full(n, np.inf))
    if n > 1:
        assert d.min() >= spec.min_spacing - 1e-9
        if spec.max_spacing > 0:
            assert d.min(axis=1).max() <= spec.max_spacing + 1e-9
    pos = np.array([o.position for o in config.scene.objects])
    low, high = np.array(spec.region_low), np.array(spec.region_high)
    inline = spec.arrangement.value == "inline"
    exempt_z = {1} if inline else set()  # the inline near object stands on a box
    for i, p in enumerate(pos):
        assert (p[:2] >= low[:2] - 1e-9).all() and (p[:2] <= high[:2] + 1e-9).all()
        if i not in exempt_z:
            assert low[2] - 1e-9 <= p[2] <= high[2] + 1e-9
    start = np.array(config.scene.ee_start)
    start = start[:2] if config.scene.space is Space.TWO_D else start
    goals = _goal_points(config)
    if inline:
        far, near = goals[0], goals[1]
        way = far - start
        share = float((near - start) @ way / (way @ way))
        assert spec.inline_fraction[0] - 1e-3 <= share <= spec.inline_fraction[1] + 1e-3
        off_line = np.linalg.norm(near - start - share * way)
        assert off_line <= spec.inline_offset + 1e-3
    op = config.operator
    dist = np.linalg.norm(goals - start, axis=1)
    names = config.object_names
    if spec.initial_goal is FirstGoal.FAR:
        assert op.initial_goal == (names[0] if inline else names[int(np.argmax(dist))])
    if spec.default_goal is GoalChoice.NEAR:
        assert config.scene.default_goal == (names[1] if inline else names[int(np.argmin(dist))])
    if spec.default_goal is GoalChoice.OTHER:
        assert config.scene.default_goal != op.initial_goal
    if op.goal != op.initial_goal:
        assert spec.switch_probability > 0
        assert spec.switch_step[0] <= op.switch_step <= spec.switch_step[1]
    elif spec.switch_probability == 0:
        assert op.switch_step == 0


@pytest.mark.parametrize("name", FAMILIES)
@RELAXED
@given(seed=st.integers(0, 2**31 - 1))
def test_every_drawn_layout_keeps_the_family_invariants(name: str, seed: int) -> None:
    _check_invariants(load(name, {"episode.seed": seed}), _family(name))


@pytest.mark.parametrize("name", FAMILIES)
def test_the_same_seed_draws_the_same_table_and_another_seed_a_new_one(name: str) -> None:
    a = load(name, {"episode.seed": 7})
    assert a == load(name, {"episode.seed": 7})
    tables = {load(name, {"episode.seed": s}).scene.objects for s in range(8)}
    assert len(tables) == 8


def test_the_layout_does_not_depend_on_the_planner_or_operator() -> None:
    base = load("family-clutter", {"episode.seed": 3})
    other = load(
        "family-clutter",
        {"episode.seed": 3, "planner.kind": "teleop", "operator.kind": "switching"},
    )
    assert base.scene == other.scene
    assert (base.operator.goal, base.operator.initial_goal) == (
        other.operator.goal,
        other.operator.initial_goal,
    )


@RELAXED
@given(
    seed=st.integers(0, 10_000),
    n=st.integers(2, 12),
    min_spacing=st.floats(0.0, 0.12),
    extra=st.floats(0.0, 0.1),
    bounded=st.booleans(),
    planar=st.booleans(),
    inline=st.booleans(),
)
def test_random_families_either_keep_their_invariants_or_refuse_in_one_line(
    seed: int,
    n: int,
    min_spacing: float,
    extra: float,
    bounded: bool,
    planar: bool,
    inline: bool,
) -> None:
    family = {
        "arrangement": "inline" if inline else "scatter",
        "n_objects": [n, n + 2],
        "min_spacing": min_spacing,
        "max_spacing": min_spacing + extra if bounded else 0.0,
        "initial_goal": "far" if inline else "random",
        "default_goal": "near" if inline else "random",
    }
    overrides = {f"family.{k}": v for k, v in family.items()}
    overrides |= {"episode.seed": seed, "scene.space": "2d" if planar else "3d"}
    try:
        config = load("family-spread", overrides)
    except UserError as exc:
        assert "\n" not in str(exc) and "cannot place" in str(exc)
        return
    raw = read_scenario_mapping(resolve_scenario_path("family-spread"))["family"]
    _check_invariants(config, family_spec({**raw, **family}))


@pytest.mark.parametrize(
    ("override", "message"),
    [
        (
            {"family.min_spacing": 0.5, "family.max_spacing": 0, "family.n_objects": 6},
            "cannot place 6 objects 0.5 m apart",
        ),
        ({"family.max_spacing": 0.02, "family.min_spacing": 0.04}, "is below family.min_spacing"),
        ({"family.n_objects": [5, 2]}, "needs 1 <= low <= high"),
        ({"family.initial_goal": "other"}, "is not one of 'random', 'near', 'far'"),
        ({"family.arrangement": "row"}, "is not one of 'scatter', 'inline'"),
        ({"family.region_high": [0.85, 0.35, 2.5]}, "is not inside the workspace"),
        ({"episode.backend": "robosuite", "family.region_low": [0.1, -0.35, 0.81]}, "table"),
        ({"family.switch_probability": 1.5}, "must be in [0, 1]"),
        ({"family.colour": "red"}, "unknown key family.colour"),
    ],
)
def test_bad_families_are_refused_in_one_line(override: dict[str, object], message: str) -> None:
    with pytest.raises(UserError) as info:
        load("family-clutter", override)
    text = str(info.value)
    assert message in text and "\n" not in text


def test_the_cli_reports_an_impossible_spacing_on_one_line_with_exit_2() -> None:
    proc = subprocess.run(
        cli_command(
            "demo",
            "--config",
            "family-clutter",
            "--set",
            "family.n_objects=6",
            "--set",
            "family.min_spacing=0.5",
            "--set",
            "family.max_spacing=0",
        ),
        capture_output=True,
        text=True,
        env=cli_env(),
        timeout=300,
        check=False,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot place 6 objects 0.5 m apart" in lines[0]
    assert "Traceback" not in proc.stderr


def test_a_family_seed_gives_a_byte_identical_episode(tmp_path: Path) -> None:
    def demo(name: str, seed: int) -> bytes:
        args = ["demo", "--config", "family-clutter", "--planner", "hindsight"]
        args += ["--seed", str(seed), "--quiet", "--out", str(tmp_path / name)]
        assert main(args) == 0
        return (tmp_path / name / "episode.jsonl").read_bytes()

    first = demo("a", 5)
    assert first == demo("b", 5)
    assert first != demo("c", 6)


def test_a_sweep_over_a_family_pairs_planners_on_the_same_tables(tmp_path: Path) -> None:
    spec = load_spec(
        write_spec(
            tmp_path,
            'scenario = "family-many"\nrepetitions = 4\n'
            '[grid]\n"planner.kind" = ["hindsight", "teleop"]\n',
        )
    )
    all_tasks = tasks(spec, expand(spec))
    by_seed = {seed: [t.config.scene for t in all_tasks if t.seed == seed] for seed in spec.seeds}
    for scenes in by_seed.values():
        assert scenes[0] == scenes[1]  # both planners meet the same table
    assert len({scenes[0].objects for scenes in by_seed.values()}) == 4


def test_the_shipped_families_reach_their_sizes() -> None:
    counts = {
        name: {len(load(name, {"episode.seed": s}).scene.objects) for s in range(40)}
        for name in FAMILIES
    }
    assert counts["family-spread"] == {3}
    assert counts["family-clutter"] == {3, 4, 5, 6}
    assert counts["family-inline"] == {2, 3, 4}
    assert min(counts["family-many"]) >= 10 and max(counts["family-many"]) <= 30
    assert len(counts["family-many"]) > 10
    switched = [
        (c.operator.goal != c.operator.initial_goal)
        for c in (load("family-spread", {"episode.seed": s}) for s in range(40))
    ]
    assert 5 < sum(switched) < 35
    inline = [load("family-inline", {"episode.seed": s}) for s in range(10)]
    assert all(c.operator.goal == c.operator.initial_goal == "o1" for c in inline)
    assert all(c.scene.default_goal == "o2" for c in inline)
