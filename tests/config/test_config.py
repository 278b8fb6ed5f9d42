from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import pytest

from sapomdp.config import SAConfig, load
from sapomdp.errors import UserError


def test_paper_toml_holds_table_one_and_matches_the_defaults(paper_config_path: Path) -> None:
    c = load(paper_config_path)
    assert c.model.discount == 0.7
    assert c.planner.max_depth == 100
    assert c.model.goal_threshold == 0.02
    assert c.scene.default_goal == "bowl"
    assert c.object_names == ("bowl", "spoon", "lemon")
    assert c.belief.temperature == 0.01
    assert c.model.dt == 0.1
    assert c.scene.workspace_low == (0.0, -1.0, 0.0)
    assert c.scene.workspace_high == (2.0, 1.0, 2.0)
    assert c.belief.silence == "adaptive"
    assert (c.operator.reaction_delay, c.operator.hold_time) == (0.2, 0.2)
    assert c.operator.progress_tolerance == c.belief.silence_tolerance == 0.5
    assert c == SAConfig(), "paper.toml and the dataclass defaults have drifted apart"


BAD = [
    (["model.gamma=0.9"], "unknown key model.gamma"),
    (
        ['teleop.terminal_keys={grasp="w"}'],
        "teleop.terminal_keys.grasp = 'w' is already the key of plus_x",
    ),
    (['teleop.terminal_keys={quit=""}'], "teleop.terminal_keys.quit = '' must be one printable"),
    (["teleop.hold_steps=0"], "teleop.hold_steps = 0 must be in [1, 100]"),
    (["planner.budget_simulations=100000000000"], "must be in [1, 1000000000]"),
    (["planner.budget_simulations=2000000"], "must be in [1, 1000000] (or up to 1000000000"),
    (["planner.max_depth=100000"], "planner.max_depth = 100000 must be in [1, 10000]"),
    (["planner.pbvi_resolution=0.0001"], "planner.pbvi_resolution = 0.0001 must be >= 0.005 m"),
    (["planner.pbvi_beliefs=1000000"], "planner.pbvi_beliefs = 1000000 must be in [1, 10000]"),
    (["episode.max_steps=10000000"], "episode.max_steps = 10000000 must be in [1, 1000000]"),
    (["nosuch.key=1"], "unknown section 'nosuch'"),
    (['model.discount="high"'], "model.discount = 'high' must be a number"),
    (["planner.max_depth=2.5"], "planner.max_depth = 2.5 must be an integer"),
    (["belief.temperature=nan"], "must be finite"),
    (["model.step_size=inf"], "must be finite"),
    (["model.discount=1.0"], "model.discount = 1.0 must be in (0, 1)"),
    (["model.discount=0"], "model.discount = 0.0 must be in (0, 1)"),
    (["belief.temperature=0"], "belief.temperature = 0.0 must be > 0"),
    (["belief.temperature=-1"], "belief.temperature = -1.0 must be > 0"),
    (["model.goal_threshold=0"], "model.goal_threshold = 0.0 must be > 0"),
    (['scene.default_goal="cup"'], "scene.default_goal = 'cup' is not an object"),
    (["scene.objects=[]"], "scene.objects is empty"),
    (['planner.kind="mcts"'], "planner.kind = 'mcts' is not one of 'pomcp'"),
    (['scene.space="4d"'], "scene.space = '4d' is not one of '2d', '3d'"),
    (["scene.ee_start=[0, 0]"], "must have 3 entries"),
    (["oops"], "must look like section.key=value"),
    (["operator.kind=reactive", "operator.goal=pear"], "operator.goal = 'pear' is not an object"),
    (["operator.reaction_delay=-0.1"], "operator.reaction_delay = -0.1 must be in [0, 5.0] s"),
    (["operator.hold_time=60"], "operator.hold_time = 60.0 must be in [0, 5.0] s"),
    (["operator.progress_tolerance=0"], "operator.progress_tolerance = 0.0 must be in (0, 1]"),
    (["belief.silence=always"], "belief.silence = 'always' is not one of 'ignore', 'reactive'"),
    (["belief.silence_tolerance=1.5"], "belief.silence_tolerance = 1.5 must be in (0, 1]"),
    (["belief.press_when_stalled=1"], "belief.press_when_stalled = 1.0 must be in (0, 1)"),
    (
        ["belief.press_when_progressing=0.95"],
        "belief.press_when_progressing = 0.95 must be below belief.press_when_stalled = 0.9",
    ),
    (
        ['robot.name="Franka"'],
        "robot.name = 'Franka' is not one of 'Sawyer', 'Panda', 'UR5e', 'Kinova3', 'IIWA', 'Jaco'",
    ),
    (
        ['scene.objects=[{name="cup", position=[0.6, 0, 0.83], model="mug"}]'],
        "scene.objects[0].model = 'mug' is not one of 'auto', 'bowl'",
    ),
    (
        ['scene.objects=[{name="cup", position=[0.6, 0, 0.83], file="no/such/cup.stl"}]'],
        "scene.objects: 'cup': file = 'no/such/cup.stl' does not exist",
    ),
    (
        ['scene.objects=[{name="cup", position=[0.6, 0, 0.83], file="cup.ply"}]'],
        "scene.objects: 'cup': file = 'cup.ply' must be an MJCF (.xml) or a mesh (.obj, .stl)",
    ),
    (
        ['scene.objects=[{name="cup", position=[0.6, 0, 0.83], model="file"}]'],
        "scene.objects: 'cup': model = \"file\" needs file = a .xml, .obj or .stl path",
    ),
    (
        ['scene.objects=[{name="cup", position=[0.6, 0, 0.83], model="can", file="c.stl"}]'],
        "file = 'c.stl' and model = \"can\" contradict each other",
    ),
    (
        ['scene.objects=[{name="cup", position=[0.6, 0, 0.83], model="can", scale=0}]'],
        "scene.objects: 'cup': scale = 0.0 must be in (0, 10]",
    ),
    (
        ['scene.objects=[{name="cup", position=[0.6, 0, 0.83], model="can", mass=-1}]'],
        "scene.objects: 'cup': mass = -1.0 must be in [0, 5] kg",
    ),
]


