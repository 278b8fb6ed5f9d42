"""Export a decision's search tree — POMCP's or DESPOT's — as JSON and Graphviz DOT.

Reads the read-only views the planners hand out after a decision
(:meth:`~sapomdp.solvers.pomcp.FastPOMCPPlanner.last_tree`,
:meth:`~sapomdp.solvers.despot.DESPOTPlanner.last_tree`); nothing here changes a search.

The tree alternates belief nodes (a history; the root is the current belief) and action nodes
(a belief node and an action). Per node:

- POMCP: ``visits`` (simulations through it) and, at action nodes, ``q`` (the mean discounted
  return) with ``q_interval``, UCB1's exploration interval ``q ± c·sqrt(ln N(h) / N(h, a))``
  (the width the search itself used to choose; not a statistical confidence interval). The
  belief at a belief node is the histogram of the hidden states the simulations carried through
  it (:func:`pomcp_particle_beliefs`); the root's is the exact belief.
- DESPOT: ``scenarios`` (|Φ_b|, the scenarios consistent with the history; they play the role
  of visits) and, at action nodes, ``q_interval`` = [lower, upper] bound of Q(b, a) and ``q`` =
  the lower bound (the one DESPOT acts on), both per unit weight (the node's weighted,
  root-discounted sums divided by ``γ^depth·|Φ_b|/K``); the belief is the histogram of the
  scenarios' states.

Limits: ``max_depth`` belief levels below the root (0 = the root and its actions only) and
``min_visits`` (action and belief nodes with fewer visits or scenarios are left out; the
children that are left out are counted in ``omitted_children``).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections import Counter, defaultdict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, Generic

import numpy as np

from sapomdp.core.pomdp import GenerativePOMDP, SamplableBelief, StateT
from sapomdp.core.sparse import TabularModel
from sapomdp.solvers.despot import DESPOTTreeView
from sapomdp.solvers.pomcp import (
    POMCPPlanner,
    POMCPSolver,
    RandomStream,
    SearchBackend,
    SearchTree,
    TreeView,
)
from sapomdp.solvers.tabular_compiled import determinized_step, tabular_data


class TreeFormat(StrEnum):
    JSON = "json"
    DOT = "dot"


class TreePlanner(StrEnum):
    """Whose search tree to export: POMCP's (a recorded shared-autonomy run, replayed) or
    DESPOT's (a tabular ``.pomdp`` model, an episode simulated to the decision)."""

    POMCP = "pomcp"
    DESPOT = "despot"


@dataclass(frozen=True)
class ExportLimits:
    """How much of a tree to export.

    Attributes:
        max_depth: belief levels below the root (0: the root and its action nodes).
        min_visits: leave out nodes with fewer visits (POMCP) or scenarios (DESPOT).
    """

    max_depth: int = 3
    min_visits: int = 1

    def __post_init__(self) -> None:
        if self.max_depth < 0:
            raise ValueError(f"max_depth must be >= 0, got {self.max_depth}")
        if self.min_visits < 0:
            raise ValueError(f"min_visits must be >= 0, got {self.min_visits}")


#: A belief as object (state) name → probability.
BeliefDict = dict[str, float]


class _ParticleRecordingPlanner(POMCPPlanner[StateT], Generic[StateT]):
    """The reference search, counting the hidden part of every state a simulation carries
    into a node (POMCP's particles at that node). Same search, same tree."""

    def __init__(
        self,
        solver: POMCPSolver,
        model: GenerativePOMDP[StateT],
        rng: np.random.Generator,
        hidden_of: Callable[[StateT], int],
    ) -> None:
        super().__init__(solver, model, rng)
        self._hidden_of = hidden_of
        self.particles: defaultdict[int, Counter[int]] = defaultdict(Counter)

    def _simulate(self, tree: SearchTree, state: StateT, node: int, depth: int) -> float:
        if depth < self._depth:  # the search counts a visit here (deeper returns at once)
            self.particles[node][self._hidden_of(state)] += 1
        return super()._simulate(tree, state, node, depth)


