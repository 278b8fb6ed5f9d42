"""The Gymnasium environment: Gymnasium's own checker, reproducible resets, the SAPOMDP's
rewards on the real transition, termination and truncation, options and their errors, and
rendering the Sawyer."""

from __future__ import annotations

import dataclasses
import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sapomdp.envs
from sapomdp.config import load
from sapomdp.envs.shared_autonomy import SharedAutonomyEnv
from sapomdp.errors import UserError


def _env(**kwargs: object) -> SharedAutonomyEnv:
    env = gym.make(sapomdp.envs.DISCRETE_ID, **kwargs).unwrapped
    assert isinstance(env, SharedAutonomyEnv)
    return env


@pytest.mark.parametrize("env_id", [sapomdp.envs.DISCRETE_ID, sapomdp.envs.CONTINUOUS_ID])
def test_gymnasium_checker_passes(env_id: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings are failures too
        check_env(gym.make(env_id).unwrapped)
        check_env(gym.make(env_id, observe_belief=True, goal_sampling="uniform").unwrapped)


def test_spaces_follow_the_model() -> None:
    env = _env(scenario="paper", observe_belief=True)
    obs, info = env.reset(seed=0)
    assert env.action_space == gym.spaces.Discrete(8)  # stay, ±x, ±y, ±z, grasp
    assert set(obs) == {"ee_position", "goal_positions", "operator_input", "belief"}
    assert obs["goal_positions"].shape == (3, 3)
    np.testing.assert_allclose(obs["ee_position"], env.config.scene.ee_start, atol=1e-6)
    np.testing.assert_allclose(obs["belief"], [0.6, 0.2, 0.2], atol=1e-6)  # the prior
    assert info["true_goal"] == "bowl" and not info["operator_intervened"]  # switching: bowl first
    env2d = _env(scenario="paper-2d")
    assert env2d.action_space == gym.spaces.Discrete(6)


def _rollout(env: SharedAutonomyEnv, seed: int, actions: list[int]) -> list[tuple[object, ...]]:
    obs, _ = env.reset(seed=seed)
    out: list[tuple[object, ...]] = [(obs["ee_position"].tobytes(), obs["operator_input"])]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs["ee_position"].tobytes(), obs["operator_input"], reward, info["true_goal"]))
        if terminated or truncated:
            break
    return out


def test_the_same_seed_gives_the_same_episode() -> None:
    env = _env(scenario="paper", goal_sampling="uniform")
    actions = [int(a) for a in np.random.default_rng(3).integers(0, 7, size=60)]  # no grasp
    assert _rollout(env, 11, actions) == _rollout(env, 11, actions)
    assert _rollout(env, 11, actions) != _rollout(env, 12, actions)


def test_reward_is_the_models_on_the_real_transition() -> None:
    env = _env(scenario="paper")
    env.reset(seed=5)
    for a in [1, 3, 5, 0, 2, 4, 6] * 3:
        before = env.goal_belief.ee.copy()
        goal = env.true_goal
        _, reward, terminated, _, info = env.step(a)
        after = env.goal_belief.ee
        assert reward == pytest.approx(env.model.move_reward(before, after, goal))
        progress = np.linalg.norm(before - env.model.environment.goals[goal]) - np.linalg.norm(
            after - env.model.environment.goals[goal]
        )
        assert reward == pytest.approx(50.0 * progress - 0.1)  # paper.toml's rewards
        assert info["true_goal_index"] == goal and not terminated


def _silent(max_steps: int = 300) -> object:
    config = load("paper", ["operator.kind='silent'"])
    return config.replace(episode=dataclasses.replace(config.episode, max_steps=max_steps))


def _drive_to(env: SharedAutonomyEnv, goal: int) -> None:
    """Greedy steps until ``goal`` is within reach (the silent operator never presses)."""
    while env.model.reached(env.goal_belief.ee) != goal:
        _, _, terminated, truncated, _ = env.step(env.model.greedy_action(env.goal_belief.ee, goal))
        assert not (terminated or truncated)


@pytest.mark.parametrize(("target", "reward"), [("bowl", 10.0), ("lemon", -20.0)])
def test_grasp_terminates_with_goal_reward_or_penalty(target: str, reward: float) -> None:
    env = _env(config=_silent())  # the silent operator's goal is the default goal, the bowl
    env.reset(seed=0)
    _drive_to(env, env.config.object_names.index(target))
    _, r, terminated, truncated, info = env.step(env.model.grasp)
    assert (r, terminated, truncated, info["grasped"]) == (reward, True, False, target)
    assert info["true_goal"] == "bowl"


def test_max_steps_truncates() -> None:
    env = _env(config=_silent(max_steps=4))
    env.reset(seed=0)
    flags = [env.step(0)[2:4] for _ in range(4)]
    assert flags == [(False, False)] * 3 + [(False, True)]


