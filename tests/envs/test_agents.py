"""sapomdp's policies through the adapter, and the evaluation loop shared with learned agents."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import sapomdp.envs
from sapomdp.envs.agents import PolicyAgent, RandomAgent, run_episodes
from sapomdp.envs.shared_autonomy import SharedAutonomyEnv
from sapomdp.errors import UserError


def _env(env_id: str = sapomdp.envs.DISCRETE_ID) -> SharedAutonomyEnv:
    env = gym.make(env_id, scenario="paper", backend="kinematic").unwrapped
    assert isinstance(env, SharedAutonomyEnv)
    return env


@pytest.mark.parametrize("env_id", [sapomdp.envs.DISCRETE_ID, sapomdp.envs.CONTINUOUS_ID])
def test_pomcp_through_the_adapter_grasps_the_paper_goal(env_id: str) -> None:
    env = _env(env_id)
    [outcome] = run_episodes(env, PolicyAgent.from_config(env, "pomcp"), 1, seed=0)
    assert outcome.true_goal == "lemon"  # the switching operator's final goal
    assert outcome.grasped == "lemon" and outcome.success
    assert outcome.steps < env.config.episode.max_steps and outcome.episode_return > 10


def test_every_policy_and_a_random_agent_run_in_the_same_loop() -> None:
    env = _env()
    for planner in ("hindsight", "blend", "teleop"):
        outcomes = run_episodes(env, PolicyAgent.from_config(env, planner), 2, seed=1)
        assert len(outcomes) == 2 and all(o.steps >= 1 for o in outcomes)
    random_outcomes = run_episodes(env, RandomAgent(env), 3, seed=1)
    assert random_outcomes == run_episodes(env, RandomAgent(env), 3, seed=1)  # reproducible


def test_an_episode_does_not_depend_on_the_episodes_before_it() -> None:
    env = _env()
    agent = PolicyAgent.from_config(env, "pomcp")
    in_sequence = run_episodes(env, agent, 3, seed=0)
    seeds = [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(0).spawn(3)]
    observation, info = env.reset(seed=seeds[2])
    agent.reset(seeds[2])
    steps, done = 0, False
    while not done:
        observation, _, terminated, truncated, info = env.step(agent.act(observation, info))
        steps, done = steps + 1, terminated or truncated
    assert steps == in_sequence[2].steps


def test_unknown_planner_is_a_user_error() -> None:
    with pytest.raises(UserError, match="planner = 'mcts' is not one of 'pomcp'"):
        PolicyAgent.from_config(_env(), "mcts")
