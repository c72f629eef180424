"""Self-collision geometry: convex shapes on links, their distances and Jacobians.

Every shape is a *core* swept by a radius, in its link's frame:

    sphere   a point,                      radius r
    capsule  a segment along the local z,  radius r   (half length h)
    box      a box,                        radius 0   (half extents e)

All three cores are boxes with half extents e = (0, 0, 0), (0, 0, h) or e, so
one support function serves them: the point of the core farthest along a
world direction u is

    s(u) = c + R sign(R^T u) * e,      (c, R) the core's world pose.

The distance of two shapes is the distance of their cores less both radii. The
cores' distance and the two closest points (witnesses) come from GJK (Gilbert,
Johnson and Keerthi 1988) on the Minkowski difference A - B, whose support is
s_A(u) - s_B(-u): the point of the simplex nearest the origin, v, is kept as
barycentric weights of the support points, so that the witnesses are the same
weights of the A and B support points.

Where the witnesses differ, n = (p_A - p_B) / |p_A - p_B| and the distance's
gradient in q is n^T (J_A(p_A) - J_B(p_B)) (linear-velocity rows of the two
witness points, each fixed in its link): the witnesses move, but to first order
that changes no distance (they are extremal).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kernel_state
from .errors import ModelError
from .shapes import Obstacle, Shape

# As ik.gjk's, which numba compiles in: its cache would not see them change elsewhere.
GJK_ITERATIONS = 64
GJK_TOLERANCE = 1e-12  # relative progress below which v is the nearest point (m^2 / m^2)
HOME_CONTACT_M = 1e-4  # pairs this close at home touch by design (a foot on its plate)


class Core:
    """A shape's core posed in the world: centre c (3,), rotation R (3, 3)."""

    __slots__ = ("centre", "rotation", "half")

    def __init__(self, pose: np.ndarray, half: np.ndarray) -> None:
        self.centre, self.rotation, self.half = pose[:3, 3], pose[:3, :3], half

    def support(self, u: np.ndarray) -> np.ndarray:
        """The core's farthest point along world direction u (m)."""
        local = self.rotation.T @ u
        return self.centre + self.rotation @ np.where(local >= 0.0, self.half, -self.half)


@dataclass(frozen=True)
class Closest:
    """Two cores' distance (m; core_distance: >= 0, 0 when they meet; _measure:
    signed, the overlap's depth below 0) and witnesses (world, m)."""

    distance: float
    on_a: np.ndarray
    on_b: np.ndarray


def core_distance(a: Core, b: Core) -> Closest:
    """GJK distance of two cores (see the module docstring)."""
    u = a.centre - b.centre
    if not np.any(u):
        u = np.array([1.0, 0.0, 0.0])
    pa, pb = a.support(-u), b.support(u)
    points = [(pa - pb, pa, pb)]
    v, weights = points[0][0], np.ones(1)
    for _ in range(GJK_ITERATIONS):
        vv = float(v @ v)
        if vv <= 1e-24:
            return _meet(points, weights)
        sa, sb = a.support(-v), b.support(v)
        w = sa - sb
        if vv - float(v @ w) <= GJK_TOLERANCE * vv:
            break  # no support point comes nearer: v is the nearest point of A - B
        nearer, nearer_weights, nearer_points = _nearest_on_simplex([*points, (w, sa, sb)])
        if len(nearer_points) == 4:
            return _meet(nearer_points, nearer_weights)  # the origin is inside: they overlap
        if float(nearer @ nearer) >= vv:
            break  # rounding in a nearly flat simplex: |v| must shrink, so v stands
        v, weights, points = nearer, nearer_weights, nearer_points
    return _witnesses(points, weights)


