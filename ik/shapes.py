"""Shape: one convex shape on a link (sphere, capsule or box), as URDFs and
descriptions give them and ik.collision measures them; Obstacle: one fixed in the
world (the scene: a table, a wall, a post)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Shape:
    """One convex shape of a link: `kind` "sphere", "capsule" or "box"; `origin`
    (4, 4) its pose in the link frame; `half` (3,) the core's half extents (m);
    `radius` the sweep (m)."""

    link: str
    kind: str
    origin: np.ndarray
    half: np.ndarray
    radius: float

    @staticmethod
    def sphere(link: str, radius: float, origin: np.ndarray | None = None) -> Shape:
        return Shape(link, "sphere", _pose(origin), np.zeros(3), float(radius))

    @staticmethod
    def capsule(
        link: str, radius: float, half_length: float, origin: np.ndarray | None = None
    ) -> Shape:
        """A segment of half length `half_length` along the origin's z, swept by `radius`."""
        half = np.array([0.0, 0.0, float(half_length)])
        return Shape(link, "capsule", _pose(origin), half, float(radius))

    @staticmethod
    def box(link: str, size, origin: np.ndarray | None = None) -> Shape:
        """A box of edge lengths `size` (3,) m, centred on the origin."""
        return Shape(link, "box", _pose(origin), 0.5 * np.asarray(size, float), 0.0)

    @property
    def bound(self) -> float:
        """Radius of a sphere about the shape's centre that holds it (m)."""
        return float(np.linalg.norm(self.half)) + self.radius


@dataclass(frozen=True)
class Obstacle:
    """A fixed convex shape in the world frame, kept off every link as links are kept
    off each other (ik.collision). `shape.link` is the obstacle's name and
    `shape.origin` its pose in the world frame (m)."""

    shape: Shape

    @property
    def name(self) -> str:
        return self.shape.link

    @property
    def pose(self) -> np.ndarray:
        """(4, 4) the obstacle's pose, world frame (m)."""
        return self.shape.origin

    def holds(self, point) -> bool:
        """Whether the world point (3,) m lies inside the obstacle."""
        pose, shape = self.pose, self.shape
        local = np.abs(pose[:3, :3].T @ (np.asarray(point, float) - pose[:3, 3]))
        outside = np.maximum(local - shape.half, 0.0)
        if shape.radius == 0.0:
            return bool(np.all(local < shape.half))
        return bool(np.linalg.norm(outside) < shape.radius)

    @staticmethod
    def box(name: str, size, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> Obstacle:
        """A box of edge lengths `size` (3,) m centred at `xyz` (m), turned by `rpy`
        (rad, URDF's fixed-axis roll, pitch, yaw)."""
        return Obstacle(Shape.box(name, size, world_pose(xyz, rpy)))

    @staticmethod
    def sphere(name: str, radius: float, xyz=(0.0, 0.0, 0.0)) -> Obstacle:
        return Obstacle(Shape.sphere(name, radius, world_pose(xyz, (0.0, 0.0, 0.0))))

    @staticmethod
    def capsule(
        name: str, radius: float, length: float, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)
    ) -> Obstacle:
        """A segment of `length` m along its own z, swept by `radius` m."""
        return Obstacle(Shape.capsule(name, radius, 0.5 * length, world_pose(xyz, rpy)))


def world_pose(xyz, rpy) -> np.ndarray:
    """(4, 4) the pose at `xyz` (m) turned by `rpy` (rad): R = Rz(yaw) Ry(pitch) Rx(roll),
    as URDF's origins."""
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    T = np.eye(4)
    T[:3, :3] = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    T[:3, 3] = np.asarray(xyz, float)
    return T


def _pose(origin: np.ndarray | None) -> np.ndarray:
    return np.eye(4) if origin is None else np.asarray(origin, float)
