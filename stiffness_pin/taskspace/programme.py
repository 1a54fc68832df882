"""The dynamic programme of a path: one state per point, chosen over the whole path.

At point ``i`` the candidate states ``s`` (rotations φ about the free axis, and IK branches when
they may switch) have the index ``c_i(s)`` (``inf`` for an infeasible state: out of reach, past
the joint limits or ``max_condition``) and configurations ``q_i(s)``. The programme is::

    min over s_0 … s_{N-1} of   Σ_i c_i(s_i) + λ Σ_i |q_{i+1}(s_{i+1}) ⊖ q_i(s_i)|²

solved exactly by the Viterbi recursion ``V_0 = c_0``, ``V_i(t) = c_i(t) + min_s (V_{i-1}(s) +
λ D_i(s, t))`` and back-tracking, in ``O(N S²)`` operations (``D_i`` the squared joint steps).
λ (``smoothness``, m/N per rad²) trades stiffness for continuity: λ = 0 is the pointwise best.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConvergenceError, InvalidInputError
from ..robot import Robot


def joint_steps(robot: Robot, Q: np.ndarray) -> np.ndarray:
    """``D`` (N-1, S, S): ``D[i, s, t] = |Q[i+1, t] ⊖ Q[i, s]|²`` (rad²) for the states ``Q``
    (N, S, nq), ``inf`` where a state is missing (NaN rows)."""
    Q = np.asarray(Q, dtype=float)
    N, S, nq = Q.shape
    if robot.nq == robot.nv:  # revolute and prismatic joints: ⊖ is a subtraction
        diff = Q[1:, None, :, :] - Q[:-1, :, None, :]
        D = np.einsum("istk,istk->ist", diff, diff)
    else:
        D = np.full((max(N - 1, 0), S, S), np.inf)
        ok = ~np.isnan(Q).any(axis=2)
        for i in range(N - 1):
            for s in np.flatnonzero(ok[i]):
                for t in np.flatnonzero(ok[i + 1]):
                    d = _difference(robot, Q[i, s], Q[i + 1, t])
                    D[i, s, t] = d @ d
    return np.where(np.isnan(D), np.inf, D)


def _difference(robot: Robot, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    import pinocchio as pin

    return pin.difference(robot.model, q0, q1)


def check_smoothness(smoothness) -> float:
    if isinstance(smoothness, bool) or not isinstance(smoothness, (int, float, np.integer,
                                                                   np.floating)) \
            or not np.isfinite(smoothness) or smoothness < 0:
        raise InvalidInputError(f"smoothness must be a finite number >= 0 (λ, m/N per rad²); "
                                f"got {smoothness!r}")
    return float(smoothness)


def objective(index, cost: np.ndarray, steps: np.ndarray, smoothness: float) -> float:
    """``Σ c_i(s_i) + λ Σ D_i(s_i, s_{i+1})`` of the state sequence ``index`` (N,)."""
    index = np.asarray(index, dtype=int)
    total = float(cost[np.arange(cost.shape[0]), index].sum())
    if smoothness and index.size > 1:
        total += smoothness * float(steps[np.arange(index.size - 1), index[:-1], index[1:]].sum())
    return total


def plan(cost, steps, smoothness: float) -> tuple[np.ndarray, float]:
    """The state sequence that minimises :func:`objective` (the Viterbi recursion).

    Parameters
    ----------
    cost
        ``c_i(s)`` (N, S), ``inf`` for an infeasible state.
    steps
        ``D_i(s, t)`` (N-1, S, S), the squared joint steps (:func:`joint_steps`).
    smoothness
        λ ≥ 0.

    Returns
    -------
    tuple
        ``(index (N,), objective)``; ties go to the lowest state index.

    Raises
    ------
    ConvergenceError
        No sequence of feasible states exists (every state of a point infeasible).
    """
    cost = np.asarray(cost, dtype=float)
    lam = check_smoothness(smoothness)
    N, S = cost.shape
    V = cost[0].copy()
    back = np.zeros((N, S), dtype=int)
    for i in range(1, N):
        total = V[:, None] + (lam * steps[i - 1] if lam else np.zeros((S, S)))
        back[i] = np.argmin(total, axis=0)
        V = total[back[i], np.arange(S)] + cost[i]
    if not np.isfinite(V).any():
        empty = np.flatnonzero(~np.isfinite(cost).any(axis=1))
        where = f" (point {int(empty[0])} has no feasible state)" if empty.size else ""
        raise ConvergenceError(f"no feasible sequence of states along the path{where}")
    index = np.empty(N, dtype=int)
    index[-1] = int(np.argmin(V))
    for i in range(N - 1, 0, -1):
        index[i - 1] = back[i, index[i]]
    return index, float(V[index[-1]])


__all__ = ["check_smoothness", "joint_steps", "objective", "plan"]