def test_continuous_actions_move_by_direction_and_grasp() -> None:
    env = gym.make(sapomdp.envs.CONTINUOUS_ID, config=_silent()).unwrapped
    assert isinstance(env, SharedAutonomyEnv)
    env.reset(seed=0)
    start = env.goal_belief.ee.copy()
    env.step(np.array([0.6, -0.8, 0.0, -1.0], dtype=np.float32))
    np.testing.assert_allclose(env.goal_belief.ee - start, [0.006, -0.008, 0.0], atol=1e-9)
    env.step(np.array([1.0, 1.0, 1.0, -1.0], dtype=np.float32))  # scaled to norm 1
    assert np.linalg.norm(env.goal_belief.ee - start - [0.006, -0.008, 0]) == pytest.approx(0.01)
    _, r, terminated, _, _ = env.step(np.array([0, 0, 0, 1.0], dtype=np.float32))
    assert (r, terminated) == (0.0 - 0.1, False)  # grasp out of reach: stays, pays the step


def test_options_goal_and_uniform_sampling() -> None:
    rational_config = load("paper", ["operator.kind='rational'"])
    env = _env(config=rational_config, goal_sampling="uniform")
    goals = {env.reset(seed=s)[1]["true_goal"] for s in range(20)}
    assert goals == {"bowl", "spoon", "lemon"}
    rational = _env(config=rational_config)
    assert rational.reset(seed=0, options={"goal": "spoon"})[1]["true_goal"] == "spoon"
    with pytest.raises(UserError, match="'bowl', 'spoon', 'lemon'"):
        rational.reset(options={"goal": "cup"})


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"backend": "sawyer"}, "backend = 'sawyer' is not one of 'kinematic', 'robosuite'"),
        ({"action": "box"}, "action = 'box' is not one of 'discrete', 'continuous'"),
        ({"scenario": "nope"}, "scenario = 'nope' is not one of .*paper"),
        ({"scenario": "paper", "config": "configs/paper.toml"}, "not both"),
        ({"render_mode": "rgb_array"}, "needs backend = 'robosuite'"),
        ({"render_mode": "ascii"}, "render_mode = 'ascii' is not one of 'rgb_array', 'human'"),
        ({"goal_sampling": "all"}, "goal_sampling = 'all' is not one of 'config', 'uniform'"),
        ({"config": "missing.toml"}, "does not exist"),
    ],
)
@pytest.mark.filterwarnings("ignore:.*not in the possible render_modes")  # Gymnasium's, for 'ascii'
def test_bad_options_are_one_line_user_errors(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(UserError, match=message) as info:
        gym.make(sapomdp.envs.DISCRETE_ID, **kwargs)
    assert isinstance(info.value, ValueError) and "\n" not in str(info.value)


def test_human_mode_needs_a_display(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(UserError, match="no display"):
        gym.make(sapomdp.envs.DISCRETE_ID, backend="robosuite", render_mode="human")


@pytest.mark.slow
def test_rgb_array_renders_the_sawyer_scene() -> None:
    # a precondition, not a skip: CI renders offscreen, and a skip would hide a missing renderer
    assert os.environ.get("MUJOCO_GL") in (None, "egl", "osmesa"), "MUJOCO_GL is not offscreen"
    env = _env(scenario="paper", backend="robosuite", render_mode="rgb_array")
    try:
        env.reset(seed=0)
        first = env.render()
        for _ in range(5):
            env.step(1)  # +x
        later = env.render()
    finally:
        env.close()
    assert first is not None and later is not None
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    assert first.std() > 10  # a scene, not a blank frame
    assert np.abs(first.astype(int) - later.astype(int)).mean() > 0.1  # the arm moved


HUMAN_SCRIPT = """
import gymnasium as gym, sapomdp.envs
env = gym.make("sapomdp/SharedAutonomy-v0", backend="robosuite", render_mode="human").unwrapped
env.reset(seed=0)
for _ in range(5):
    env.step(3)
assert env._viewer is not None and env._viewer.is_running()
env.close()
print("viewer ok")
"""


@pytest.mark.slow
def test_human_mode_opens_the_mujoco_viewer_under_xvfb() -> None:
    assert shutil.which("xvfb-run") is not None, (
        "xvfb-run is not installed (scripts/install-system-deps.sh installs xvfb)"
    )
    src = str(Path(__file__).resolve().parents[2] / "src")
    env = {**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}
    out = subprocess.run(
        ["xvfb-run", "-a", sys.executable, "-c", HUMAN_SCRIPT],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert out.returncode == 0 and "viewer ok" in out.stdout, out.stderr[-2000:]


@pytest.mark.slow
def test_gymnasium_checker_passes_on_the_sawyer(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)  # headless: rgb_array is the usable mode
    env = _env(backend="robosuite", render_mode="rgb_array")
    assert env.metadata["render_modes"] == ["rgb_array"]
    try:
        check_env(env)
    finally:
        env.close()


@pytest.mark.slow
def test_a_grasp_on_the_sawyer_lifts_the_object_inside_the_terminal_step() -> None:
    env = _env(config=_silent(), backend="robosuite")
    try:
        env.reset(seed=0)
        _drive_to(env, 0)  # the bowl, the silent operator's goal
        _, reward, terminated, _, info = env.step(env.model.grasp)
    finally:
        env.close()
    assert (reward, terminated, info["grasped"]) == (10.0, True, "bowl")
    assert info["lift_height_m"] is not None and info["lift_height_m"] > 0.05
