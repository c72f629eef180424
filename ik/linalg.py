"""The SR (damped) inverse, its damping schedule, and the two-level prioritised solve.

SR inverse (Nakamura & Hanafusa): A* = A^T (A A^T + k I)^-1, which minimises
|A x - b|^2 + k |x|^2, so near a singularity it trades a little error for a
bounded solution instead of exploding.

Damping schedule: with sigma a singular value of the (scaled, dimensionless)
task Jacobian and lambda = sigma^2 the eigenvalue of its Gram matrix,
k = floor + k0 (1 - lambda / w0^2)^2 when sigma < w0, else k = floor. The
largest gain sigma / (sigma^2 + k) therefore stays below 1 / (2 sqrt(k0)) at a
singularity. The schedule is smooth in lambda, which is what an
eigendecomposition gives to within rounding (1e-16 of the block's norm): a
schedule in sigma = sqrt(lambda) would turn that rounding into 1e-8 changes of
k at a rank-deficient block (a pose pin on a limb of fewer than six joints),
and the step would not be reproducible beyond 1e-8 rad.

Level 1 is damped *per direction*: A A^T = U diag(sigma^2) U^T is inverted as
U diag(1 / (sigma_i^2 + k(sigma_i))) U^T, so only the weak directions (those
with sigma_i < w0) are damped, and its null-space projector W = I - A^T (A A^T
+ floor I)^-1 A carries the floor alone. A damped projector leaks: level 2 then
moves level 1's links along every damped direction. Damping every direction
by the weakest one's k (the classic SR inverse, in x1 and W alike) let the
pinned feet of the marionette slip 43 mm in `pins_first`, and damping the weak
directions of W still let a 90-DOF tree's feet slip 19 mm; with the floor alone
a direction leaks only where sigma is below about sqrt(floor), where the link
barely moves with it.
Level 2 keeps one k for the block (its solution is not projected further).

A block whose every singular value is at least w0 (G - w0^2 I positive
definite, one Cholesky) is damped by the floor alone, so the eigendecomposition
is skipped there; its sigma is then reported as w0, a lower bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack


@dataclass(frozen=True)
class Damping:
    """Damping schedule of one level: k0 (peak), w0 (threshold on sigma), floor."""

    k0: float = 0.05
    w0: float = 0.1
    floor: float = 1e-6

    def of(self, lam: np.ndarray) -> np.ndarray:
        """k for each Gram eigenvalue lam = sigma^2 (dimensionless)."""
        weak = np.clip(1.0 - lam / (self.w0 * self.w0), 0.0, None)
        return self.floor + self.k0 * weak * weak

    def well_conditioned(self, gram: np.ndarray) -> bool:
        """Whether every eigenvalue of gram is above w0^2 (k is then the floor)."""
        shifted = gram - (self.w0 * self.w0) * np.eye(len(gram))
        return lapack.dpotrf(shifted, lower=0, clean=0)[1] == 0

    def __call__(self, gram: np.ndarray) -> tuple[float, float]:
        """(k, sigma) for the Gram matrix A A^T of a block: sigma its smallest singular
        value, k the schedule's damping there (one k for the whole block)."""
        if gram.shape[0] == 0:
            return self.floor, np.inf
        if self.well_conditioned(gram):
            return self.floor, self.w0
        lam = max(lapack.dsyevd(gram, compute_v=0)[0][0], 0.0)
        return float(self.of(np.array(lam))), float(np.sqrt(lam))

    def inverses(self, gram: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, float]:
        """(task inverse, null-space inverse, largest k, smallest sigma) of a Gram
        matrix A A^T = U diag(sigma^2) U^T: the task inverse damps each direction by
        its own k(sigma_i), the null-space one by the floor alone."""
        if self.well_conditioned(gram):
            inverse = spd_solve(gram + self.floor * np.eye(len(gram)), np.eye(len(gram)))
            return inverse, inverse, self.floor, self.w0
        lam, U, info = lapack.dsyevd(gram, compute_v=1)
        if info != 0 or not np.all(np.isfinite(lam)):
            raise np.linalg.LinAlgError("eigendecomposition of a task block failed")
        lam = np.maximum(lam, 0.0)
        sigma = np.sqrt(lam)
        k = self.of(lam)
        task = (U / (lam + k)) @ U.T
        null = (U / (lam + self.floor)) @ U.T
        return task, null, float(k.max()), float(sigma[0])


