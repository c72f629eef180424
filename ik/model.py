"""The kinematic tree: forward kinematics and Jacobians, vectorised over the tree.

Structure. Fixed joints are folded away at load time, so the tree holds only
*moving nodes* (revolute, continuous, prismatic and mimic joints). Frame 0 is
the root link (moved by the floating base when there is one); frame i + 1 is
the child link of node i. A node's world frame is

    T_{i+1} = T_{parent(i)} @ O_i @ M_i(theta_i),   theta_i = m_i q[master_i] + c_i

with O_i the constant origin (through any folded fixed joints) and M_i a
rotation about, or a translation along, the node's axis. Because
O R(u, theta) = O + sin(theta) (O [u]x) + (1 - cos(theta)) (O [u]x^2), each
local transform is a fixed linear combination of three constant matrices,
evaluated for all nodes at once. Frames are then composed by pointer
jumping: every frame is multiplied by its ancestor 1, 2, 4, ... levels up,
so a tree of depth D costs log2(D) batched products, not one per joint.

Jacobians. With z_j the world axis and o_j the world origin of node j, the
column of node j for a point p is (z_j x (p - o_j), z_j) when revolute and
(z_j, 0) when prismatic; mimic nodes add m_j times their column to their
master's. A floating base contributes (I, -[p - p_base]x ; 0, I) for its
twist (v, omega) in the world frame.
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass

import numpy as np

from . import so3
from .collision import SelfCollision
from .errors import ModelError
from .shapes import Shape
from .urdf import RobotRecord, read_urdf

BASE_COORDS = ("base_x", "base_y", "base_z", "base_rx", "base_ry", "base_rz")


@dataclass(frozen=True)
class _Tree:
    """The moving nodes in parent-before-child order (see the module docstring)."""

    parent_frame: np.ndarray  # (n,) int, frame index of the node's parent (0 = root)
    basis: np.ndarray  # (n + 2, 4, 16): O, O[u]x, O[u]x^2 (rotation), O u (translation);
    #                        first and last: identity (root and sentinel frames)
    axis: np.ndarray  # (n, 3) joint-frame axis
    master: np.ndarray  # (n,) int, index into q
    mult: np.ndarray  # (n,)
    offset: np.ndarray  # (n,)
    jumps: tuple[np.ndarray, ...]  # pointer-jumping index arrays (see _pointer_jumps)
    rev_mask: np.ndarray  # (n,) float 1.0 where revolute
    pris_mask: np.ndarray  # (n,) float 1.0 where prismatic
    link_frame: np.ndarray  # (n_links,) int
    link_offset: np.ndarray  # (n_links, 4, 4)
    nq: int
    node_names: tuple[str, ...]  # the URDF joint behind each node

    # Dense (links x nodes) and (nodes x q) matrices for the numpy Kinematics: made
    # when first used, since a 5,000-link chain would spend seconds and 400 MB on
    # them at load (the compiled step walks the tree instead).
    @functools.cached_property
    def ancestors(self) -> np.ndarray:
        """(n_links, n) float 0/1: node moves the link."""
        n = len(self.parent_frame)
        moved = np.zeros((n + 1, n))  # by frame, parent first: a frame inherits its parent's
        for node in range(n):
            moved[node + 1] = moved[self.parent_frame[node]]
            moved[node + 1, node] = 1.0
        return moved[self.link_frame]

    @functools.cached_property
    def to_q(self) -> np.ndarray:
        """(n, n_q) node column -> q column (multipliers)."""
        out = np.zeros((len(self.master), self.nq))
        out[np.arange(len(self.master)), self.master] = self.mult
        return out


class Kinematics:
    """Forward kinematics of a model at one configuration q; Jacobians on request.

    Frames are world frames; positions in m. Built by Model.kinematics(q).
    """

    def __init__(self, model: Model, q: np.ndarray, frames: np.ndarray | None = None):
        """frames: the world frames at q as a compiled step left them (n + 2, 4, 4), to
        be used instead of computed again."""
        self.model = model
        self.q = q
        tree = model._tree
        if frames is None:
            frames = self._frames(model, q)
        self.frames = frames
        z = (frames[1:-1, :3, :3] @ tree.axis[:, :, None])[:, :, 0]
        o = frames[1:-1, :3, 3]
        (zx, zy, zz), (ox, oy, oz) = z.T, o.T
        rev, pris = tree.rev_mask, tree.pris_mask
        # Linear rows at the world origin: o x z (revolute) or z (prismatic), so
        # that those of a point p are  lin0 - [p]x @ ang.
        self._lin0 = np.stack(
            (
                (oy * zz - oz * zy) * rev + zx * pris,
                (oz * zx - ox * zz) * rev + zy * pris,
                (ox * zy - oy * zx) * rev + zz * pris,
            )
        )
        self._ang = z.T * rev  # (3, n)

    @staticmethod
    def _frames(model: Model, q: np.ndarray) -> np.ndarray:
        """The world frames at q: (n + 2, 4, 4), the root's first."""
        tree = model._tree
        n = len(tree.parent_frame)
        theta = tree.mult * q[tree.master] + tree.offset
        coef = np.zeros((n + 2, 1, 4))
        coef[:, 0, 0] = 1.0  # root and sentinel rows: the identity
        coef[1:-1, 0, 1] = np.sin(theta) * tree.rev_mask
        coef[1:-1, 0, 2] = (1.0 - np.cos(theta)) * tree.rev_mask
        coef[1:-1, 0, 3] = theta * tree.pris_mask
        frames = (coef @ tree.basis).reshape(n + 2, 4, 4)
        if model.floating_base:
            frames[0] = model._base_transform(q)
        for pointers in tree.jumps:  # frames[i] <- frames[ptr_k[i]] @ frames[i]
            frames = frames.take(pointers, axis=0) @ frames
        return frames

    def pose(self, link: str | int) -> np.ndarray:
        """(4, 4) pose of `link` in the world frame."""
        i = self.model.link_index(link) if isinstance(link, str) else link
        return self.frames[self.model._tree.link_frame[i]] @ self.model._tree.link_offset[i]

    def poses(self) -> np.ndarray:
        """(n_links, 4, 4) world poses of every link, in model.link_names order."""
        tree = self.model._tree
        return self.frames[tree.link_frame] @ tree.link_offset

    def jacobian(self, link: str | int, point: np.ndarray | None = None) -> np.ndarray:
        """(6, n_v) velocity Jacobian of `point` (link frame, m) of `link`.

        Rows: linear velocity of the point, then angular velocity, world frame.
        Columns: joint rates, and for a floating base its twist (v, omega) in the
        world frame (see Model.jacobian for coordinate columns).
        """
        i = self.model.link_index(link) if isinstance(link, str) else link
        return self.jacobians([i], None if point is None else [point])[0]

    def jacobians(self, links: list[int], points: list | None = None) -> np.ndarray:
        """(k, 6, n_v) velocity Jacobians of several link points at once."""
        return self.point_jacobians(links, points)[1]

    def point_jacobians(self, links: list[int], points: list | None = None):
        """((k, 4, 4) world poses of the points, (k, 6, n_v) their Jacobians).

        points: per link a (3,) point in the link frame (m) or None (the origin).
        A point's pose has the link's orientation and the point's position.
        """
        tree, model = self.model._tree, self.model
        idx = np.asarray(links, dtype=int)
        poses = self.frames[tree.link_frame[idx]] @ tree.link_offset[idx]
        if points is not None:
            for k, pt in enumerate(points):
                if pt is not None:
                    poses[k, :3, 3] += poses[k, :3, :3] @ pt
        p = poses[:, :3, 3]
        k = len(idx)
        skew = np.zeros((k, 3, 3))
        skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -p[:, 2], p[:, 1], -p[:, 0]
        skew[:, 1, 0], skew[:, 2, 0], skew[:, 2, 1] = p[:, 2], -p[:, 1], p[:, 0]
        nodes = np.empty((k, 6, self._ang.shape[1]))
        nodes[:, :3] = self._lin0 - skew @ self._ang
        nodes[:, 3:] = self._ang
        nodes *= tree.ancestors[idx][:, None, :]
        J = nodes @ tree.to_q
        if model.floating_base:
            J[:, 0, 0] = J[:, 1, 1] = J[:, 2, 2] = 1.0
            J[:, :3, 3:6] = so3.hat(self.frames[0, :3, 3]) - skew  # -[p - p_base]x
            J[:, 3, 3] = J[:, 4, 4] = J[:, 5, 5] = 1.0
        return poses, J

    def com_point(self) -> np.ndarray:
        """(3,) the centre of mass (world, m), without its Jacobian."""
        return self._weighted_centres().sum(axis=0) / self.model.mass

    def _weighted_centres(self) -> np.ndarray:
        """(links, 3) each link's mass times its posed centre of mass (kg m, world)."""
        model = self.model
        if not model.mass > 0:
            raise ModelError(f"model '{model.name}' has no mass: its URDF gives no <inertial>")
        poses = self.poses()
        points = poses[:, :3, 3] + np.einsum("kij,kj->ki", poses[:, :3, :3], model.centres)
        return model.masses[:, None] * points

    def com(self) -> tuple[np.ndarray, np.ndarray]:
        """(the centre of mass (3,), world m; its linear velocity rows (3, n_v), columns
        as jacobian's): with each link's mass m_i at its posed centre p_i, a node's
        column is M_j lin0_j - P_j x ang_j, M_j and P_j the sums of m_i and m_i p_i
        over the links it moves, so that no link's own Jacobian is made."""
        tree, model = self.model._tree, self.model
        weighted = self._weighted_centres()
        c = weighted.sum(axis=0) / model.mass
        moved = model.masses @ tree.ancestors  # (n,) M_j
        P = weighted.T @ tree.ancestors  # (3, n) P_j
        a = self._ang  # P_j x ang_j, column by column (np.cross costs more at this size)
        cross = np.stack((P[1] * a[2] - P[2] * a[1], P[2] * a[0] - P[0] * a[2],
                          P[0] * a[1] - P[1] * a[0]))  # fmt: skip
        nodes = (moved * self._lin0 - cross) / model.mass
        J = nodes @ tree.to_q
        if model.floating_base:
            J[:, :3] = np.eye(3)
            J[:, 3:6] = so3.hat(self.frames[0, :3, 3]) - so3.hat(c)  # -[c - p_base]x
        return c, J


