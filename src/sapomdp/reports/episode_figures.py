"""The paper's figures for one episode, as PNG files (matplotlib, no display needed).

- ``belief.png`` — final belief per object (Fig. 1)
- ``entropy.png`` — belief entropy per step, bits (Fig. 2)
- ``cross_entropy.png`` — cross-entropy against the true goal per step, bits (Fig. 3)
- ``belief_over_time.png`` — every object's probability per step
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from sapomdp.autonomy.run_directory import StepRecord

FIGURES = ("belief.png", "entropy.png", "cross_entropy.png", "belief_over_time.png")


def _save(fig: plt.Figure, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_episode_figures(
    records: Sequence[StepRecord], out_dir: Path, true_goal: str | None
) -> list[Path]:
    """Write the four figures into ``out_dir``; returns their paths."""
    if not records:
        return []
    steps = [r.t for r in records]
    names = list(records[-1].belief)
    final = records[-1].belief
    paths = [out_dir / name for name in FIGURES]

    fig, ax = plt.subplots(figsize=(4.5, 3.2))
    colors = ["tab:green" if n == true_goal else "tab:gray" for n in names]
    ax.bar(names, [final[n] for n in names], color=colors)
    ax.set_ylim(0, 1)
    ax.set_ylabel("belief")
    ax.set_title(f"Final belief (true goal: {true_goal})")
    _save(fig, paths[0])

    fig, ax = plt.subplots(figsize=(5.5, 3.2))
    ax.plot(steps, [r.entropy_bits for r in records], color="tab:blue")
    ax.set_xlabel("step")
    ax.set_ylabel("H(b) [bits]")
    ax.set_title("Belief entropy")
    _save(fig, paths[1])

    fig, ax = plt.subplots(figsize=(5.5, 3.2))
    ce = [r.cross_entropy_bits for r in records]
    ax.plot(steps, [float("nan") if v is None else v for v in ce], color="tab:red")
    ax.set_xlabel("step")
    ax.set_ylabel("CE(q, b) [bits]")
    ax.set_title("Cross-entropy against the true goal")
    _save(fig, paths[2])

    fig, ax = plt.subplots(figsize=(5.5, 3.2))
    for n in names:
        ax.plot(steps, [r.belief[n] for r in records], label=n)
    ax.set_ylim(0, 1)
    ax.set_xlabel("step")
    ax.set_ylabel("belief")
    ax.legend(loc="best")
    ax.set_title("Belief over time")
    _save(fig, paths[3])
    return paths
