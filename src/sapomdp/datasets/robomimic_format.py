"""robomimic's HDF5 layout, written with h5py.

One file ``OUT/sapomdp.hdf5``::

    data                attrs: total (samples), env_args (JSON: env_name, type, env_kwargs)
    data/demo_K         attrs: num_samples, run_dir, episode, intent_source, grasped
      obs/<key>         the observation *before* each step (n, ...)
      next_obs/<key>    the observation after it
      actions           (n, 3): the assisted displacement in units of ``model.step_size``
                        (robomimic expects actions in [-1, 1]), workspace frame
      robot_actions     (n,): the SAPOMDP action index the robot applied
      rewards, dones    (n,): the SAPOMDP's reward; 1 on the last step of a finished episode
      states            (n, 4): end effector (m) and the operator's goal index
    mask/train          every demo's name (robomimic's filter key)

Observation keys: ``ee_position`` (m), ``belief``, ``operator_input``, ``goal_positions`` (m),
``intent`` (the operator's goal index: the label). ``env_args.type`` is robomimic's
``EnvType.GYM_TYPE`` (2) with ``env_name`` the Gymnasium id; ``env_kwargs`` holds the run's
configuration. Videos are not stored here (the demo renders the state after each step, not the
one before it); the LeRobot export keeps them.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from sapomdp.autonomy.run_directory import config_to_json
from sapomdp.datasets.episodes import DatasetEpisode, summary_of
from sapomdp.envs import DISCRETE_ID
from sapomdp.errors import UserError

FILE_NAME = "sapomdp.hdf5"
#: robomimic's ``EnvType.GYM_TYPE``.
GYM_ENV_TYPE = 2


def _observations(episode: DatasetEpisode) -> dict[str, np.ndarray]:
    """Each observation key over the n + 1 states of the episode."""
    n = episode.steps
    return {
        "ee_position": episode.ee_position,
        "belief": episode.belief,
        "operator_input": episode.operator_input,
        "goal_positions": np.repeat(episode.goal_positions[None], n + 1, axis=0),
        "intent": episode.intent,
    }


def write_robomimic(episodes: Sequence[DatasetEpisode], out: Path) -> Path:
    """Write ``episodes`` to ``out/sapomdp.hdf5``; returns the file.

    Raises:
        UserError: the file exists.
    """
    import h5py

    path = out / FILE_NAME
    if path.exists():
        raise UserError(f"{path} exists; choose another --out or remove it")
    out.mkdir(parents=True, exist_ok=True)
    first = episodes[0]
    env_args = {
        "env_name": DISCRETE_ID,
        "type": GYM_ENV_TYPE,
        "env_kwargs": {
            "backend": first.config.episode.backend.value,
            "config": config_to_json(first.config),
        },
    }
    names = [f"demo_{i}" for i in range(len(episodes))]
    with h5py.File(path, "w") as f:
        data = f.create_group("data")
        for name, episode in zip(names, episodes, strict=True):
            n = episode.steps
            demo = data.create_group(name)
            for key, values in _observations(episode).items():
                demo.create_dataset(f"obs/{key}", data=values[:n])
                demo.create_dataset(f"next_obs/{key}", data=values[1:])
            step = episode.config.model.step_size
            demo.create_dataset("actions", data=episode.command / step)
            demo.create_dataset("robot_actions", data=episode.robot_action)
            demo.create_dataset("rewards", data=episode.reward)
            dones = np.zeros(n, dtype=np.int64)
            dones[-1] = int(episode.terminated or episode.truncated)
            demo.create_dataset("dones", data=dones)
            states = np.column_stack([episode.ee_position[:n], episode.intent[:n]])
            demo.create_dataset("states", data=states)
            demo.attrs["num_samples"] = n
            for key, value in summary_of(episode).items():
                demo.attrs[key] = json.dumps(value) if value is None else value
        data.attrs["total"] = sum(e.steps for e in episodes)
        data.attrs["env_args"] = json.dumps(env_args)
        data.attrs["action_names"] = json.dumps(list(first.action_names))
        data.attrs["object_names"] = json.dumps(list(first.object_names))
        f.create_dataset("mask/train", data=np.array(names, dtype="S"))
    return path
