"""Minari datasets (Farama), written through Minari's own API.

One :class:`minari.data_collector.EpisodeBuffer` per episode goes to
:func:`minari.create_dataset_from_buffers`, with the spaces of the Gymnasium environment
``sapomdp/SharedAutonomy-v0`` (observation ``Dict`` with the belief, ``Discrete`` actions: the
SAPOMDP action the robot applied). Per step ``infos`` carry the intent label (``intent``: the
operator's goal index), the assisted ``command`` (m), ``grasp_phase`` and ``time_s``. The
dataset lives in ``OUT/<namespace>/<name>-v0`` (Minari's layout under ``MINARI_DATASETS_PATH``
= ``OUT``): ``MINARI_DATASETS_PATH=OUT minari.load_dataset(dataset_id)`` reads it. The
dataset records the environment's spec (``sapomdp/SharedAutonomy-v0`` with the first run's
config, its arm and ``observe_belief=True``), so ``dataset.recover_environment()`` rebuilds it.
"""

from __future__ import annotations

import dataclasses
import os
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.run_directory import config_to_json
from sapomdp.datasets.episodes import DatasetEpisode
from sapomdp.envs import DISCRETE_ID
from sapomdp.envs.spaces import discrete_action_space, observation_space
from sapomdp.errors import UserError

#: Minari's id of an exported dataset (namespace/name-version).
DEFAULT_DATASET_ID = "sapomdp/shared-autonomy-v0"
DATASETS_PATH_VARIABLE = "MINARI_DATASETS_PATH"


def _buffer(episode: DatasetEpisode, index: int) -> Any:
    from minari.data_collector import EpisodeBuffer

    n = episode.steps
    return EpisodeBuffer(
        id=index,
        seed=episode.config.episode.seed,
        observations={
            "ee_position": episode.ee_position.astype(np.float32),
            "goal_positions": np.repeat(
                episode.goal_positions[None].astype(np.float32), n + 1, axis=0
            ),
            "operator_input": episode.operator_input,
            "belief": episode.belief.astype(np.float32),
        },
        actions=episode.robot_action,
        rewards=list(episode.reward),
        terminations=[False] * (n - 1) + [episode.terminated],
        truncations=[False] * (n - 1) + [episode.truncated],
        infos={
            "intent": episode.intent,
            "command": np.vstack([np.zeros((1, 3)), episode.command]),
            "grasp_phase": np.concatenate([[0], episode.grasp_phase]),
            "time_s": episode.time_s,
        },
    )


@contextmanager
def datasets_path(out: Path) -> Iterator[None]:
    """``MINARI_DATASETS_PATH`` = ``out`` inside the block (Minari reads it per call)."""
    previous = os.environ.get(DATASETS_PATH_VARIABLE)
    os.environ[DATASETS_PATH_VARIABLE] = str(out.resolve())
    try:
        yield
    finally:
        if previous is None:
            del os.environ[DATASETS_PATH_VARIABLE]
        else:
            os.environ[DATASETS_PATH_VARIABLE] = previous


def environment_spec(config: SAConfig) -> Any:
    """The ``gymnasium.envs.registration.EnvSpec`` of the environment the episodes of
    ``config`` ran in: the registered discrete id with the run's config (as ``config.json``
    holds it), arm and the belief observed, all JSON-serialisable for Minari."""
    import gymnasium

    base = gymnasium.spec(DISCRETE_ID)
    kwargs = {
        **base.kwargs,
        "config": config_to_json(config),
        "backend": config.episode.backend.value,
        "observe_belief": True,
    }
    return dataclasses.replace(base, kwargs=kwargs)


def write_minari(
    episodes: Sequence[DatasetEpisode], out: Path, dataset_id: str = DEFAULT_DATASET_ID
) -> Path:
    """Write ``episodes`` as the Minari dataset ``dataset_id`` under ``out``; returns its
    directory.

    Raises:
        UserError: the dataset already exists there.
    """
    import minari

    first = episodes[0]
    model = SharedAutonomyPOMDP.from_config(first.config)
    target = out / dataset_id
    if target.exists():
        raise UserError(f"{target} exists; choose another --out or remove it")
    out.mkdir(parents=True, exist_ok=True)
    with datasets_path(out), warnings.catch_warnings():
        # Minari advises a code permalink and an e-mail: a recorded run has neither
        warnings.filterwarnings("ignore", category=UserWarning, module="minari")
        minari.create_dataset_from_buffers(
            dataset_id=dataset_id,
            buffer=[_buffer(e, i) for i, e in enumerate(episodes)],
            observation_space=observation_space(model, observe_belief=True),
            action_space=discrete_action_space(model),
            env=environment_spec(first.config),
            algorithm_name=", ".join(sorted({e.config.planner.kind.value for e in episodes})),
            author="sapomdp export-dataset",
            description=(
                "Shared-autonomy episodes recorded by sapomdp: actions "
                f"{', '.join(first.action_names)}; objects {', '.join(first.object_names)}; "
                "infos carry the operator's intent (goal index) per step."
            ),
            requirements=["sapomdp"],
        )
    return target