def pomcp_particle_beliefs(
    solver: POMCPSolver,
    model: GenerativePOMDP[StateT],
    rng: np.random.Generator,
    belief: SamplableBelief[StateT],
    hidden_of: Callable[[StateT], int],
    hidden_names: Sequence[str],
) -> tuple[TreeView, dict[int, BeliefDict]]:
    """Re-run one decision with the reference (Python) search and return its tree and, per
    node, the histogram of the hidden states its simulations carried (normalised).

    ``rng`` must be in the state the planner's generator had before that decision (a copy);
    with ``random_stream = per_decision`` the reference search then builds the same tree as
    the compiled one (same visits, same values), which the caller can check against the
    planner's own :class:`TreeView`.
    """
    reference = dataclasses.replace(
        solver, backend=SearchBackend.PYTHON, random_stream=RandomStream.PER_DECISION
    )
    planner = _ParticleRecordingPlanner(reference, model, rng, hidden_of)
    planner.action_info(belief)
    beliefs: dict[int, BeliefDict] = {}
    for node, counts in planner.particles.items():
        total = sum(counts.values())
        beliefs[node] = {hidden_names[h]: counts[h] / total for h in sorted(counts)}
    return planner.last_tree(), beliefs


def _ucb_interval(q: float, node_visits: int, visits: int, c: float) -> list[float]:
    """``q ± c·sqrt(ln N(h) / N(h, a))`` for an action tried ``visits`` ≥ 1 times."""
    width = c * math.sqrt(math.log(node_visits) / visits)
    return [q - width, q + width]


def pomcp_tree_json(
    view: TreeView,
    action_names: Sequence[str],
    observation_names: Sequence[str],
    *,
    limits: ExportLimits = ExportLimits(),
    root_belief: Mapping[str, float] | None = None,
    node_beliefs: Mapping[int, Mapping[str, float]] | None = None,
    simulations: int | None = None,
) -> dict[str, Any]:
    """The POMCP tree as a JSON-ready dict (module docstring): ``kind``, ``simulations``,
    ``exploration_constant``, ``limits``, ``nodes`` (the tree's size) and ``root``."""
    children: dict[tuple[int, int], list[tuple[int, int]]] = defaultdict(list)
    for node, action, obs, child in view.edges.tolist():
        children[(node, action)].append((obs, child))
    c = view.exploration_constant

    def belief_node(node: int, depth: int, observation: int | None) -> dict[str, Any]:
        out: dict[str, Any] = {"id": node, "type": "belief"}
        if observation is not None:
            out["observation"] = observation_names[observation]
        out["visits"] = int(view.node_visits[node])
        belief = root_belief if node == 0 else (node_beliefs or {}).get(node)
        if belief is not None:
            out["belief"] = {k: round(float(v), 12) for k, v in belief.items()}
        if depth > limits.max_depth:
            return out
        actions, omitted = [], 0
        for a, name in enumerate(action_names):
            visits = int(view.action_visits[node, a])
            if visits == 0 or visits < limits.min_visits:
                omitted += visits > 0
                continue
            q = float(view.action_values[node, a])
            entry: dict[str, Any] = {
                "type": "action",
                "action": name,
                "visits": visits,
                "q": q,
                "q_interval": _ucb_interval(q, int(view.node_visits[node]), visits, c),
            }
            kids, skipped = [], 0
            if depth < limits.max_depth:
                for obs, child in sorted(children.get((node, a), [])):
                    if view.node_visits[child] < max(limits.min_visits, 1):
                        skipped += 1
                        continue
                    kids.append(belief_node(child, depth + 1, obs))
            else:
                skipped = len(children.get((node, a), []))
            entry["children"] = kids
            entry["omitted_children"] = skipped
            actions.append(entry)
        out["children"] = actions
        out["omitted_children"] = omitted
        return out

    return {
        "kind": "pomcp",
        "simulations": int(view.node_visits[0]) if simulations is None else simulations,
        "exploration_constant": c,
        "limits": dataclasses.asdict(limits),
        "nodes": int(view.node_visits.shape[0]),
        "root": belief_node(0, 0, None),
    }


def _histogram(states: Sequence[int], state_names: Sequence[str]) -> BeliefDict:
    counts = Counter(states)
    total = sum(counts.values())
    return {state_names[s]: counts[s] / total for s in sorted(counts)}