class Model:
    """A kinematic tree loaded from a URDF (see ik.load_urdf).

    q holds the actuated joints in `joint_names` order (rad, or m for prismatic);
    with a floating base six leading coordinates (BASE_COORDS): root position
    (m) and root rotation vector (rad), both in the world frame.
    """

    def __init__(self, robot: RobotRecord, *, floating_base: bool = False):
        self.name = robot.name
        self.source = robot.source
        self.floating_base = floating_base
        self.root_link = robot.root
        actuated = [j for j in robot.joints if j.type != "fixed" and j.mimic is None]
        names = [j.name for j in actuated]
        self.joint_names: tuple[str, ...] = (BASE_COORDS if floating_base else ()) + tuple(names)
        self.link_names: tuple[str, ...] = robot.links
        self._link_index = {name: i for i, name in enumerate(robot.links)}
        self._q_index = {name: i for i, name in enumerate(self.joint_names)}
        self._nb = 6 if floating_base else 0
        nq = len(self.joint_names)
        self.lower = np.full(nq, -np.inf)
        self.upper = np.full(nq, np.inf)
        self.velocity_limit = np.full(nq, np.inf)
        self.continuous = np.zeros(nq, dtype=bool)
        for j in actuated:
            i = self._q_index[j.name]
            self.lower[i], self.upper[i], self.velocity_limit[i] = j.lower, j.upper, j.velocity
            self.continuous[i] = j.type == "continuous"
        self._child_link = {j.name: j.child for j in actuated}
        self._tree = _build_tree(robot, self)
        self.characteristic_length = self._measure_length()
        self.shapes: tuple[Shape, ...] = robot.shapes  # collision geometry, link frames
        n_links = len(robot.links)
        self.masses = np.array(robot.masses or (0.0,) * n_links, dtype=float)  # kg, per link
        self.centres = np.array(robot.centres or ((0.0,) * 3,) * n_links, dtype=float).reshape(
            n_links, 3
        )  # each link's centre of mass, link frame (m)
        self.mass = float(self.masses.sum())  # kg

    @property
    def tree(self):
        """The packed kinematic tree the FK and the compiled step run on (frames, parents,
        joint axes and offsets as arrays; ik.model's _Tree)."""
        return self._tree

    def self_collision(
        self, exclude=(), home=None, shapes: tuple[Shape, ...] | None = None, obstacles=(),
        self_pairs: bool = True,
    ) -> SelfCollision:  # fmt: skip
        """The pairs of links that may collide and their distances (ik.collision):
        `shapes` (default the URDF's, see ik.urdf.collision_shapes), less pairs on
        one body or joined by a joint, the link pairs in `exclude`, and the pairs
        that overlap at `home` (rad or m; default neutral()), which it reports; and
        each link shape with each of `obstacles` (ik.Obstacle, world frame).
        self_pairs=False: the obstacle pairs only."""
        shapes = self.shapes if shapes is None else shapes
        return SelfCollision(self, shapes, exclude, home, obstacles, self_pairs)

    # -- sizes and names ------------------------------------------------------
    @property
    def nq(self) -> int:
        """Number of coordinates in q."""
        return len(self.joint_names)

    @property
    def nv(self) -> int:
        """Number of velocity components (equal to nq: a base twist has six)."""
        return len(self.joint_names)

    def link_index(self, link: str) -> int:
        """Index of `link` in link_names; ModelError naming it when unknown."""
        try:
            return self._link_index[link]
        except (KeyError, TypeError):
            raise ModelError(f"unknown link '{link}' in model '{self.name}'") from None

    def joint_index(self, joint: str) -> int:
        """Index of `joint` in joint_names (and q); ModelError naming it when unknown."""
        try:
            return self._q_index[joint]
        except (KeyError, TypeError):
            raise ModelError(f"unknown joint '{joint}' in model '{self.name}'") from None

    def child_link(self, joint: str) -> str:
        """The link that actuated `joint` moves directly (its URDF child)."""
        self.joint_index(joint)
        if joint not in self._child_link:
            raise ModelError(f"'{joint}' is a floating-base coordinate, not a joint")
        return self._child_link[joint]

    def moves(self, joint: str, link: str) -> bool:
        """Whether turning `joint` (or a joint that mimics it) moves `link`."""
        column = self._tree.ancestors[self.link_index(link)] @ self._tree.to_q
        return bool(column[self.joint_index(joint)] != 0.0)

    def same_body(self, a: str, b: str) -> bool:
        """Whether links a and b are one rigid body (bolted by fixed joints)."""
        frame = self._tree.link_frame
        return bool(frame[self.link_index(a)] == frame[self.link_index(b)])

    def neutral(self) -> np.ndarray:
        """Zeros clipped into the joint ranges (rad or m)."""
        return np.clip(np.zeros(self.nq), self.lower, self.upper)

    # -- kinematics -------------------------------------------------------------
    def check_q(self, q) -> np.ndarray:
        """q as a float array of shape (nq,); ValueError on a wrong shape or NaN."""
        arr = np.asarray(q, dtype=float)
        if arr.shape == (self.nq,) and math.isfinite(np.vdot(arr, arr)):
            return arr  # the hot path; a square sum that overflows takes the exact check
        if arr.shape != (self.nq,):
            raise ValueError(
                f"q must have shape ({self.nq},) for model '{self.name}', got {arr.shape}"
            )
        if not np.isfinite(arr).all():
            bad = [self.joint_names[i] for i in np.flatnonzero(~np.isfinite(arr))]
            raise ValueError(f"q is not finite at {', '.join(bad)}")
        return arr

    def kinematics(self, q) -> Kinematics:
        """Forward kinematics at q, for several poses and Jacobians at one cost."""
        return Kinematics(self, self.check_q(q))

    def link_pose(self, q, link: str) -> np.ndarray:
        """(4, 4) pose of `link` at q in the world frame (m)."""
        index = self.link_index(link)
        return self.kinematics(q).pose(index)

    def pose_in(self, frames: np.ndarray, link: int) -> np.ndarray:
        """(4, 4) world pose (m) of link number `link` on the world frames `frames`
        (Kinematics.frames, or a compiled step's)."""
        return frames[self._tree.link_frame[link]] @ self._tree.link_offset[link]

    def jacobian(self, q, link: str, point=None) -> np.ndarray:
        """(6, nq) Jacobian of `point` (link frame, m; default the link origin).

        Rows 0-2: linear velocity of the point, rows 3-5: angular velocity, both
        world frame. Columns: d/dq of the coordinates in q; for a floating base,
        the rotation columns map the rotation-vector rate through the left
        Jacobian of SO(3), so finite differences of link_pose match everywhere.
        """
        index = self.link_index(link)
        q = self.check_q(q)
        J = Kinematics(self, q).jacobian(index, point)
        if self.floating_base:
            J[:, 3:6] = J[:, 3:6] @ so3.left_jacobian(q[3:6])
        return J

    def com(self, q) -> np.ndarray:
        """(3,) the centre of mass (world, m): sum m_i p_i / sum m_i, p_i each link's
        centre of mass posed at q (the URDF's <inertial>s, floating base included)."""
        return self.kinematics(q).com_point()

    def com_jacobian(self, q) -> np.ndarray:
        """(3, nq) d com / d q (columns as Model.jacobian's: for a floating base its
        rotation columns take the rotation-vector rate, so finite differences match):
        sum m_i J_i / sum m_i, J_i the linear rows at each link's centre of mass."""
        q = self.check_q(q)
        J = Kinematics(self, q).com()[1]
        if self.floating_base:
            J[:, 3:6] = J[:, 3:6] @ so3.left_jacobian(q[3:6])
        return J

    def _base_transform(self, q: np.ndarray) -> np.ndarray:
        T = np.eye(4)
        if self.floating_base:
            T[:3, :3] = so3.exp(q[3:6])
            T[:3, 3] = q[:3]
        return T

    def _measure_length(self) -> float:
        """A length (m) the size of the model: the farthest link origin from the root."""
        kin = Kinematics(self, self.neutral())
        poses = kin.frames[self._tree.link_frame] @ self._tree.link_offset
        reach = float(np.max(np.linalg.norm(poses[:, :3, 3] - kin.frames[0, :3, 3], axis=1)))
        return reach if reach > 1e-6 else 1.0


