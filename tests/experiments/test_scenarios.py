"""Every scenario file loads and validates; generation is seeded; geometry is as documented."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sapomdp.autonomy.geometry import goal_points
from sapomdp.config import ArmKind, OperatorKind, Space, load
from sapomdp.config.scenarios import (
    GenerateSpec,
    available_scenarios,
    generate_objects,
    pairwise_distances,
    scenario_description,
)
from sapomdp.errors import UserError
from tests.experiments.conftest import SCENARIOS

FILES = sorted(SCENARIOS.glob("*.toml"))


def test_the_documented_scenarios_exist() -> None:
    names = set(available_scenarios())
    expected = {"paper", "paper-2d", "clutter", "clutter-2d", "ambiguous", "ambiguous-2d"}
    expected |= {"inconsistent", "n-objects-5", "n-objects-10", "n-objects-20"}
    assert expected <= names


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_scenario_file_loads_validates_and_is_described(path: Path) -> None:
    by_path = load(path)
    by_name = load(path.stem)
    assert by_path == by_name
    assert scenario_description(path.stem).startswith(path.stem.split("-")[0])


def test_paper_scenario_is_the_paper_config_on_the_kinematic_arm(
    paper_config_path: Path,
) -> None:
    from sapomdp.config import load

    paper = load(paper_config_path, ['episode.backend="kinematic"'])
    assert load("paper") == paper
    for name in available_scenarios():
        assert load(name).episode.backend is ArmKind.KINEMATIC, name


@pytest.mark.parametrize("n", [5, 10, 20])
def test_n_objects_places_n_separated_objects_inside_the_region(n: int) -> None:
    config = load(f"n-objects-{n}")
    assert config.object_names == tuple(f"o{i + 1}" for i in range(n))
    assert min(pairwise_distances(config)) >= 0.05
    pos = np.array([o.position for o in config.scene.objects])
    assert (pos >= [0.40, -0.35, 0.81]).all() and (pos <= [0.85, 0.35, 0.85]).all()


def test_generation_is_deterministic_in_its_seed_and_prefix_stable() -> None:
    a = load("n-objects-5", {"generate.seed": 3})
    b = load("n-objects-5", {"generate.seed": 3})
    c = load("n-objects-5", {"generate.seed": 4})
    assert a == b
    assert a.scene.objects != c.scene.objects
    # More objects from the same seed keep the first ones where they were.
    ten = load("n-objects-5", {"generate.seed": 3, "generate.n_objects": 10})
    assert ten.scene.objects[:5] == a.scene.objects


def test_clutter_objects_are_3_to_6_cm_apart() -> None:
    for name in ("clutter", "clutter-2d"):
        d = pairwise_distances(load(name))
        assert all(0.03 <= x <= 0.06 for x in d), d


def test_ambiguous_far_goal_is_on_a_ray_from_the_start_and_near_one_beside_it() -> None:
    config = load("ambiguous")
    start = np.array(config.scene.ee_start)
    near, far = goal_points(config)
    direction = (far - start) / np.linalg.norm(far - start)
    along = float((near - start) @ direction)
    off_line = float(np.linalg.norm(near - start - along * direction))
    assert 0 < along < np.linalg.norm(far - start)
    assert off_line == pytest.approx(0.03, abs=1e-9)
    assert config.scene.default_goal == "cup" and config.operator.goal == "bowl"


@pytest.mark.parametrize("name", ["paper-2d", "clutter-2d", "ambiguous-2d"])
def test_2d_variants_differ_from_3d_only_in_space(name: str) -> None:
    flat = load(name)
    full = load(name.removesuffix("-2d"))
    assert flat.scene.space is Space.TWO_D and full.scene.space is Space.THREE_D
    assert flat.replace(scene=full.scene) == full


def test_inconsistent_scenario_uses_the_random_key_operator() -> None:
    assert load("inconsistent").operator.kind is OperatorKind.INCONSISTENT


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('base = "missing.toml"', "does not exist"),
        ("[generate]\nseed = 1", "needs n_objects"),
        ("[generate]\nn_objects = 0", "n_objects = 0 must be >= 1"),
        ("[generate]\nn_objects = 2\ncolour = 1", "unknown key generate.colour"),
        (
            "[generate]\nn_objects = 50\nmin_separation = 0.3\nmax_attempts = 500",
            "could place only",
        ),
        ("[planner]\nkind = 'magic'", "planner.kind = 'magic' is not one of"),
    ],
)
def test_bad_scenarios_raise_one_line_user_errors(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text + "\n", encoding="utf-8")
    with pytest.raises(UserError, match=message) as info:
        load(path)
    assert "\n" not in str(info.value)


def test_base_cycles_and_unknown_names_are_reported(tmp_path: Path) -> None:
    (tmp_path / "a.toml").write_text('base = "b.toml"\n')
    (tmp_path / "b.toml").write_text('base = "a.toml"\n')
    with pytest.raises(UserError, match="cycle"):
        load(tmp_path / "a.toml")
    with pytest.raises(UserError, match=r"unknown scenario 'nope'; available: .*paper"):
        load("nope")


def test_overrides_apply_before_generation_and_as_strings() -> None:
    config = load("n-objects-5", ["generate.n_objects=7", "planner.kind=teleop"])
    assert len(config.scene.objects) == 7
    assert config.planner.kind.value == "teleop"


def test_generated_positions_are_pairwise_distinct_for_many_seeds() -> None:
    for seed in range(5):
        config = load("n-objects-20", {"generate.seed": seed})
        pts = [o.position for o in config.scene.objects]
        assert all(a != b for a, b in itertools.combinations(pts, 2))


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 12),
    seed=st.integers(0, 2**32 - 1),
    sep=st.floats(0.0, 0.08),
    span=st.floats(0.0, 0.1),
)
def test_generated_layouts_respect_separation_and_region(
    n: int, seed: int, sep: float, span: float
) -> None:
    low, high = (0.40, -0.35, 0.81), (0.85, 0.35, 0.85)
    max_sep = sep + span if span > 0 else 0.0
    spec = GenerateSpec(n, seed, low, high, sep, max_sep, max_attempts=5000)
    try:
        objects = generate_objects(spec)
    except UserError as exc:  # a layout that cannot be placed is reported, never faked
        assert "could place only" in str(exc)
        return
    assert objects == generate_objects(spec)
    pts = np.array([o["position"] for o in objects])
    assert len(pts) == n
    assert (pts >= np.array(low) - 1e-4).all() and (pts <= np.array(high) + 1e-4).all()
    for a, b in itertools.combinations(pts, 2):
        d = float(np.linalg.norm(a - b))
        assert d >= sep
        if max_sep > 0:
            assert d <= max_sep