def penetration(a: Core, b: Core) -> tuple[float, np.ndarray]:
    """How deep two overlapping cores are in each other (m, >= 0; 0 if apart) and
    the direction (world, unit, from b toward a) that separates them soonest.

    Separating axes: every core is a (possibly flat) box, so the shortest move
    that parts two of them lies along a face normal of one or the cross product
    of an edge of each (15 axes); on each, the overlap of the two projections."""
    between = a.centre - b.centre
    axes = [a.rotation[:, i] for i in range(3)] + [b.rotation[:, i] for i in range(3)]
    for i in range(3):
        for j in range(3):
            axis = np.cross(a.rotation[:, i], b.rotation[:, j])
            norm = np.linalg.norm(axis)
            if norm > 1e-9:
                axes.append(axis / norm)
    depth, best = np.inf, axes[0]
    for axis in axes:
        reach = np.abs(axis @ a.rotation) @ a.half + np.abs(axis @ b.rotation) @ b.half
        overlap = reach - abs(float(axis @ between))
        if overlap <= 0.0:
            return 0.0, axis
        if overlap < depth:
            depth, best = overlap, axis if axis @ between >= 0 else -axis
    return float(depth), best


def _witnesses(points, weights) -> Closest:
    on_a = sum(w * p[1] for w, p in zip(weights, points, strict=True))
    on_b = sum(w * p[2] for w, p in zip(weights, points, strict=True))
    return Closest(float(np.linalg.norm(on_a - on_b)), on_a, on_b)


def _meet(points, weights) -> Closest:
    closest = _witnesses(points, weights)
    return Closest(0.0, closest.on_a, closest.on_b)


def _nearest_on_simplex(points):
    """(v, weights, the points that carry it): the simplex's point nearest the
    origin, as barycentric weights, with the points of weight 0 dropped."""
    w = [p[0] for p in points]
    if len(points) == 2:
        weights = _segment(w[0], w[1])
    elif len(points) == 3:
        weights = _triangle(w[0], w[1], w[2])
    else:
        weights = _tetrahedron(w[0], w[1], w[2], w[3])
    keep = [i for i, x in enumerate(weights) if x > 0.0]
    points = [points[i] for i in keep]
    weights = np.array([weights[i] for i in keep])
    v = sum(x * p[0] for x, p in zip(weights, points, strict=True))
    return v, weights, points


def _segment(a: np.ndarray, b: np.ndarray) -> list[float]:
    ab = b - a
    denominator = float(ab @ ab)
    t = 0.0 if denominator <= 0.0 else min(max(-float(a @ ab) / denominator, 0.0), 1.0)
    return [1.0 - t, t]


def _triangle(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> list[float]:
    """Barycentric weights of the point of triangle abc nearest the origin
    (Ericson, Real-Time Collision Detection, 5.1.5, with p = 0)."""
    ab, ac = b - a, c - a
    d1, d2 = -float(ab @ a), -float(ac @ a)
    if d1 <= 0.0 and d2 <= 0.0:
        return [1.0, 0.0, 0.0]
    d3, d4 = -float(ab @ b), -float(ac @ b)
    if d3 >= 0.0 and d4 <= d3:
        return [0.0, 1.0, 0.0]
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        t = d1 / (d1 - d3)
        return [1.0 - t, t, 0.0]
    d5, d6 = -float(ab @ c), -float(ac @ c)
    if d6 >= 0.0 and d5 <= d6:
        return [0.0, 0.0, 1.0]
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        t = d2 / (d2 - d6)
        return [1.0 - t, 0.0, t]
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        t = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return [0.0, 1.0 - t, t]
    total = va + vb + vc
    if not total > 0.0:  # a degenerate (flat) triangle: its best edge
        return _best_edge(a, b, c)
    return [va / total, vb / total, vc / total]


def _best_edge(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> list[float]:
    best, weights = np.inf, [1.0, 0.0, 0.0]
    for i, j in ((0, 1), (0, 2), (1, 2)):
        p, q = (a, b, c)[i], (a, b, c)[j]
        s, t = _segment(p, q)
        point = s * p + t * q
        if float(point @ point) < best:
            best = float(point @ point)
            weights = [0.0, 0.0, 0.0]
            weights[i], weights[j] = s, t
    return weights


def _tetrahedron(a, b, c, d) -> list[float]:
    """Weights of the tetrahedron's point nearest the origin: the origin itself
    (all four weights > 0) when inside, else the nearest point of its four faces.
    Every face is tried: a test of which faces the origin sees goes wrong by
    rounding when the tetrahedron is nearly flat, as GJK's late ones are."""
    vertices = (a, b, c, d)
    inside = _inside_weights(a, b, c, d)
    if inside is not None:
        return list(inside)
    best, weights = np.inf, [1.0, 0.0, 0.0, 0.0]
    for face in ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)):
        corners = [vertices[i] for i in face]
        face_weights = _triangle(*corners)
        point = sum(x * y for x, y in zip(face_weights, corners, strict=True))
        if float(point @ point) < best:
            best = float(point @ point)
            weights = [0.0] * 4
            for i, x in zip(face, face_weights, strict=True):
                weights[i] = x
    return weights