def load_urdf(source: str | os.PathLike, *, floating_base: bool = False) -> Model:
    """Load a kinematic model from a URDF path or XML string.

    Revolute, continuous, prismatic, fixed and mimic joints; any link tree.
    Meshes, transmissions and gazebo tags are ignored; mesh files are never
    opened. floating_base=True adds a free 6-DOF root (see Model).
    Raises ModelError naming the file, line and element on bad input.
    """
    return Model(read_urdf(source), floating_base=floating_base)


def _build_tree(robot: RobotRecord, model: Model) -> _Tree:
    """Fold fixed joints, resolve mimics, order nodes parent-first (see module doc)."""
    by_name = {j.name: j for j in robot.joints}
    children: dict[str, list] = {}
    for j in robot.joints:
        children.setdefault(j.parent, []).append(j)
    nodes, parent_frame, origins = [], [], []
    link_frame = {robot.root: (0, np.eye(4))}
    stack = [robot.root]
    while stack:
        link = stack.pop()
        frame, offset = link_frame[link]
        for j in reversed(children.get(link, [])):
            T = offset @ j.origin
            if j.type == "fixed":
                link_frame[j.child] = (frame, T)
            else:
                nodes.append(j)
                parent_frame.append(frame)
                origins.append(T)
                link_frame[j.child] = (len(nodes), np.eye(4))
            stack.append(j.child)
    n, nq = len(nodes), model.nq
    master, mult, offset = np.zeros(n, int), np.ones(n), np.zeros(n)
    for i, j in enumerate(nodes):
        name, m, c = _resolve_mimic(j, by_name, robot.source)
        master[i], mult[i], offset[i] = model.joint_index(name), m, c
        if j.mimic is not None:
            _mimic_limits(model, master[i], m, c, j)
    return _pack_tree(nodes, parent_frame, origins, master, mult, offset, link_frame, robot, nq)


