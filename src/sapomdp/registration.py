"""The Gymnasium ids of sapomdp's environments, registered when both sapomdp and gymnasium are
imported, in either order, without importing gymnasium (an optional dependency, ~0.2 s to
import) for a plain ``import sapomdp``.

``import sapomdp`` calls :func:`register_when_gymnasium_is_imported`: if gymnasium is already
imported the ids are registered at once; otherwise a one-shot import hook registers them right
after gymnasium's own import finishes. Registering stores entry-point strings only, so it never
imports :mod:`sapomdp.envs` (or MuJoCo) either: ``gymnasium.make`` does that when it builds one.
"""

from __future__ import annotations

import sys

#: ``typing`` itself costs ~10 ms to import (it brings ``re``): the checkers' idiom instead.
TYPE_CHECKING = False
if TYPE_CHECKING:  # nothing else imported: `import sapomdp` stays ~2 ms
    from collections.abc import Sequence
    from importlib.machinery import ModuleSpec
    from types import ModuleType

DISCRETE_ID = "sapomdp/SharedAutonomy-v0"
CONTINUOUS_ID = "sapomdp/SharedAutonomyContinuous-v0"
ENTRY_POINT = "sapomdp.envs.shared_autonomy:SharedAutonomyEnv"

#: id -> the environment's ``action`` keyword
ENVIRONMENTS = {DISCRETE_ID: "discrete", CONTINUOUS_ID: "continuous"}


def register_environments(gymnasium: ModuleType) -> None:
    """Register both ids with ``gymnasium`` (the imported module); idempotent."""
    for env_id, action in ENVIRONMENTS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(env_id, entry_point=ENTRY_POINT, kwargs={"action": action})


class _RegisterAfterGymnasiumImport:
    """A ``sys.meta_path`` finder that answers for ``gymnasium`` once: it finds the real spec
    (the other finders, itself removed) and makes its loader register the ids after executing
    the module."""

    def find_spec(
        self, name: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> ModuleSpec | None:
        if name != "gymnasium":
            return None
        if self in sys.meta_path:
            sys.meta_path.remove(self)
        spec = _find_spec(name, path, target)
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec  # not installed: the usual ModuleNotFoundError follows
        loader = spec.loader
        execute = loader.exec_module

        def exec_module(module: ModuleType) -> None:
            execute(module)
            register_environments(module)

        loader.exec_module = exec_module  # type: ignore[method-assign]
        return spec


def _find_spec(
    name: str, path: Sequence[str] | None, target: ModuleType | None
) -> ModuleSpec | None:
    """The spec the other ``sys.meta_path`` finders give (what the import system would)."""
    for finder in list(sys.meta_path):
        find_spec = getattr(finder, "find_spec", None)
        spec = None if find_spec is None else find_spec(name, path, target)
        if spec is not None:
            return spec
    return None


def register_when_gymnasium_is_imported() -> None:
    """Register the ids now if gymnasium is imported, else as soon as it is."""
    gymnasium = sys.modules.get("gymnasium")
    if gymnasium is not None:
        register_environments(gymnasium)
    elif not any(isinstance(f, _RegisterAfterGymnasiumImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _RegisterAfterGymnasiumImport())
