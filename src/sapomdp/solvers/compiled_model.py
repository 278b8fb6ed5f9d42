"""How the solvers get a model's compiled form (:class:`~sapomdp.compiled.model.CompiledModel`,
the contract in :mod:`sapomdp.compiled`): the model's own ``compiled_model()``, or for the
tabular models the solvers' generic compiled tables."""

from __future__ import annotations

from sapomdp.compiled.model import CompiledModel, HasCompiledModel


def compile_model(model: object) -> CompiledModel:
    """``model.compiled_model()``; dense and sparse tabular models compile through
    :func:`~sapomdp.solvers.tabular_compiled.tabular_compiled_model` (random rollouts only:
    wrap one in :class:`~sapomdp.solvers.mdp_rollout.MDPRolloutModel` for MDP-greedy ones).

    Raises:
        TypeError: the model has no compiled form (use the python POMCP backend).
    """
    from sapomdp.core.sparse import SparseTabularPOMDP
    from sapomdp.core.tabular import TabularPOMDP

    if isinstance(model, HasCompiledModel):
        return model.compiled_model()
    if isinstance(model, TabularPOMDP | SparseTabularPOMDP):
        from sapomdp.solvers.tabular_compiled import tabular_compiled_model  # lazy: numba

        return tabular_compiled_model(model)
    raise TypeError(
        f"{type(model).__name__} has no compiled form (no compiled_model()); "
        "use the python POMCP backend"
    )