def _resolve_mimic(j, by_name, where) -> tuple[str, float, float]:
    """Follow a mimic chain to an actuated master: theta_j = m * q_master + c."""
    m, c, seen = 1.0, 0.0, {j.name}
    while j.mimic is not None:
        master_name, mj, cj = j.mimic
        master = by_name.get(master_name)
        at = f"{where}:{j.line}" if j.line else where
        if master is None:
            raise ModelError(f"{at}: joint '{j.name}' mimics unknown joint '{master_name}'")
        if master.type == "fixed":
            raise ModelError(f"{at}: joint '{j.name}' mimics fixed joint '{master_name}'")
        if master.name in seen:
            raise ModelError(f"{at}: mimic joints around '{j.name}' form a cycle")
        seen.add(master.name)
        m, c = m * mj, m * cj + c
        j = master
    return j.name, m, c


def _mimic_limits(model: Model, i: int, m: float, c: float, j) -> None:
    """Narrow the master's range and speed so that the mimic joint keeps to its own."""
    if m == 0:
        return
    lo, hi = sorted(((j.lower - c) / m, (j.upper - c) / m))
    model.lower[i] = max(model.lower[i], lo)
    model.upper[i] = min(model.upper[i], hi)
    model.velocity_limit[i] = min(model.velocity_limit[i], j.velocity / abs(m))
    if model.lower[i] > model.upper[i]:
        raise ModelError(f"{model.source}: mimic joint '{j.name}' leaves its master no range")


