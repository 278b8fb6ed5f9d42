"""The compiled DESPOT search (Somani, Ye, Hsu & Lee 2013; Ye et al. 2017) on a tabular model's
flat arrays (:mod:`sapomdp.solvers.tabular_compiled`), without regularisation (λ = 0).

``K`` scenarios fix a start state and, per depth, the two uniforms that select the successor and
the observation, so every action sequence has one deterministic outcome per scenario and the
tree (a DESPOT) holds at each belief node the scenarios consistent with its history. Bounds are
weighted sums over a node's scenarios (weight ``1/K``), discounted to the root
(``γ^depth``): the upper bound from the MDP values of the scenarios' states, the lower bound from
the best blind policy ("always do ``a``", exact per-state values) for the node's scenarios and,
with a default policy (``policy[s]``, e.g. the MDP-greedy action), also from running it on the
node's scenarios as one set to the depth limit: at every step the action is ``policy`` of the
set's most frequent non-terminal state (the DESPOT library's ``MODE-MDP`` default policy, its
lower bound for Tag); one action sequence for the node's scenarios, so a valid lower bound.
The node's lower bound is the larger of the two.

A trial descends from the root along the action with the best upper bound and the child with
the largest weighted excess uncertainty ``WEU(b) = (U(b) − L(b)) − ξ·|Φ_b|/K·(U(b₀) − L(b₀))``,
expanding leaves one level (every action, every scenario), until the depth limit or
``WEU ≤ 0``; on the way back each node takes ``L = max(L, max_a L(b, a))`` and
``U = min(U, max_a U(b, a))``. The root acts on the best lower bound.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sapomdp.solvers.tabular_compiled import (
    N_OBSERVATIONS_SLOT,
    TERMINAL_SLOT,
    determinized_step,
)

IntArray = NDArray[np.int64]
FloatArray = NDArray[np.float64]
#: The particle pool's scenario and state entries (int32: half the memory of a large tree).
ParticleArray = NDArray[np.int32]

#: :func:`despot_trials` statuses: the trials ran; the particle pool is full; the node pool is.
RAN, PARTICLES_FULL, NODES_FULL = 0, 1, 2


@njit(cache=True, error_model="numpy")
def _policy_value(
    ints: IntArray,
    floats: FloatArray,
    discount: float,
    streams: FloatArray,
    policy: IntArray,
    first: int,
    count: int,
    depth: int,
    p_scenario: ParticleArray,
    p_state: ParticleArray,
    states: IntArray,
    tally: IntArray,
) -> float:
    """The undiscounted-at-``depth`` return summed over the scenarios ``first .. first +
    count − 1`` of running the default policy on them as one set from ``depth`` to the streams'
    end: each step takes ``policy`` of the set's most frequent non-terminal state (ties: the
    first in particle order) and steps every scenario with its own uniforms. ``states`` (≥
    ``count``) and ``tally`` (``S`` zeros, left zero) are scratch."""
    terminal = ints[TERMINAL_SLOT]
    for i in range(count):
        states[i] = p_state[first + i]
    total, disc = 0.0, 1.0
    for d in range(depth, streams.shape[1]):
        mode, best = -1, 0
        for i in range(count):
            s = states[i]
            if ints[terminal + s] == 0:
                tally[s] += 1
                if tally[s] > best:
                    mode, best = s, tally[s]
        for i in range(count):
            tally[states[i]] = 0
        if mode < 0:
            break  # every scenario has ended
        a = policy[mode]
        reward = 0.0
        for i in range(count):
            k = p_scenario[first + i]
            s2, _, r = determinized_step(ints, floats, states[i], a, streams[k, d, 0],
                                         streams[k, d, 1])  # fmt: skip
            states[i] = s2
            reward += r
        total += disc * reward
        disc *= discount
    return total


@njit(cache=True, error_model="numpy")
def _init_bounds(
    node: int,
    depth_discount: float,
    weight: float,
    p_state: ParticleArray,
    node_first: IntArray,
    node_count: IntArray,
    blind: FloatArray,
    v_upper: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    totals: FloatArray,
    ints: IntArray,
    floats: FloatArray,
    discount: float,
    streams: FloatArray,
    policy: IntArray,
    depth: int,
    p_scenario: ParticleArray,
    states: IntArray,
    tally: IntArray,
) -> None:
    """Set ``lower[node]`` (the best blind policy over the node's scenarios, or the default
    ``policy``'s return on them (:func:`_policy_value`) if larger; ``policy`` empty: none)
    and ``upper[node]`` (their MDP values), discounted by ``depth_discount``; ``totals`` is
    scratch of ``A`` floats, ``states`` and ``tally`` :func:`_policy_value`'s."""
    n_a = blind.shape[1]
    totals[:] = 0.0
    for p in range(node_first[node], node_first[node] + node_count[node]):
        row = blind[p_state[p]]
        for a in range(n_a):
            totals[a] += row[a]
    best = totals.max()
    if policy.shape[0] > 0:
        value = _policy_value(
            ints, floats, discount, streams, policy, node_first[node], node_count[node],
            depth, p_scenario, p_state, states, tally,
        )  # fmt: skip
        best = max(best, value)
    up = 0.0
    for p in range(node_first[node], node_first[node] + node_count[node]):
        up += v_upper[p_state[p]]
    lower[node] = depth_discount * weight * best
    upper[node] = max(depth_discount * weight * up, lower[node])


@njit(cache=True, error_model="numpy")
def despot_trials(
    ints: IntArray,
    floats: FloatArray,
    discount: float,
    streams: FloatArray,
    blind: FloatArray,
    v_upper: FloatArray,
    policy: IntArray,
    xi: float,
    gap_tolerance: float,
    max_depth: int,
    n_trials: int,
    sizes: IntArray,
    p_scenario: ParticleArray,
    p_state: ParticleArray,
    node_first: IntArray,
    node_count: IntArray,
    node_depth: IntArray,
    node_parent: IntArray,
    node_expanded: IntArray,
    lower: FloatArray,
    upper: FloatArray,
    q_reward: FloatArray,
    q_lower: FloatArray,
    q_upper: FloatArray,
    q_first_child: IntArray,
    q_n_children: IntArray,
    q_children: IntArray,
    next_state: IntArray,
    next_obs: IntArray,
    tally: IntArray,
) -> tuple[int, int]:
    """Run up to ``n_trials`` trials on the tree held by the arrays; returns ``(trials run,
    status)``: :data:`RAN` (the trials ran, or the root's gap closed to ``gap_tolerance``),
    :data:`PARTICLES_FULL` or :data:`NODES_FULL` (the particle or the node pool has no room for
    the next expansion: that trial stopped there and was backed up; grow the pool and call
    again).

    ``sizes = [nodes, particles, child slots]`` in use (updated here); node 0 is the root,
    children of (node, action) ``q = node·A + a`` are ``q_children[q_first_child[q] :][:
    q_n_children[q]]``;
    whose particles (scenario ``p_scenario``, state ``p_state``) and bounds the caller set.
    ``streams[k, d]`` holds
    scenario ``k``'s two uniforms at depth ``d``; ``blind[s, a]`` the blind policies' values,
    ``v_upper[s]`` the MDP values (an upper bound) and ``policy[s]`` the default policy (empty:
    none; :func:`_init_bounds`). ``next_state`` and ``next_obs`` are scratch of at least ``K``
    entries (one expansion's successors), ``tally`` ``S`` zeros.
    """
    n_a = blind.shape[1]
    n_obs = ints[N_OBSERVATIONS_SLOT]
    k_total = streams.shape[0]
    weight = 1.0 / k_total
    node_cap, part_cap, child_cap = node_first.shape[0], p_state.shape[0], q_children.shape[0]
    obs_count = np.zeros(n_obs, np.int64)
    obs_node = np.zeros(n_obs, np.int64)
    totals = np.zeros(n_a)
    done, status = 0, RAN
    while done < n_trials and status == RAN:
        if upper[0] - lower[0] <= gap_tolerance:
            break
        cur = 0
        while node_depth[cur] < max_depth:
            if node_expanded[cur] == 0:
                count = node_count[cur]
                if sizes[1] + n_a * count > part_cap:
                    status = PARTICLES_FULL
                    break
                if sizes[0] + n_a * n_obs > node_cap or sizes[2] + n_a * n_obs > child_cap:
                    status = NODES_FULL
                    break
                d = node_depth[cur]
                gamma_d = discount**d
                for a in range(n_a):
                    q = cur * n_a + a
                    reward = 0.0
                    obs_count[:] = 0
                    for i in range(count):
                        p = node_first[cur] + i
                        k = p_scenario[p]
                        s2, o, r = determinized_step(
                            ints, floats, p_state[p], a, streams[k, d, 0], streams[k, d, 1]
                        )
                        next_state[i], next_obs[i] = s2, o
                        obs_count[o] += 1
                        reward += r
                    q_reward[q] = gamma_d * weight * reward
                    q_first_child[q] = sizes[2]
                    start = sizes[1]
                    for o in range(n_obs):
                        if obs_count[o] == 0:
                            continue
                        child = sizes[0]
                        sizes[0] += 1
                        obs_node[o] = child
                        node_first[child] = start
                        node_count[child] = 0
                        node_depth[child] = d + 1
                        node_parent[child] = q
                        node_expanded[child] = 0
                        start += obs_count[o]
                        q_children[sizes[2]] = child
                        sizes[2] += 1
                    q_n_children[q] = sizes[2] - q_first_child[q]
                    for i in range(count):
                        child = obs_node[next_obs[i]]
                        p = node_first[child] + node_count[child]
                        p_scenario[p] = p_scenario[node_first[cur] + i]
                        p_state[p] = next_state[i]
                        node_count[child] += 1
                    sizes[1] = start
                    lo, up = q_reward[q], q_reward[q]
                    for j in range(q_first_child[q], sizes[2]):
                        child = q_children[j]
                        _init_bounds(
                            child, gamma_d * discount, weight, p_state, node_first, node_count,
                            blind, v_upper, lower, upper, totals, ints, floats, discount,
                            streams, policy, d + 1, p_scenario, next_state, tally,
                        )  # fmt: skip
                        lo += lower[child]
                        up += upper[child]
                    q_lower[q], q_upper[q] = lo, up
                node_expanded[cur] = 1
                _update(cur, n_a, lower, upper, q_lower, q_upper)
            best_a, best_u = 0, -np.inf
            for a in range(n_a):
                if q_upper[cur * n_a + a] > best_u:
                    best_a, best_u = a, q_upper[cur * n_a + a]
            q = cur * n_a + best_a
            last = q_first_child[q] + q_n_children[q]
            gap_root = upper[0] - lower[0]
            nxt, best_weu = -1, 0.0
            for j in range(q_first_child[q], last):
                child = q_children[j]
                weu = upper[child] - lower[child] - xi * node_count[child] * weight * gap_root
                if weu > best_weu:
                    nxt, best_weu = child, weu
            if nxt < 0:
                break
            cur = nxt
        # back up from cur to the root
        while cur != 0:
            q = node_parent[cur]
            parent = q // n_a
            for a in range(n_a):
                qa = parent * n_a + a
                lo, up = q_reward[qa], q_reward[qa]
                for j in range(q_first_child[qa], q_first_child[qa] + q_n_children[qa]):
                    lo += lower[q_children[j]]
                    up += upper[q_children[j]]
                q_lower[qa], q_upper[qa] = lo, up
            _update(parent, n_a, lower, upper, q_lower, q_upper)
            cur = parent
        done += 1
    return done, status


@njit(cache=True, error_model="numpy")
def _update(
    node: int, n_a: int, lower: FloatArray, upper: FloatArray, q_lower: FloatArray,
    q_upper: FloatArray,
) -> None:  # fmt: skip
    best_l, best_u = -np.inf, -np.inf
    for a in range(n_a):
        best_l = max(best_l, q_lower[node * n_a + a])
        best_u = max(best_u, q_upper[node * n_a + a])
    lower[node] = max(lower[node], best_l)
    upper[node] = max(min(upper[node], best_u), lower[node])
