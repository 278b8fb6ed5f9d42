"""One-step lookahead on an alpha-vector value function (APPL's default way to run a policy).

At belief ``b`` the action is ``argmax_a b·R_a + γ Σ_o P(o | b, a) max_k α_k · b_ao``: the greedy
action for the lower bound ``L(b) = max_k α_k·b``. When ``L`` is uniformly improvable
(``max_a Q_L(b, a) ≥ L(b)`` everywhere), the lookahead policy's value is at least ``L(b0)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from sapomdp.core.belief import CategoricalBelief, FloatArray
from sapomdp.core.sparse import TabularModel
from sapomdp.solvers.alpha import AlphaVectorPolicy, as_probs
from sapomdp.solvers.bounds import successors


def lookahead_q(model: TabularModel, alphas: FloatArray, beliefs: FloatArray) -> FloatArray:
    """``Q_L(b, a)`` for each row of ``beliefs`` (n, S), shape (n, A), reward units."""
    p_obs, nxt = successors(model, beliefs)
    future = (nxt @ alphas.T).max(axis=3)  # (n, a, o)
    return np.asarray(
        beliefs @ model.R.T + model.discount * (p_obs * future).sum(axis=2), dtype=np.float64
    )


@dataclass(frozen=True, eq=False)
class LookaheadPolicy:
    """Acts greedily on one-step lookahead over ``vectors`` for ``model``."""

    model: TabularModel
    vectors: AlphaVectorPolicy

    def action_info(self, belief: CategoricalBelief | ArrayLike) -> tuple[int, dict[str, Any]]:
        b = as_probs(belief, self.model.n_states)
        q = lookahead_q(self.model, np.asarray(self.vectors.alphas), b[None])[0]
        a = int(np.argmax(q))
        return a, {"value": float(q[a]), "q": q.tolist()}

    def action(self, belief: CategoricalBelief | ArrayLike) -> int:
        return self.action_info(belief)[0]
