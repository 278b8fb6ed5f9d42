"""Sweep spec expansion (grid, random, scenario axis) and one-line spec errors."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import pytest

from sapomdp.errors import UserError
from sapomdp.experiments.spec import expand, load_spec, spec_id, tasks
from tests.experiments.conftest import REPO, cli_command, cli_env, write_spec


def test_grid_is_the_cartesian_product_with_seeds_per_configuration(tmp_path: Path) -> None:
    spec = load_spec(
        write_spec(
            tmp_path,
            """
            scenario = "paper"
            repetitions = 3
            seed = 10
            [set]
            "planner.budget_simulations" = 7
            [grid]
            "planner.kind" = ["pomcp", "teleop"]
            "belief.temperature" = [0.005, 0.01, 0.02]
            """,
        )
    )
    configs = expand(spec)
    assert len(configs) == 6
    assert [c.values for c in configs[:3]] == [
        {"planner.kind": "pomcp", "belief.temperature": t} for t in (0.005, 0.01, 0.02)
    ]
    assert all(c.config.planner.budget_simulations == 7 for c in configs)
    assert configs[4].config.belief.temperature == 0.01
    assert configs[4].config.planner.kind.value == "teleop"
    assert len({c.config_id for c in configs}) == 6
    all_tasks = tasks(spec, configs)
    assert len(all_tasks) == 18
    assert {t.seed for t in all_tasks} == {10, 11, 12}
    assert all(t.config.episode.seed == t.seed for t in all_tasks)


def test_nested_section_tables_mean_the_same_keys(tmp_path: Path) -> None:
    quoted = load_spec(
        write_spec(tmp_path, 'scenario = "paper"\n[grid]\n"planner.kind" = ["blend"]\n', "a.toml")
    )
    nested = load_spec(
        write_spec(tmp_path, 'scenario = "paper"\n[grid.planner]\nkind = ["blend"]\n', "b.toml")
    )
    assert quoted.grid == nested.grid


def test_scenario_can_be_swept_and_generate_keys_too(tmp_path: Path) -> None:
    spec = load_spec(
        write_spec(
            tmp_path,
            """
            scenario = "paper"
            [grid]
            scenario = ["paper", "clutter", "n-objects-5"]
            """,
        )
    )
    configs = expand(spec)
    assert [c.scenario for c in configs] == ["paper", "clutter", "n-objects-5"]
    gen = load_spec(
        write_spec(
            tmp_path,
            'scenario = "n-objects-5"\n[grid]\n"generate.n_objects" = [5, 10, 20]\n',
            "gen.toml",
        )
    )
    assert [len(c.config.scene.objects) for c in expand(gen)] == [5, 10, 20]


RANDOM_SPEC = """
scenario = "paper"
repetitions = 2
[random]
samples = 12
seed = {seed}
"belief.temperature" = {{ low = 0.002, high = 0.05, log = true }}
"planner.budget_simulations" = {{ low = 10, high = 60, integer = true }}
"arbitration.weight" = {{ low = 0.1, high = 0.6 }}
"planner.kind" = ["pomcp", "hindsight"]
"""


def test_random_sampling_is_seeded_in_range_and_rounded(tmp_path: Path) -> None:
    a = expand(load_spec(write_spec(tmp_path, RANDOM_SPEC.format(seed=1), "a.toml")))
    b = expand(load_spec(write_spec(tmp_path, RANDOM_SPEC.format(seed=1), "b.toml")))
    c = expand(load_spec(write_spec(tmp_path, RANDOM_SPEC.format(seed=2), "c.toml")))
    assert [x.values for x in a] == [x.values for x in b]
    assert [x.values for x in a] != [x.values for x in c]
    assert len(a) == 12
    for conf in a:
        v = conf.values
        assert 0.002 <= v["belief.temperature"] <= 0.05
        assert float(f"{v['belief.temperature']:.6g}") == v["belief.temperature"]
        assert isinstance(v["planner.budget_simulations"], int)
        assert 10 <= v["planner.budget_simulations"] <= 60
        assert 0.1 <= v["arbitration.weight"] <= 0.6
        assert v["planner.kind"] in ("pomcp", "hindsight")
    logs = [math.log(x.values["belief.temperature"]) for x in a]
    assert min(logs) < math.log(0.01) < max(logs)


def test_grid_times_random_and_repeated_draws_are_dropped(tmp_path: Path) -> None:
    spec = load_spec(
        write_spec(
            tmp_path,
            """
            scenario = "paper"
            [grid]
            "belief.likelihood" = ["seed", "progress"]
            [random]
            samples = 20
            "planner.kind" = ["pomcp", "teleop"]
            """,
        )
    )
    configs = expand(spec)
    assert len(configs) == 4  # 2 likelihoods x (at most) 2 distinct planners
    assert {(c.values["belief.likelihood"], c.values["planner.kind"]) for c in configs} == {
        (lik, p) for lik in ("seed", "progress") for p in ("pomcp", "teleop")
    }


def test_spec_id_changes_with_the_spec_and_not_otherwise(tmp_path: Path) -> None:
    def sid(text: str, name: str) -> str:
        spec = load_spec(write_spec(tmp_path, text, name))
        return spec_id(spec, expand(spec))

    base = 'scenario = "paper"\nrepetitions = 2\n[grid]\n"planner.kind" = ["teleop"]\n'
    assert sid(base, "a.toml") == sid(base, "b.toml")
    assert sid(base, "a.toml") != sid(base.replace("= 2", "= 3"), "c.toml")
    assert sid(base, "a.toml") != sid(base.replace("paper", "clutter"), "d.toml")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('scenario = "paper"\n[grid]\n"planner.knd" = ["pomcp"]', "unknown key planner.knd;"),
        ('scenario = "paper"\n[grid]\n"plan.kind" = ["pomcp"]', "unknown section 'plan'"),
        ('scenario = "paper"\n[grid]\n"planner.kind" = []', "empty list"),
        ('scenario = "paper"\n[grid]\n', r"\[grid\] is empty"),
        ('scenario = "paper"\n[grid]\n"planner.kind" = "pomcp"', "must be a list"),
        ('scenario = "paper"\nrepetitions = 0\n[grid]\nscenario = ["paper"]', "must be >= 1"),
        ('scenario = "paper"\nrepetitions = -2\n[grid]\nscenario = ["paper"]', "must be >= 1"),
        ('scenario = "paper"\nrepetitions = "3"\n[grid]\nscenario = ["paper"]', "integer"),
        ('scenario = "paper"\nrepetitions = 1.5\n[grid]\nscenario = ["paper"]', "integer"),
        ('scenario = "papr"\n[grid]\n"planner.kind" = ["pomcp"]', "unknown scenario 'papr'"),
        ('[grid]\n"planner.kind" = ["pomcp"]', "needs scenario"),
        ('scenario = "paper"\nrepetitions = 2', r"needs a \[grid\] or a \[random\]"),
        ('scenario = "paper"\nrepeats = 2\n[grid]\nscenario = ["paper"]', "unknown spec key"),
        (
            'scenario = "paper"\n[set]\n"planner.kind" = "pomcp"\n[grid]\n"planner.kind" = ["x"]',
            r"in both \[set\] and \[grid\]",
        ),
        ('scenario = "paper"\n[grid]\n"episode.seed" = [1, 2]', "not sweepable"),
        ('scenario = "paper"\n[grid]\n"planner.kind" = ["pomcp", "magic"]', "'magic' is not one"),
        ('scenario = "paper"\n[grid]\n"belief.temperature" = [-1.0]', "must be > 0"),
        ('scenario = "paper"\n[random]\n"planner.kind" = ["pomcp"]', "needs samples"),
        ('scenario = "paper"\n[random]\nsamples = 2', "no keys to draw"),
        (
            'scenario = "paper"\n[random]\nsamples = 2\n'
            '"belief.temperature" = {low = 0.0, high = 1.0, log = true}',
            "needs low > 0",
        ),
        (
            'scenario = "paper"\n[random]\nsamples = 2\n'
            '"belief.temperature" = {low = 2.0, high = 1.0}',
            "is above high",
        ),
        ('scenario = "paper"\n[grid\n', "not valid TOML"),
    ],
)
def test_spec_errors_are_one_line_user_errors(tmp_path: Path, text: str, message: str) -> None:
    path = write_spec(tmp_path, text + "\n")
    with pytest.raises(UserError, match=message) as info:
        expand(load_spec(path))
    assert "\n" not in str(info.value)


def test_cli_reports_a_bad_spec_on_one_line_with_exit_2(tmp_path: Path) -> None:
    path = write_spec(tmp_path, 'scenario = "paper"\n[grid]\n"planner.knd" = ["pomcp"]\n')
    proc = subprocess.run(
        cli_command("sweep", str(path), "--out", str(tmp_path / "r.csv")),
        env=cli_env(),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1
    assert proc.stderr.startswith("sapomdp sweep: error: [grid]: unknown key planner.knd;")
    assert not (tmp_path / "r.csv").exists()


SHIPPED = [*sorted((REPO / "configs" / "sweeps").glob("*.toml")), REPO / "docs/study/study.toml"]


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_sweep_specs_expand_and_validate(path: Path) -> None:
    spec = load_spec(path)
    configs = expand(spec)
    assert configs and spec.description
    assert all(c.config.planner.budget_seconds == 0.0 for c in configs)  # reproducible
