"""Least-squares k-step open-loop control (eq. 2.16-2.17, Fig. 2.1).

Without noise the discrete ensemble is linear time-varying in the translations: robot i
moves ``eps_i u_j (cos a_ij, sin a_ij)`` at translation j, with heading
``a_ij = theta_i(0) + eps_i phi (j + 1)``. Stacking those columns gives the
controllability matrix C_k (2n x k); the whole input sequence is the least-squares
(minimum-norm, since k >= 2n makes the system *under*-determined) solution of
``C_k u = q_goal - q_0``, computed with ``numpy.linalg.lstsq``.

Conventions (documented choices):

- Our control step turns first and then translates (as ``ApplyControlLaw`` does), so
  translation j sees ``j + 1`` turns; the thesis' ``B(k)`` uses ``k phi``. Both are the
  same matrix with theta(0) shifted by ``eps phi``.
- Rows are ordered ``x_1, y_1, x_2, y_2, ...`` (the thesis' stacking of ``B_i(k)``).
- **Control effort** is ``sum_j |u_j|``: the total nominal distance commanded [length
  units]. The condition number is ``s_max / s_min`` of C_k's 2n singular values.
- ``lstsq`` runs with numpy's default cutoff ``rcond``: singular values below
  ``max(2n, k) * machine eps * s_max`` are treated as zero (a cut reported as ``rank``).

The plan is computed from the policy's first observation, so :class:`OpenLoopPolicy`
drives any plant; after k translations it keeps turning and translates by 0. The
saturation of the feedback policy does not apply to a planned sequence.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.commands import Command, Translate, Turn
from ..core.contracts import Observation

__all__ = ["OpenLoopPolicy", "Plan", "controllability_matrix", "plan"]


def controllability_matrix(
    theta0: np.ndarray, eps: np.ndarray, phi: float, k: int
) -> np.ndarray:
    """C_k of eq. 2.16 for a turn-first control step, shape (2n, k).

    Parameters
    ----------
    theta0 : (n,) initial headings [rad].
    eps : (n,) wheel scales (known to the planner).
    phi : nominal turn per control step [rad].
    k : number of control steps (columns).

    >>> c = controllability_matrix(np.zeros(1), np.ones(1), np.pi / 2, 2)
    >>> np.round(c, 12).tolist()
    [[0.0, -1.0], [1.0, 0.0]]
    """
    theta0 = np.asarray(theta0, dtype=float)
    eps = np.asarray(eps, dtype=float)
    angle = theta0[:, None] + eps[:, None] * phi * np.arange(1, k + 1)[None, :]
    c = np.empty((2 * len(theta0), k))
    c[0::2] = eps[:, None] * np.cos(angle)
    c[1::2] = eps[:, None] * np.sin(angle)
    return c


@dataclass(frozen=True)
class Plan:
    """A solved input sequence and how well-posed it was.

    Attributes
    ----------
    u : (k,) translations [length units].
    condition_number : s_max / s_min of C_k (inf if C_k is rank deficient).
    rank : numerical rank lstsq used.
    predicted_error : ``||C_k u - (q_goal - q_0)||_2`` [length units].
    control_effort : ``sum |u|`` [length units].
    """

    u: np.ndarray
    condition_number: float
    rank: int
    predicted_error: float
    control_effort: float


def plan(obs: Observation, eps: np.ndarray, phi: float, k: int) -> Plan:
    """Solve eq. 2.17 for the k translations that take ``obs``'s poses to its goals."""
    c = controllability_matrix(obs.theta, eps, phi, k)
    dq = np.stack([obs.goal_x - obs.x, obs.goal_y - obs.y], axis=-1).ravel()
    u, _, rank, sv = np.linalg.lstsq(c, dq, rcond=None)
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    return Plan(
        u=u,
        condition_number=cond,
        rank=int(rank),
        predicted_error=float(np.linalg.norm(c @ u - dq)),
        control_effort=float(np.abs(u).sum()),
    )


class OpenLoopPolicy:
    """Turn by ``phi``, then translate by the planned ``u_j``; plan on the first call.

    Parameters
    ----------
    eps_estimate : (n,) the wheel scales the planner assumes.
    horizon : k, the number of planned translations.
    turn : phi [rad].
    """

    def __init__(self, eps_estimate: np.ndarray, horizon: int, turn: float) -> None:
        self.eps_estimate = np.array(eps_estimate, dtype=float)
        self.horizon = int(horizon)
        self.turn = float(turn)
        self.plan: Plan | None = None
        self.reset()

    def reset(self) -> None:
        """Forget the plan; the next ``act`` plans again from its observation."""
        self.plan = None

    def act(self, obs: Observation) -> Command | None:
        """Control step k: ``Turn(phi)``, then ``Translate(u_k)`` (0 past the horizon)."""
        if self.plan is None:
            if np.ndim(obs.x) != 1:
                raise ValueError("least-squares planning takes one ensemble, shape (n,)")
            self.plan = plan(obs, self.eps_estimate, self.turn, self.horizon)
        if obs.stage == 0:
            return Turn(self.turn)
        if obs.stage > 1:
            return None
        j = obs.step - 1
        return Translate(float(self.plan.u[j]) if 0 <= j < self.horizon else 0.0)

    def report(self) -> dict[str, float | int]:
        """Summary entries: ``condition_number``, ``control_effort``, ``rank``, ..."""
        if self.plan is None:
            return {}
        p = self.plan
        return {
            "horizon": self.horizon,
            "condition_number": p.condition_number,
            "control_effort": p.control_effort,
            "rank": p.rank,
            "predicted_error": p.predicted_error,
        }
