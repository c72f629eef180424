"""Small SO(3) helpers: hat, exponential and logarithm maps, left Jacobian.

A rotation vector r = theta * u (rad) encodes the rotation of angle theta about
the unit axis u. All functions take and return plain numpy arrays.
"""

import numpy as np


def hat(v: np.ndarray) -> np.ndarray:
    """The skew matrix [v]x with hat(a) @ b == cross(a, b)."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def exp(r: np.ndarray) -> np.ndarray:
    """Rotation matrix of the rotation vector r (rad), by Rodrigues' formula."""
    theta = float(np.sqrt(r @ r))
    K = hat(r)
    if theta < 1e-8:
        return np.eye(3) + K + 0.5 * K @ K
    return np.eye(3) + (np.sin(theta) / theta) * K + ((1 - np.cos(theta)) / theta**2) * (K @ K)


def log(R: np.ndarray) -> np.ndarray:
    """Rotation vector (rad, |r| <= pi) of the rotation matrix R; robust near pi."""
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    w = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if c > 0.9999:  # theta / sin(theta) -> 1 + theta^2 / 6
        return w * (1.0 + (1.0 - min(c, 1.0)) / 3.0)
    if c > -0.99:
        theta = np.arccos(c)
        return w * (theta / np.sin(theta))
    # Near pi the antisymmetric part vanishes: read the axis off the symmetric part,
    # (R + R^T) / 2 - c I = (1 - c) u u^T, and take its sign from w = sin(theta) u.
    S = 0.5 * (R + R.T) - c * np.eye(3)
    k = int(np.argmax(np.diag(S)))
    u = S[:, k] / np.sqrt(max(S[k, k], 1e-300))
    u /= np.linalg.norm(u)
    if u @ w < 0:
        u = -u
    return u * np.arctan2(np.linalg.norm(w), c)


_DIAG = np.arange(3)


def log_many(R: np.ndarray) -> np.ndarray:
    """Rotation vectors (k, 3) of a stack of rotation matrices (k, 3, 3)."""
    A = R - R.transpose(0, 2, 1)
    w = 0.5 * A[:, [2, 0, 1], [1, 2, 0]]
    c = 0.5 * (R[:, _DIAG, _DIAG].sum(axis=1) - 1.0)
    theta = np.arccos(np.minimum(np.maximum(c, -1.0), 1.0))
    s = np.sin(theta)
    factor = np.divide(theta, s, out=np.ones_like(theta), where=s > 1e-9)  # theta / sin
    out = w * factor[:, None]
    if (c <= -0.99).any():
        for i in np.flatnonzero(c <= -0.99):
            out[i] = log(R[i])
    return out


def left_jacobian(r: np.ndarray) -> np.ndarray:
    """J_l(r) with omega_world = J_l(r) @ dr/dt for R = exp(r)."""
    theta = float(np.sqrt(r @ r))
    K = hat(r)
    if theta < 1e-6:
        return np.eye(3) + 0.5 * K + (K @ K) / 6.0
    a = (1 - np.cos(theta)) / theta**2
    b = (theta - np.sin(theta)) / theta**3
    return np.eye(3) + a * K + b * (K @ K)