def _inside_weights(a, b, c, d) -> np.ndarray | None:
    """Barycentric weights of the origin in tetrahedron abcd if it is inside
    (every weight > 0), else None (also for a flat one)."""
    M = np.column_stack((b - a, c - a, d - a))
    scale = float(np.abs(M).max())
    if not scale > 0.0 or abs(np.linalg.det(M / scale)) < 1e-12:
        return None
    t = np.linalg.solve(M, -a)
    weights = np.array([1.0 - t.sum(), t[0], t[1], t[2]])
    return weights if np.all(weights > 0.0) else None


@dataclass(frozen=True)
class Contact:
    """Two shapes' distance at one configuration.

    distance: signed (m; < 0 when they overlap: by the depth along the shallowest
        separating axis where the cores themselves overlap).
    on_a, on_b: the witness points on the cores, each in its own link's frame (m).
    normal: world unit vector from b's witness to a's.
    row: (nv,) the distance's gradient in the velocity coordinates (m per rad or m).
    shapes: the two shapes' indices in SelfCollision.shapes.
    """

    link_a: str
    link_b: str
    distance: float
    on_a: np.ndarray
    on_b: np.ndarray
    normal: np.ndarray
    row: np.ndarray
    shapes: tuple[int, int]


class SelfCollision:
    """The pairs of a model's shapes that may meet, and their distances: pairs of link
    shapes (self-collision) and pairs of a link shape and an obstacle (ik.Obstacle,
    a shape fixed in the world frame).

    Pairs on one rigid body or on two bodies joined by a joint never count, nor
    pairs of links (or obstacles) named in `exclude`, nor pairs that already
    overlap or touch (within HOME_CONTACT_M) at `home` (rad or m; default the
    model's neutral pose), which `overlapping_at_home` reports: their contact is
    part of the design (a bracket inside a horn, a foot on the floor).
    self_pairs=False keeps only the obstacle pairs.
    """

    def __init__(
        self, model, shapes, exclude=(), home: np.ndarray | None = None, obstacles=(),
        self_pairs: bool = True,
    ) -> None:  # fmt: skip
        self.model = model
        self.obstacles: tuple[Obstacle, ...] = _checked_obstacles(model, obstacles)
        on_links = tuple(shapes)
        self.shapes: tuple[Shape, ...] = on_links + tuple(o.shape for o in self.obstacles)
        tree = model.tree
        links = [model.link_index(s.link) for s in on_links]
        # Obstacles sit on the frames' last, the identity sentinel: the world, moved by nothing.
        world = len(tree.parent_frame) + 1
        self._links = np.array(links + [-1] * len(self.obstacles), dtype=int)
        self._frames = np.array(
            list(tree.link_frame[links]) + [world] * len(self.obstacles), dtype=np.int64
        )
        self._link_offsets = np.concatenate(
            (
                tree.link_offset[links].reshape(-1, 4, 4),
                np.tile(np.eye(4), (len(self.obstacles), 1, 1)),
            )
        )
        self._offsets = self._link_offsets @ np.array([s.origin for s in self.shapes]).reshape(
            -1, 4, 4
        )
        self._bounds = np.array([s.bound for s in self.shapes])
        self._half = np.array([s.half for s in self.shapes]).reshape(-1, 3)
        self._radius = np.array([s.radius for s in self.shapes])
        skip = {frozenset(pair) for pair in exclude}
        pairs = self._candidates(len(on_links), self_pairs)
        pairs = [p for p in pairs if frozenset(self.shapes[i].link for i in p) not in skip]
        kin = model.kinematics(model.neutral() if home is None else home)
        poses = self._posed(kin)
        at_home = {pair: self._gap(poses, *pair) for pair in pairs}
        self.overlapping_at_home: tuple[tuple[str, str, float], ...] = tuple(
            (self.shapes[i].link, self.shapes[j].link, d)
            for (i, j), d in at_home.items()
            if d <= HOME_CONTACT_M
        )
        self._memory: np.ndarray | None = None  # the compiled broad phase's (packed)
        self._measured: tuple | None = None  # measure_compiled's buffers
        kept = [pair for pair, d in at_home.items() if d > HOME_CONTACT_M]
        self._a = np.array([i for i, _ in kept], dtype=np.int64)
        self._b = np.array([j for _, j in kept], dtype=np.int64)
        self._pairs = np.column_stack((self._a, self._b)).astype(np.int64)
        self._shape_f = np.column_stack(
            (self._offsets.reshape(-1, 16), self._half, self._radius, self._bounds)
        ).reshape(-1, 21)

    def _candidates(self, n_links: int, self_pairs: bool) -> list[tuple[int, int]]:
        """(i, j), i > j: link shapes on bodies not joined by a joint, then each obstacle
        with each link shape that can move (a fixed base's root shapes cannot)."""
        pairs = []
        if self_pairs:
            pairs = [
                (i, j)
                for i in range(n_links)
                for j in range(i)
                if not self._adjacent(self._frames[i], self._frames[j])
            ]
        moving = [j for j in range(n_links) if self._frames[j] != 0 or self.model.floating_base]
        return pairs + [(i, j) for i in range(n_links, len(self.shapes)) for j in moving]

    @property
    def shape_pairs(self) -> np.ndarray:
        """(P, 2) int: the candidate pairs as indices into `shapes` (a copy)."""
        return self._pairs.copy()

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        """The candidate pairs, as link names."""
        names = [shape.link for shape in self.shapes]
        return tuple((names[i], names[j]) for i, j in zip(self._a, self._b, strict=True))

    def _adjacent(self, fa: int, fb: int) -> bool:
        parent = self.model.tree.parent_frame
        up_a = parent[fa - 1] if fa > 0 else -1
        up_b = parent[fb - 1] if fb > 0 else -1
        return fa == fb or up_a == fb or up_b == fa

    def _posed(self, kin) -> np.ndarray:
        """(S, 4, 4) world poses of every shape."""
        return kin.frames[self._frames] @ self._offsets

    def distance(self, kin, i: int, j: int) -> float:
        """Signed distance (m) of shapes i and j at kin's configuration."""
        return self._gap(self._posed(kin), i, j)

    def _gap(self, poses: np.ndarray, i: int, j: int) -> float:
        closest, _ = _measure(poses[i], self._half[i], poses[j], self._half[j])
        return closest.distance - self._radius[i] - self._radius[j]

    def near(self, kin, within: float) -> list[Contact]:
        """The candidate pairs closer than `within` (m) at kin's configuration, with
        their distances and gradients. Two vectorised bounds first (bounding spheres,
        then separating axes), so that GJK runs only for pairs that may be that
        close, and the gradients (one batched Jacobian) only for those that are."""
        if len(self._a) == 0:
            return []
        poses = self._posed(kin)
        if _compiled_ready():
            from . import kernel

            maybe = kernel.maybe_near(poses, self._shape_f, self._pairs, within)
        else:
            centres = poses[:, :3, 3]
            gaps = np.linalg.norm(centres[self._a] - centres[self._b], axis=1)
            gaps -= self._bounds[self._a] + self._bounds[self._b]
            maybe = np.flatnonzero(gaps < within)
            if len(maybe):
                maybe = maybe[self._axis_gaps(poses, self._a[maybe], self._b[maybe]) < within]
        return self.measure(kin, poses, maybe, within)

    def overlapping(self, frames: np.ndarray, depth: float) -> list[tuple[str, str, float]]:
        """The candidate pairs deeper than `depth` (m, >= 0) in each other with the
        model's world frames at `frames` (Kinematics.frames), as (link or obstacle,
        link, signed distance m): a pose's check, without near()'s gradients."""
        if len(self._a) == 0:
            return []
        poses = frames[self._frames] @ self._offsets
        within = -float(depth)
        if _compiled_ready():
            from . import gjk, kernel

            maybe = kernel.maybe_near(poses, self._shape_f, self._pairs, within)
            if len(maybe) == 0:
                return []
            P = len(maybe)
            distance, witness, normal = np.empty(P), np.empty((P, 2, 3)), np.empty((P, 3))
            args = (self._half, self._radius, self._a, self._b, maybe, within, witness, normal)
            kept = gjk.measure_pairs(poses, *args, distance)
            found = [(maybe[k], distance[n]) for n, k in enumerate(kept)]
        else:
            centres = poses[:, :3, 3]
            gaps = np.linalg.norm(centres[self._a] - centres[self._b], axis=1)
            gaps -= self._bounds[self._a] + self._bounds[self._b]
            near = np.flatnonzero(gaps < within)
            found = [(k, self._gap(poses, self._a[k], self._b[k])) for k in near]
            found = [(k, d) for k, d in found if d < within]
        names = [shape.link for shape in self.shapes]
        return [(names[self._a[k]], names[self._b[k]], float(d)) for k, d in found]

    def packed(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The arrays ik.kernel.shapes_near reads (shape frames, shape_f, pairs,
        memory), for ik.compiled.CompiledStep. The memory is this object's, so its
        Verlet list survives a new step object; one thread at a time."""
        if self._memory is None:
            S, P = len(self.shapes), len(self._a)
            self._memory = np.zeros((2 * S + (P + 15) // 16, 4, 4))
        return self._frames, self._shape_f, self._pairs, self._memory

    def measure_compiled(self, step, poses: np.ndarray, maybe: np.ndarray, within: float):
        """measure, all compiled (ik.gjk, ik.kernel), on the frames and tree arrays
        of `step` (an ik.compiled.CompiledStep that just stepped): no kinematics."""
        from . import gjk, kernel

        n = len(maybe)
        if self._measured is None or len(self._measured[2]) < n:
            P = len(self._a)
            self._measured = np.empty((P, 2, 3)), np.empty((P, 3)), np.empty(P)
        witness, normal, distance = self._measured
        args = (self._half, self._radius, self._a, self._b, maybe, within, witness, normal)
        kept = gjk.measure_pairs(poses, *args, distance)
        if len(kept) == 0:
            return []
        c = len(kept)
        i, j = self._a[maybe[kept]], self._b[maybe[kept]]
        frames = step.frames
        fa, fb = self._frames[i], self._frames[j]
        tree = (frames, step.tree.node_i, step.tree.node_f, self.model.nv, step.floating)
        rows = kernel.distance_rows(*tree, fa, fb, witness[:c], normal[:c])
        links = frames[np.concatenate((fa, fb))] @ self._link_offsets[np.concatenate((i, j))]
        world = np.concatenate((witness[:c, 0], witness[:c, 1]))
        local = np.einsum("kxy,kx->ky", links[:, :3, :3], world - links[:, :3, 3])
        return [
            Contact(
                self.shapes[i[k]].link,
                self.shapes[j[k]].link,
                float(distance[k]),
                local[k],
                local[c + k],
                normal[k].copy(),
                rows[k],
                (int(i[k]), int(j[k])),
            )  # fmt: skip
            for k in range(c)
        ]

    def measure(self, kin, poses: np.ndarray, maybe: np.ndarray, within: float) -> list[Contact]:
        """The pairs `maybe` (indices) closer than `within` m, shapes at `poses`."""
        found = []
        measure = _compiled_measure if _compiled_ready() else _measure
        for k in maybe:
            i, j = self._a[k], self._b[k]
            closest, normal = measure(poses[i], self._half[i], poses[j], self._half[j])
            distance = closest.distance - self._radius[i] - self._radius[j]
            if distance < within:
                found.append((i, j, distance, closest, normal))
        return self._contacts(kin, found)

    def _axis_gaps(self, poses: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """A lower bound on each pair's distance (m): the largest gap between the
        two shapes' projections on their six face normals."""
        Ra, Rb = poses[a, :3, :3], poses[b, :3, :3]
        ea, eb = self._half[a], self._half[b]
        between = poses[a, :3, 3] - poses[b, :3, 3]
        axes = np.concatenate((Ra, Rb), axis=2).transpose(0, 2, 1)  # (P, 6, 3) unit rows
        reach = np.abs(axes @ Ra) @ ea[:, :, None] + np.abs(axes @ Rb) @ eb[:, :, None]
        apart = np.abs(np.einsum("pkx,px->pk", axes, between)) - reach[:, :, 0]
        return apart.max(axis=1) - self._radius[a] - self._radius[b]

    def _contacts(self, kin, found) -> list[Contact]:
        if not found:
            return []
        sides = [x for i, j, *_ in found for x in (i, j)]
        poses = kin.frames[self._frames[sides]] @ self._link_offsets[sides]
        closest = [p for *_, c, _ in found for p in (c.on_a, c.on_b)]
        points = [_in_link(pose, p) for pose, p in zip(poses, closest, strict=True)]
        on_link = [k for k, x in enumerate(sides) if self._links[x] >= 0]
        J = np.zeros((len(sides), 6, self.model.nv))  # an obstacle's points: fixed
        if on_link:
            links = [int(self._links[sides[k]]) for k in on_link]
            J[on_link] = kin.point_jacobians(links, [points[k] for k in on_link])[1]
        return [
            Contact(
                self.shapes[i].link,
                self.shapes[j].link,
                distance,
                points[2 * k],
                points[2 * k + 1],
                normal,
                normal @ (J[2 * k, :3] - J[2 * k + 1, :3]),
                (i, j),
            )  # fmt: skip
            for k, (i, j, distance, _, normal) in enumerate(found)
        ]


def _checked_obstacles(model, obstacles) -> tuple[Obstacle, ...]:
    """obstacles as a tuple; ModelError for one that is not an ik.Obstacle, or whose
    name is a link's or another obstacle's."""
    out = tuple(obstacles)
    seen = set(model.link_names)
    for k, o in enumerate(out, start=1):
        if not isinstance(o, Obstacle):
            raise ModelError(f"obstacle #{k} must be an ik.Obstacle, not {type(o).__name__}")
        if o.name in seen:
            what = "a link" if o.name in model.link_names else "another obstacle"
            raise ModelError(f"obstacle #{k}: the name {o.name!r} is {what}'s")
        seen.add(o.name)
    return out


def _measure(Ta, ea, Tb, eb) -> tuple[Closest, np.ndarray]:
    """(Closest with a signed core distance, the unit normal from b toward a): GJK's
    witnesses where the cores are apart, the shallowest separating axis where they
    overlap (distance = -depth)."""
    a, b = Core(Ta, ea), Core(Tb, eb)
    closest = core_distance(a, b)
    if closest.distance > 0.0:
        return closest, (closest.on_a - closest.on_b) / closest.distance
    depth, normal = penetration(a, b)
    return Closest(-depth, closest.on_a, closest.on_b), normal


def _compiled_measure(Ta, ea, Tb, eb) -> tuple[Closest, np.ndarray]:
    """_measure through ik.gjk (the same numbers, compiled)."""
    from . import gjk  # numba: loaded only once a solver has stepped (see ik.kernel_cache)

    on_a, on_b = np.empty(3), np.empty(3)
    gap = gjk.posed_distance(Ta, ea, Tb, eb, on_a, on_b)
    if gap > 0.0:
        return Closest(gap, on_a, on_b), (on_a - on_b) / gap
    normal = np.empty(3)
    depth = gjk.posed_penetration(Ta, ea, Tb, eb, normal)
    return Closest(-depth, on_a, on_b), normal


def _compiled_ready() -> bool:
    """Whether ik.gjk is compiled (ik.kernel_cache does it with the kernel)."""
    return kernel_state.READY.is_set()


def _in_link(pose: np.ndarray, point: np.ndarray) -> np.ndarray:
    """A world point in the frame of a link at `pose`."""
    return pose[:3, :3].T @ (point - pose[:3, 3])


class ContactGuard:
    """Self-collision as the solver's constraint: pairs closer than `margin` (m) are
    watched, and a pair whose distance d the step would close faster than

        d' = g (stop - d),      g = min(gain dt, 1) / dt,

    (toward `stop` m, or back out to it) gets the row n^T (J_a - J_b) qdot = g (stop
    - d) at level 1, weighted by `weight` and, like the task rows, divided by the
    model's length. The step is then solved again with it (PinDragSolver). So a
    drag stops at contact or slides along it; a pair apart again, or moving
    apart, has no row: rows come and go with the motion, as the clamp's do.
    """

    def __init__(self, collision: SelfCollision, margin: float, stop: float, gain: float,
                 weight: float, length: float) -> None:  # fmt: skip
        self.collision, self.margin, self.stop = collision, margin, min(stop, margin)
        self.gain, self.weight, self.length = gain, weight, length

    def near(self, q: np.ndarray, step=None) -> list[Contact]:
        """The watched pairs at q (rad or m; clipped into range). step: the
        ik.compiled.CompiledStep that has just stepped from q, if one did: then
        its broad phase and frames serve, and distances and rows are compiled too."""
        collision = self.collision
        if step is None or len(collision._a) == 0:
            model = collision.model
            q = np.minimum(np.maximum(q, model.lower), model.upper)
            return collision.near(model.kinematics(q), self.margin)
        count = step.found[0]
        if count == 0:
            return []
        poses = collision._memory[: len(collision.shapes)]
        return collision.measure_compiled(step, poses, step.found[1 : 1 + count], self.margin)

    def violated(self, contacts: list[Contact], dq: np.ndarray, dt: float) -> list[Contact]:
        """The contacts that dq (one step's move, rad or m) closes too fast."""
        g = min(self.gain * dt, 1.0) / dt
        tolerance = 1e-9 * self.length
        return [c for c in contacts if c.row @ dq < g * (self.stop - c.distance) * dt - tolerance]

    def rows(self, contacts: list[Contact], dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(J, v) of the contacts' rows, weighted, in the task rows' units."""
        g = min(self.gain * dt, 1.0) / dt
        scale = np.sqrt(self.weight) / self.length
        J = np.array([c.row for c in contacts]) * scale
        v = np.array([g * (self.stop - c.distance) for c in contacts]) * scale
        return J, v
