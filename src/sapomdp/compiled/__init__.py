"""The compiled-model contract: what a model provides to be searched by the compiled kernels.

A model that wants the compiled backend writes its generative step as ``@njit`` functions beside
its Python definition (for instance :mod:`sapomdp.problems.tiger_compiled`,
:mod:`sapomdp.autonomy.compiled_dynamics`), registers them for its own ``NamedTuple`` of arrays
(:func:`sapomdp.compiled.dynamics.register_dynamics`) and describes itself as a
:class:`sapomdp.compiled.model.CompiledModel` through ``compiled_model()``. That is all: the
solvers (:mod:`sapomdp.solvers.pomcp_numba`) make the cached entry point that binds their kernel
to the model, so models import this layer only, never ``solvers``.

:mod:`~sapomdp.compiled.model` (the description, NumPy only) and
:mod:`~sapomdp.compiled.dynamics` (the registration, numba) are separate modules so that a
model's Python definition can name :class:`~sapomdp.compiled.model.CompiledModel` without
importing numba.
"""