@pytest.mark.parametrize(("overrides", "message"), BAD)
def test_invalid_values_name_the_key_and_what_is_allowed(
    paper_config_path: Path, overrides: list[str], message: str
) -> None:
    with pytest.raises(UserError, match=None) as info:
        load(paper_config_path, overrides)
    assert message in str(info.value)


def _write_objects(tmp_path: Path, objects: str) -> Path:
    path = tmp_path / "c.toml"
    path.write_text(f'[scene]\ndefault_goal = "a"\n{objects}')
    return path


def test_object_outside_workspace(tmp_path: Path) -> None:
    path = _write_objects(tmp_path, '[[scene.objects]]\nname = "a"\nposition = [3.0, 0.0, 0.5]\n')
    with pytest.raises(UserError, match=r"'a' at \[3.0, 0.0, 0.5\] is outside the workspace"):
        load(path)


def test_duplicate_object_names(tmp_path: Path) -> None:
    obj = '[[scene.objects]]\nname = "a"\nposition = [0.5, 0.0, 0.8]\n'
    with pytest.raises(UserError, match="duplicate object name"):
        load(_write_objects(tmp_path, obj + obj))


def test_malformed_toml_and_missing_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[scene\n")
    with pytest.raises(UserError, match="is not valid TOML"):
        load(bad)
    with pytest.raises(UserError, match="does not exist"):
        load(tmp_path / "missing.toml")


def test_overrides_apply(paper_config_path: Path) -> None:
    c = load(paper_config_path, ["belief.likelihood=seed", 'scene.space="2d"'])
    assert c.belief.likelihood.value == "seed" and c.scene.space.value == "2d"
    assert dataclasses.replace(c.belief, temperature=0.5).temperature == 0.5


@pytest.mark.parametrize(
    "args",
    [
        ["--set", "belief.temperature=nan"],
        ["--set", "model.discount=1.5"],
        ["--planner", "nosuch"],
        ["--config", "/nonexistent.toml"],
        ["--set", 'robot.name="Franka"'],
        ["--set", 'scene.objects=[{name="cup", position=[0.6, 0, 0.83], file="no/such/cup.stl"}]'],
    ],
)
def test_cli_reports_bad_input_on_one_line_with_status_2(args: list[str], tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "sapomdp.cli", "demo", "--out", str(tmp_path / "r"), *args],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert lines[-1].startswith("sapomdp demo: error: ")
    assert "Traceback" not in proc.stderr