def despot_tree_json(
    view: DESPOTTreeView,
    model: TabularModel,
    *,
    limits: ExportLimits = ExportLimits(),
) -> dict[str, Any]:
    """The DESPOT tree as a JSON-ready dict (module docstring); ``model`` is the tabular model
    the planner searched (its names and its determinised step give each child's observation).
    """
    data = tabular_data(model)
    ints, floats = np.asarray(data.ints, np.int64), np.asarray(data.floats, np.float64)
    n_a, gamma = view.n_actions, float(model.discount)
    k_total = int(view.streams.shape[0])
    node, q = view.node, view.q
    state_names = [str(x) for x in model.state_labels]
    action_names = [str(x) for x in model.action_labels]
    obs_names = [str(x) for x in model.observation_labels]

    def particles(n: int) -> tuple[list[int], list[int]]:
        first, count = int(node["first"][n]), int(node["count"][n])
        return (
            view.p_scenario[first : first + count].tolist(),
            view.p_state[first : first + count].tolist(),
        )

    def observation(parent: int, action: int, child: int) -> int:
        scenario = int(view.p_scenario[int(node["first"][child])])
        scenarios, states = particles(parent)
        state = states[scenarios.index(scenario)]
        u = view.streams[scenario, int(node["depth"][parent])]
        _, obs, _ = determinized_step(ints, floats, state, action, float(u[0]), float(u[1]))
        return int(obs)

    def per_unit(value: float, n: int) -> float:
        weight = gamma ** int(node["depth"][n]) * int(node["count"][n]) / k_total
        return float(value) / weight

    def belief_node(n: int, depth: int, obs: int | None) -> dict[str, Any]:
        _, states = particles(n)
        out: dict[str, Any] = {"id": n, "type": "belief"}
        if obs is not None:
            out["observation"] = obs_names[obs]
        out["scenarios"] = int(node["count"][n])
        out["value_interval"] = [per_unit(node["lower"][n], n), per_unit(node["upper"][n], n)]
        out["belief"] = _histogram(states, state_names)
        if depth > limits.max_depth or not node["expanded"][n]:
            out["children"], out["omitted_children"] = [], 0
            return out
        actions = []
        for a in range(n_a):
            slot = n * n_a + a
            lo, up = per_unit(q["lower"][slot], n), per_unit(q["upper"][slot], n)
            first, count = int(q["first"][slot]), int(q["count"][slot])
            kids, skipped = [], 0
            for child in view.q_children[first : first + count].tolist():
                if depth >= limits.max_depth or node["count"][child] < limits.min_visits:
                    skipped += 1
                    continue
                kids.append(belief_node(child, depth + 1, observation(n, a, child)))
            actions.append(
                {
                    "type": "action",
                    "action": action_names[a],
                    "scenarios": int(node["count"][n]),
                    "q": lo,
                    "q_interval": [lo, up],
                    "children": kids,
                    "omitted_children": skipped,
                }
            )
        out["children"], out["omitted_children"] = actions, 0
        return out

    return {
        "kind": "despot",
        "scenarios": k_total,
        "limits": dataclasses.asdict(limits),
        "nodes": int(node["count"].shape[0]),
        "root": belief_node(0, 0, None),
    }


def _dot_quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _fmt(x: float) -> str:
    return f"{x:.3g}"


def tree_dot(tree: Mapping[str, Any]) -> str:
    """Graphviz DOT of an exported tree (:func:`pomcp_tree_json`, :func:`despot_tree_json`):
    belief nodes as ellipses (observation, visits or scenarios, belief), action nodes as boxes
    (action, visits, Q and its interval)."""
    count = "scenarios" if tree["kind"] == "despot" else "visits"
    lines = [f"digraph {tree['kind']}_tree {{", "  node [fontname=Helvetica fontsize=10];"]
    counter = iter(range(1 << 62))

    def add_belief(b: Mapping[str, Any]) -> str:
        name = f"b{b['id']}"
        label = [f"{'root' if 'observation' not in b else 'o = ' + b['observation']}"]
        label.append(f"{count} {b[count]}")
        if "belief" in b:
            label.append(" ".join(f"{k} {v:.2f}" for k, v in b["belief"].items()))
        if b.get("omitted_children"):
            label.append(f"(+{b['omitted_children']} actions left out)")
        lines.append(f"  {name} [shape=ellipse label={_dot_quote(chr(10).join(label))}];")
        for action in b.get("children", []):
            a_name = f"a{next(counter)}"
            lo, hi = action["q_interval"]
            label_a = [
                str(action["action"]),
                f"{count} {action[count]}  Q {_fmt(action['q'])}",
                f"[{_fmt(lo)}, {_fmt(hi)}]",
            ]
            if action.get("omitted_children"):
                label_a.append(f"(+{action['omitted_children']} left out)")
            text = _dot_quote(chr(10).join(label_a))
            lines.append(f"  {a_name} [shape=box label={text}];")
            lines.append(f"  {name} -> {a_name};")
            for child in action["children"]:
                lines.append(f"  {a_name} -> {add_belief(child)};")
        return name

    add_belief(tree["root"])
    lines.append("}")
    return "\n".join(lines) + "\n"


def render_tree(tree: Mapping[str, Any], fmt: TreeFormat) -> str:
    """The exported tree as text in ``fmt``."""
    if fmt is TreeFormat.DOT:
        return tree_dot(tree)
    return json.dumps(tree, indent=2) + "\n"
