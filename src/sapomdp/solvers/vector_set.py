"""Alpha-vector sets that stay uniformly improvable when they are pruned.

A point-based backup builds each vector as a one-step plan on the set it was backed up from:
``α = R_a + γ T_a Σ_o O_a[:, o] ∘ α_{c(o)}``. For every belief ``b`` then
``α·b ≤ Q_Γ(b, a) ≤ max_a' Q_Γ(b, a')`` as long as every continuation ``α_{c(o)}`` is still in
``Γ``, so a set closed under continuations is *uniformly improvable* (``max_a Q_Γ(b, a) ≥
max_{α∈Γ} α·b`` everywhere): one-step lookahead on it never scores below its value. Pruning a
vector that a kept vector continues with breaks that (the known bug of issue #14: lookahead below
the reported bound). :meth:`VectorSet.pruned` therefore keeps the vectors best at some point of
the belief set *and* every vector they continue with, transitively. The blind-policy vectors
("always do ``a``") continue with themselves.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sapomdp.core.belief import FloatArray
from sapomdp.core.sparse import TabularModel
from sapomdp.solvers.alpha import IntArray


@dataclass(frozen=True)
class VectorSet:
    """Vectors ``alphas`` (K, S), their actions (K,) and continuations ``children`` (K, O):
    row ``k`` was built from ``alphas[children[k, o]]`` after observation ``o``."""

    alphas: FloatArray
    actions: IntArray
    children: IntArray

    @classmethod
    def blind(cls, model: TabularModel, alphas: FloatArray) -> VectorSet:
        """The blind-policy vectors ``alphas`` (A, S) of ``model``, each its own continuation."""
        n_a = alphas.shape[0]
        children = np.repeat(np.arange(n_a)[:, None], model.n_observations, axis=1)
        return cls(alphas, np.arange(n_a), children)

    @property
    def size(self) -> int:
        return int(self.alphas.shape[0])

    def with_backups(
        self, vectors: FloatArray, actions: IntArray, choices: IntArray, *, first: bool
    ) -> VectorSet:
        """This set plus backed-up ``vectors`` whose continuations ``choices`` (n, O) index this
        set; ``first`` puts them before the old vectors (they win ties in :meth:`pruned`)."""
        n = vectors.shape[0]
        if first:
            return VectorSet(
                np.vstack([vectors, self.alphas]),
                np.concatenate([actions, self.actions]),
                np.vstack([choices + n, self.children + n]),
            )
        return VectorSet(
            np.vstack([self.alphas, vectors]),
            np.concatenate([self.actions, actions]),
            np.vstack([self.children, choices]),
        )

    def pruned(self, points: Any) -> VectorSet:
        """The vectors best at some row of ``points`` ((n, S), dense or scipy.sparse) and,
        transitively, every vector they continue with."""
        keep = np.zeros(self.size, dtype=bool)
        frontier = np.unique(np.asarray(points @ self.alphas.T).argmax(axis=1))
        while frontier.size:
            keep[frontier] = True
            kids = np.unique(self.children[frontier])
            frontier = kids[~keep[kids]]
        index = np.flatnonzero(keep)
        renumber = np.full(self.size, -1, dtype=np.int64)
        renumber[index] = np.arange(index.size)
        return VectorSet(self.alphas[index], self.actions[index], renumber[self.children[index]])