def spd_solve(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Solve A X = B for symmetric positive definite A (Cholesky, LAPACK)."""
    c, info = lapack.dpotrf(A, lower=0, clean=0, overwrite_a=0)
    if info != 0:  # only on non-finite input; fall back to least squares
        return np.linalg.lstsq(A, B, rcond=None)[0]
    return lapack.dpotrs(c, B, lower=0)[0]


@dataclass(frozen=True)
class LevelSolution:
    """Joint velocity of a two-level solve, with the damping each level used."""

    qdot: np.ndarray
    primary: np.ndarray  # level 1's part x1 of qdot
    damping: tuple[float, float]
    sigma: tuple[float, float]

    def with_share(self, share: float) -> np.ndarray:
        """qdot with level 2's part scaled by `share`: x1 + share (qdot - x1)."""
        if share == 1.0:
            return self.qdot
        return self.primary + share * (self.qdot - self.primary)


def prioritized_solve(
    J1: np.ndarray,
    v1: np.ndarray,
    J2: np.ndarray,
    v2: np.ndarray,
    diag_weight: np.ndarray,
    diag_target: np.ndarray,
    damping1: Damping,
    damping2: Damping,
) -> LevelSolution:
    """Two-level solve of Yamane & Nakamura, damped at both levels.

        qdot = x1 + W y,   x1 = J1* v1,   W = I - J1^T (J1 J1^T + floor I)^-1 J1,

    J1* damped per direction (see the module docstring),
    and y minimises, with S = J2 W and delta = v2 - J2 x1,

        |S y - delta|^2 + sum_i d_i ((W y)_i - (r_i - x1_i))^2 + k2 |y|^2,

    i.e. y = (S^T S + W D W + k2 I)^-1 (S^T delta + W D (r - x1)). The second
    term is level 2's *diagonal* rows (posture, joint limits: selection rows
    of the identity) with summed weights d and weighted-mean targets r; adding
    them this way is the same least-squares problem as stacking identity rows,
    at a fraction of the cost. Task rows arrive pre-weighted (times sqrt(w)).
    Level 2's damping follows the conditioning of its task rows S alone.
    """
    n = J1.shape[1]
    if J1.shape[0]:
        task, null, k1, s1 = damping1.inverses(J1 @ J1.T)
        x1 = J1.T @ (task @ v1)
        W = -(J1.T @ (null @ J1))
        W.ravel()[:: n + 1] += 1.0
    else:
        k1, s1, x1, W = damping1.floor, np.inf, np.zeros(n), None
    if J2.shape[0]:
        S = J2 if W is None else J2 @ W
        k2, s2 = damping2(S @ S.T)
        A = S.T @ S
        b = S.T @ (v2 - J2 @ x1)
    else:
        k2, s2 = damping2.floor, np.inf
        A, b = np.zeros((n, n)), np.zeros(n)
    c = diag_weight * (diag_target - x1)
    if W is None:
        A.ravel()[:: n + 1] += diag_weight + k2
        b += c
        return LevelSolution(x1 + spd_solve(A, b), x1, (k1, k2), (s1, s2))
    A += (W * diag_weight) @ W
    A.ravel()[:: n + 1] += k2
    b += W @ c
    return LevelSolution(x1 + W @ spd_solve(A, b), x1, (k1, k2), (s1, s2))


def priority_scale(
    primary: np.ndarray, total: np.ndarray, cap: np.ndarray
) -> tuple[np.ndarray, float]:
    """Scale a two-level velocity into |qdot_i| <= cap_i, level 2 first.

    qdot = x1 + s (total - x1) with the largest s in [0, 1] that fits; if x1
    alone does not fit, qdot = s x1 with s < 0 reported as its (negated)
    factor. Scaling everything uniformly instead would let a runaway level 2
    (a drag far out of reach) shrink level 1's pin corrections to nothing.
    Returns (qdot, s); s = 1 means nothing was limited.
    """
    if np.all(np.abs(total) <= cap):
        return total, 1.0
    if np.any(np.abs(primary) > cap):
        k = float(np.min(cap / np.maximum(np.abs(primary), 1e-300)))
        return primary * k, -k
    b = total - primary
    with np.errstate(divide="ignore", invalid="ignore"):
        room = (cap - np.sign(b) * primary) / np.abs(b)
    s = float(np.clip(np.min(room[np.abs(b) > 0]), 0.0, 1.0))
    return primary + s * b, s
