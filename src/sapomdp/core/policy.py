"""The policy and solver interfaces every planner implements (after POMDPs.jl)."""

from __future__ import annotations

from typing import Any, Protocol, TypeVar, runtime_checkable

BeliefT_contra = TypeVar("BeliefT_contra", contravariant=True)
ModelT_contra = TypeVar("ModelT_contra", contravariant=True)


class NoDecision(RuntimeError):
    """A planner could not choose an action; the message says how to give it what it needs."""


@runtime_checkable
class Policy(Protocol[BeliefT_contra]):
    """Maps a belief to an action index. Must not mutate the belief."""

    def action(self, belief: BeliefT_contra) -> int: ...

    def action_info(self, belief: BeliefT_contra) -> tuple[int, dict[str, Any]]:
        """The action and what the planner knows about it (values, visit counts, timings)."""
        ...


@runtime_checkable
class FollowsModel(Protocol):
    """A policy that can plan in another model of the same kind without being solved again:
    the same planner (its settings, its random generator, its reused memory) for a model whose
    goal points moved or whose goal set changed (docs/moving-goals.md). An offline policy
    (PBVI's) does not have it."""

    def for_model(self, model: Any) -> Policy[Any]:
        """This planner planning in ``model`` from its next decision on; ``self`` is left as
        it is (the two share the random generator)."""
        ...


@runtime_checkable
class Solver(Protocol[ModelT_contra]):
    """A planner's configuration; ``solve`` binds it to a model and returns a policy."""

    def solve(self, model: ModelT_contra) -> Policy[Any]: ...


def solve(solver: Solver[ModelT_contra], model: ModelT_contra) -> Policy[Any]:
    """``solve(solver, model)``: the POMDPs.jl entry point, spelled the same way."""
    return solver.solve(model)
