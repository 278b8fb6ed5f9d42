from __future__ import annotations

from sapomdp.autonomy.arbitration import ArbitrationMode
from sapomdp.autonomy.config import SAConfig
from sapomdp.benchmarks.speed.policy_factory import pomdp_py_factory
from sapomdp.benchmarks.speed.simulation_rates import sa_setup


def test_pomdp_py_policy_plans_a_valid_action_in_time(paper: SAConfig) -> None:
    model, belief = sa_setup(paper)
    policy, arbitration = pomdp_py_factory(0.01)(paper, model, 2**33 + 5)  # seed wraps to 32 bit
    assert arbitration is ArbitrationMode.FIXED
    action, info = policy.action_info(belief)
    assert 0 <= action < model.n_actions
    assert info["simulations"] >= 1
