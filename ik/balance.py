"""Balance: the centre of mass kept over the support polygon, as the solver's constraint.

The support polygon is the convex hull of the ground (xy) footprints of the
support links' shapes at the step's q, its edges n_k . x <= b_k (n_k unit,
world frame). With the CoM's ground projection c, each edge's slack is

    s_k = b_k - margin - n_k . c        (m; >= 0 inside the shrunk polygon)

and a step that would shrink it faster than s_k' = -g (s_k - STOP_M), g = min(gain
dt, 1) / dt (toward the edge, or back in to it), gets the row

    n_k^T J_c qdot = g (s_k - STOP_M),     J_c the CoM's linear velocity rows (x, y),

above every task, weighted and divided by the model's length like the contact
rows (ik.collision.ContactGuard): the step is solved again with it, so a drag
that would tip the puppet stops where balance allows, and the pins still hold.
Rows come and go with the motion, as the contact rows do.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from .errors import SolverError
from .model import Kinematics, Model
from .shapes import Shape

STOP_M = 1e-3  # the rows aim this far inside the margin: they are linear, the CoM's path is not
# Edges are watched only while the CoM is nearer than this (m): no step at a joint's
# speed moves a CoM that far, and a puppet well inside its feet pays one FK a step.
WATCH_M = 0.02


def footprint(shape: Shape, pose: np.ndarray) -> np.ndarray:
    """(k, 2) ground points whose hull holds the shape's footprint (world, m): its
    core's corners, each ringed by the sweep radius (16 points a ring)."""
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    core = pose[:3, 3] + (corners * shape.half) @ pose[:3, :3].T
    if shape.radius <= 0:
        return core[:, :2]
    angles = np.arange(16) * (np.pi / 8)
    ring = shape.radius * np.column_stack((np.cos(angles), np.sin(angles)))
    return (core[:, None, :2] + ring[None, :, :]).reshape(-1, 2)


TURN_RAD = 1e-3  # corners turning less than this are dropped (see _corners)


def _corners(hull: np.ndarray) -> np.ndarray:
    """A counter-clockwise hull's corners less those where it turns by under TURN_RAD:
    two feet side by side, a servo tick apart, have toes almost in one line, and an
    edge for each would give two almost equal rows and a singular level 1. Dropping
    such a corner shrinks the polygon by at most TURN_RAD times an edge's length."""
    corners = list(hull)
    k = 0
    while len(corners) > 3 and k < len(corners):
        a, b, c = corners[k - 1], corners[k], corners[(k + 1) % len(corners)]
        u, w = b - a, c - b
        turn = np.arctan2(u[0] * w[1] - u[1] * w[0], u @ w)
        if abs(turn) < TURN_RAD:
            corners.pop(k)
        else:
            k += 1
    return np.array(corners)


def _edges(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(outward unit normals (k, 2), offsets (k,)) of a counter-clockwise polygon's edges."""
    d = np.roll(corners, -1, axis=0) - corners
    normals = np.column_stack((d[:, 1], -d[:, 0])) / np.linalg.norm(d, axis=1)[:, None]
    return normals, np.einsum("kx,kx->k", normals, corners)


class Balance:
    """The CoM over the support links' footprints, shrunk by `margin` (m); gain (1/s)
    and weight as the contact rows'; length: the model's (m)."""

    def __init__(self, model: Model, support: tuple[str, ...], margin: float,
                 gain: float, weight: float) -> None:  # fmt: skip
        if not support:
            raise SolverError("balance needs at least one support link (or None: off)")
        if not (np.isfinite(margin) and margin >= 0):
            raise SolverError(f"balance margin must be >= 0 m, not {margin!r}")
        for link in support:
            model.link_index(link)
        if not model.mass > 0:
            raise SolverError(f"balance needs mass: the URDF of '{model.name}' has no <inertial>")
        self.shapes = [s for s in model.shapes if s.link in support]
        bare = sorted(set(support) - {s.link for s in self.shapes})
        if bare:
            raise SolverError(f"support link {bare[0]!r} has no collision or visual shape")
        self.model, self.support, self.margin = model, tuple(support), float(margin)
        self.gain, self.weight = gain, weight
        self._links = [model.link_index(s.link) for s in self.shapes]
        self._hull: tuple[bytes, tuple[np.ndarray, np.ndarray]] | None = None  # by poses

    def edges(self, kin: Kinematics) -> tuple[np.ndarray, np.ndarray]:
        """(normals (k, 2), offsets (k,)): the support polygon n . x <= b at kin (m)."""
        poses = kin.poses()[self._links]
        key = np.round(poses, 12).tobytes()  # pinned feet: the same hull, step after step
        if self._hull is not None and self._hull[0] == key:
            return self._hull[1]
        pairs = zip(self.shapes, poses, strict=True)
        points = np.vstack([footprint(shape, T @ shape.origin) for shape, T in pairs])
        try:
            hull = ConvexHull(points)
        except QhullError as error:  # a degenerate footprint: a line or a point
            raise SolverError(f"the support {self.support} has no area on the ground") from error
        edges = _edges(_corners(points[hull.vertices]))
        self._hull = (key, edges)
        return edges

    def polygon(self, kin: Kinematics) -> np.ndarray:
        """(k, 2) the support polygon's corners, counter-clockwise (world, m), not shrunk."""
        poses = kin.poses()
        pairs = zip(self.shapes, self._links, strict=True)
        points = np.vstack([footprint(s, poses[i] @ s.origin) for s, i in pairs])
        return _corners(points[ConvexHull(points).vertices])

    def slack(self, kin: Kinematics) -> float:
        """The least slack s_k at kin (m): how far inside the shrunk polygon the CoM's
        ground projection is (negative: outside)."""
        normals, offsets = self.edges(kin)
        return float(np.min(offsets - self.margin - normals @ kin.com_point()[:2]))

    def rows(
        self, kin: Kinematics, dq: np.ndarray, dt: float, held: frozenset = frozenset(),
        every: bool = False,
    ) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:  # fmt: skip
        """(J, v, edges) of the edge that dq (one step's move) would shrink the most too
        fast, in the task rows' units, not one of `held` (edge indices given rows
        already); empty when none is. One edge a call: its row is an equality, so an
        edge with room left would pull the CoM toward it (beside a nearly parallel one
        that has none: two toes nearly in line, rows fighting); the step solved with
        the worst edge's row mostly keeps off the others, and the next call sees.
        every: all such edges at once (the last re-solve's: none may be left over)."""
        normals, offsets = self.edges(kin)
        model = self.model
        s = offsets - self.margin - STOP_M - normals @ kin.com_point()[:2]
        if np.min(s) > WATCH_M:
            return np.zeros((0, model.nv)), np.zeros(0), ()
        Jc = kin.com()[1]
        g = min(self.gain * dt, 1.0) / dt
        rows = normals @ Jc[:2]  # (k, nv): d(n . c)/dt per unit qdot
        tolerance = 1e-9 * self.model.characteristic_length
        over = rows @ dq - g * s * dt
        over[list(held)] = -np.inf
        chosen = np.flatnonzero(over > tolerance) if every else [int(np.argmax(over))]
        chosen = [k for k in chosen if over[k] > tolerance]
        if not chosen:
            return np.zeros((0, model.nv)), np.zeros(0), ()
        scale = np.sqrt(self.weight) / self.model.characteristic_length
        return rows[chosen] * scale, g * s[chosen] * scale, tuple(int(k) for k in chosen)
