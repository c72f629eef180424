"""Shape: one convex shape on a link (sphere, capsule or box), as URDFs and
descriptions give them and ik.collision measures them."""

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


def _pose(origin: np.ndarray | None) -> np.ndarray:
    return np.eye(4) if origin is None else np.asarray(origin, float)