def _pack_tree(nodes, parent_frame, origins, master, mult, offset, link_frame, robot, nq):
    n = len(nodes)
    basis = np.zeros((n, 4, 16))
    axis = np.array([j.axis for j in nodes]).reshape(n, 3)
    revolute = np.array([j.type != "prismatic" for j in nodes], dtype=bool)
    for i, O in enumerate(origins):
        K = so3.hat(axis[i])
        B = np.zeros((3, 4, 4))
        B[0] = O
        B[1, :3, :3] = O[:3, :3] @ K
        B[2, :3, :3] = O[:3, :3] @ K @ K
        basis[i, :3] = B.reshape(3, 16)
        basis[i, 3].reshape(4, 4)[:3, 3] = O[:3, :3] @ axis[i]
    pf = np.array(parent_frame, dtype=int)
    basis = np.concatenate((_IDENTITY_BASIS, basis, _IDENTITY_BASIS))
    links = robot.links
    lf = np.array([link_frame[name][0] for name in links], dtype=int)
    lo = np.array([link_frame[name][1] for name in links]).reshape(len(links), 4, 4)
    return _Tree(
        pf,
        basis,
        axis,
        master,
        mult,
        offset,
        _pointer_jumps(pf),
        revolute.astype(float),
        (~revolute).astype(float),
        lf,
        lo,
        nq,
        tuple(j.name for j in nodes),
    )


_IDENTITY_BASIS = np.zeros((1, 4, 16))
_IDENTITY_BASIS[0, 0] = np.eye(4).ravel()


def _pointer_jumps(parent_frame: np.ndarray) -> tuple[np.ndarray, ...]:
    """Index arrays for composing frames by pointer jumping.

    Frames are [root, node frames..., identity sentinel]. Pointer k of a frame
    is its ancestor 2^k levels up (the sentinel once past the root), so after
    step k each frame holds the product of the 2^(k+1) transforms above it.
    """
    n = len(parent_frame)
    sentinel = n + 1
    ptr = np.concatenate(([sentinel], parent_frame, [sentinel]))
    jumps = []
    while np.any(ptr != sentinel):
        jumps.append(ptr)
        ptr = ptr[ptr]
    return tuple(jumps)
