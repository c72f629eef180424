"""The puppet in a viser scene: its URDF's visual primitives, posed from a State.

Two copies of the links: the commanded pose (solid, draggable) and a
translucent ghost of the measured pose, so that a lagging, stalled or missing
servo shows at a glance. Pins are red spheres at the pinned links' origins,
the drag target a yellow sphere with a line from the link when they are apart.
Colours of a link: grey as the URDF says; orange when one of its joints is
within LIMIT_NEAR of a range end; violet when the self-collision guard holds it
off another link (State.contacts: both links of the pair); red when its servo
reports a fault. A fault outranks a contact, and a contact a limit. The
description's obstacles are drawn translucent, violet while a link touches one.

Each kind of primitive is one instanced mesh (viser's batched meshes), so a
frame sends one message per kind and copy, not one per link; and only when
something moved more than 0.1 mm or 1 mrad, so a still puppet costs nothing.
The batches are drag targets only: a clickable batch gets viser's hover outline,
a hidden mesh that rays still hit, which takes presses on empty space (with no
instance) and keeps the camera from turning. A click picks its link here instead
(PuppetScene.pick), by the same primitives.

Boxes are drawn a little inside their URDF size (INSET_M, 2 INSET_M, ... per face),
each box a step apart from every box whose face lies in the same plane at the
pose the scene starts from, so that parts built face to face do not flicker
(z-fighting).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import viser
from scipy.spatial.transform import Rotation

import ik

from ..control.state import State

LIMIT_NEAR = 0.05  # rad from a range end: the link is drawn orange
NEAR, FAULT, PIN, TARGET = (255, 150, 30), (220, 40, 40), (230, 30, 30), (250, 210, 40)
CONTACT = (150, 60, 255)
OBSTACLE, OBSTACLE_OPACITY = (120, 130, 150), 0.6
BALANCED, TIPPING = (40, 180, 70), (220, 40, 40)  # the CoM's ground point: inside, at the edge
EDGE_M = 0.002  # m of balance margin left below which the CoM's point turns red
GHOST_OPACITY = 0.3
MOVED_M, MOVED_RAD = 1e-4, 1e-3
INSET_M = 2e-4  # m; the step between insets, many times the depth buffer's at a metre


@dataclass(frozen=True)
class Visual:
    """One visual primitive of a link: kind ("box", "cylinder" or "sphere"), size
    (m: box dimensions, (radius, length), or (radius,)), origin (4x4, link frame)."""

    link: str
    kind: str
    size: tuple[float, ...]
    origin: np.ndarray
    color: tuple[int, int, int]


@dataclass(frozen=True)
class Geometry:
    """What the scene draws of a URDF: its visual primitives, which link each joint
    moves (joint -> child link), and for each link the link a press on it drags: a
    link bolted to it by a fixed joint with nothing to draw (a hand point at the end
    of a palm) is the handle meant, else the link itself."""

    visuals: list[Visual]
    joint_child: dict[str, str]
    handle: dict[str, str]


def load_geometry(urdf: str | Path) -> Geometry:
    """The visual primitives of a URDF file (meshes are left out: the scene stays light
    enough for software rendering) and its joints' child links."""
    import yourdfpy  # slow to import: only when a scene is built

    robot = yourdfpy.URDF.load(str(urdf), build_scene_graph=False, load_meshes=False)
    children = {joint.name: joint.child for joint in robot.robot.joints}
    drawn = {link.name for link in robot.robot.links if link.visuals}
    handle = {link.name: link.name for link in robot.robot.links}
    for joint in robot.robot.joints:
        if joint.type == "fixed" and joint.child not in drawn and joint.parent in drawn:
            handle[joint.parent] = joint.child
    out = []
    for link in robot.robot.links:
        for visual in link.visuals:
            g = visual.geometry
            origin = np.eye(4) if visual.origin is None else np.asarray(visual.origin, float)
            rgba = getattr(getattr(visual.material, "color", None), "rgba", None)
            color = (180, 180, 190) if rgba is None else tuple(int(255 * c) for c in rgba[:3])
            if g.box is not None:
                out.append(Visual(link.name, "box", tuple(map(float, g.box.size)), origin, color))
            elif g.cylinder is not None:
                size = (float(g.cylinder.radius), float(g.cylinder.length))
                out.append(Visual(link.name, "cylinder", size, origin, color))
            elif g.sphere is not None:
                out.append(Visual(link.name, "sphere", (float(g.sphere.radius),), origin, color))
    return Geometry(out, children, handle)


def _unit_mesh(kind: str) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, faces) of a unit primitive, scaled per instance to a visual's size:
    a unit cube, a cylinder of radius 1 and length 1 along z, a sphere of radius 1."""
    import trimesh  # comes with yourdfpy

    mesh = {
        "box": lambda: trimesh.creation.box((1.0, 1.0, 1.0)),
        "cylinder": lambda: trimesh.creation.cylinder(radius=1.0, height=1.0, sections=24),
        "sphere": lambda: trimesh.creation.icosphere(subdivisions=2, radius=1.0),
    }[kind]()
    return np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.uint32)


def _scale(visual: Visual, inset: float = 0.0) -> tuple[float, float, float]:
    """The unit primitive's scale for `visual`, each face `inset` m further in (a box
    keeps at least half of each size)."""
    if visual.kind == "box":
        return tuple(max(s - 2 * inset, s / 2) for s in visual.size)
    if visual.kind == "cylinder":
        radius, length = visual.size
        return (radius, radius, length)
    return (visual.size[0],) * 3


def _box_faces(pose: np.ndarray, size) -> list[tuple[np.ndarray, float, np.ndarray]]:
    """The six faces of a box at `pose` (4x4, world): (outward normal, offset along it,
    corners (4, 3), world m)."""
    half = np.asarray(size, float) / 2
    faces = []
    for axis in range(3):
        u, w = (a for a in range(3) if a != axis)
        for sign in (-1.0, 1.0):
            normal = sign * pose[:3, axis]
            centre = pose[:3, 3] + normal * half[axis]
            corners = np.array(
                [centre + i * half[u] * pose[:3, u] + j * half[w] * pose[:3, w]
                 for i in (-1, 1) for j in (-1, 1)]
            )  # fmt: skip
            faces.append((normal, float(normal @ centre), corners))
    return faces


def _share_a_plane(a: list, b: list, tol: float = 1e-6) -> bool:
    """Whether two boxes' faces (_box_faces) overlap in one plane, facing either way."""
    for normal, offset, corners in a:
        for other, other_offset, other_corners in b:
            if abs(abs(normal @ other) - 1.0) > 1e-9:
                continue
            if abs(other_offset * float(normal @ other) - offset) > tol:
                continue
            u, w = corners[1] - corners[0], corners[2] - corners[0]
            if all(
                min((corners @ d).max(), (other_corners @ d).max())
                - max((corners @ d).min(), (other_corners @ d).min())
                > tol * np.linalg.norm(d)
                for d in (u, w)
            ):
                return True
    return False


def box_insets(parts: list[Visual], link_poses: np.ndarray, links: list[str]) -> list[float]:
    """Each box's inset (m), so that no two boxes that share a face plane at link_poses
    ((L, 4, 4), world, in `links` order) are drawn in one plane: a greedy colouring
    of the boxes by that relation, INSET_M apart (other kinds: INSET_M)."""
    faces = [
        _box_faces(link_poses[links.index(p.link)] @ p.origin, p.size) if p.kind == "box" else []
        for p in parts
    ]
    steps: list[int] = []
    for i, mine in enumerate(faces):
        taken = {steps[j] for j in range(i) if mine and faces[j] and _share_a_plane(mine, faces[j])}
        steps.append(next(k for k in range(len(parts) + 1) if k not in taken))
    return [INSET_M * (1 + k) for k in steps]


def _ray_hits(visual: Visual, pose: np.ndarray, origin, direction) -> float:
    """Distance along a ray (origin, unit direction; world) to the primitive `visual`
    at `pose` (its link's, world), or inf: the ray in the unit primitive's frame,
    against the unit cube, sphere or cylinder (radius 1, length 1 along z)."""
    T = pose @ visual.origin
    scale = np.asarray(_scale(visual))
    o = (T[:3, :3].T @ (np.asarray(origin, float) - T[:3, 3])) / scale
    d = (T[:3, :3].T @ np.asarray(direction, float)) / scale
    if visual.kind == "box":
        return _slab(o, d, np.full(3, -0.5), np.full(3, 0.5))
    if visual.kind == "sphere":
        return _quadric(o, d, np.ones(3), lambda p: True)
    hit = _quadric(o, d, np.array([1.0, 1.0, 0.0]), lambda p: abs(p[2]) <= 0.5)
    caps = _slab(o, d, np.array([-1.0, -1.0, -0.5]), np.array([1.0, 1.0, 0.5]))
    if np.isfinite(caps):  # a cap: the slab's entry point inside the unit disc
        p = o + caps * d
        if abs(abs(p[2]) - 0.5) < 1e-9 and p[0] ** 2 + p[1] ** 2 <= 1.0:
            hit = min(hit, caps)
    return hit


def _slab(o: np.ndarray, d: np.ndarray, low: np.ndarray, high: np.ndarray) -> float:
    """The ray parameter where o + t d (t >= 0) enters the box [low, high], or inf."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (low - o) / d, (high - o) / d
    t1 = np.where(d == 0, np.where((o >= low) & (o <= high), -np.inf, np.inf), t1)
    t2 = np.where(d == 0, np.where((o >= low) & (o <= high), np.inf, -np.inf), t2)
    near, far = float(np.max(np.minimum(t1, t2))), float(np.min(np.maximum(t1, t2)))
    return max(near, 0.0) if near <= far and far >= 0 else np.inf


def _quadric(o: np.ndarray, d: np.ndarray, mask: np.ndarray, inside) -> float:
    """The first t >= 0 with |(o + t d) * mask| = 1 whose point passes `inside`, or inf."""
    a, b, c = (d * mask) @ d, (o * mask) @ d, (o * mask) @ o - 1.0
    if a == 0 or b * b - a * c < 0:
        return np.inf
    root = np.sqrt(b * b - a * c)
    for t in ((-b - root) / a, (-b + root) / a):
        if t >= 0 and inside(o + t * d):
            return float(t)
    return np.inf


def _wxyz(rotations: np.ndarray) -> np.ndarray:
    """(n, 4) quaternions (w, x, y, z) of (n, 3, 3) rotation matrices, in one call."""
    xyzw = Rotation.from_matrix(rotations).as_quat()
    return np.concatenate([xyzw[:, 3:], xyzw[:, :3]], axis=1)


def _still(poses: np.ndarray, sent: np.ndarray) -> bool:
    """No pose moved more than MOVED_M or turned more than about MOVED_RAD."""
    moved = np.max(np.abs(poses[:, :3, 3] - sent[:, :3, 3]))
    return moved < MOVED_M and np.max(np.abs(poses[:, :3, :3] - sent[:, :3, :3])) < MOVED_RAD


class _Batch:
    """The visuals of one kind, drawn as one instanced mesh: one message a frame."""

    def __init__(self, scene, name: str, kind: str, parts: list[Visual], links, opacity, insets):
        self.parts = parts
        self.link_rows = np.array([links.index(p.link) for p in parts])
        self.origins = np.array([p.origin for p in parts])
        self.colors = np.array([p.color for p in parts], np.uint8)
        vertices, faces = _unit_mesh(kind)
        n = len(parts)
        self.handle = scene.add_batched_meshes_simple(
            name,
            vertices,
            faces,
            batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
            batched_positions=np.zeros((n, 3)),
            batched_scales=np.array([_scale(p, i) for p, i in zip(parts, insets, strict=True)]),
            batched_colors=self.colors,
            batched_opacities=None if opacity is None else np.full(n, opacity),
            lod="off",
            flat_shading=True,
            cast_shadow=False,
            receive_shadow=False,
        )
        self._sent: np.ndarray | None = None
        self._shown_colors = self.colors.copy()

    def place(self, link_poses: np.ndarray) -> None:
        poses = link_poses[self.link_rows] @ self.origins
        if self._sent is not None and _still(poses, self._sent):
            return
        self.handle.batched_positions = poses[:, :3, 3]
        self.handle.batched_wxyzs = _wxyz(poses[:, :3, :3])
        self._sent = poses

    def paint(self, colors: np.ndarray) -> None:
        if not np.array_equal(colors, self._shown_colors):
            self.handle.batched_colors = colors
            self._shown_colors = colors.copy()


class PuppetScene:
    """Scene nodes of one puppet on a viser server (module docstring).

    batches: the solid visuals by kind; a press on instance i of a batch lands on
    `batch.parts[i].link` (what `handle` maps to the link to drag).
    """

    def __init__(
        self, server: viser.ViserServer, model: ik.Model, geometry: Geometry, q: np.ndarray,
        obstacles: tuple[ik.Obstacle, ...] = (),
    ) -> None:  # fmt: skip
        self.server, self.model = server, model
        self.obstacles = {o.name: add_obstacle(server.scene, o) for o in obstacles}
        self._sent_colors: dict[str, tuple[int, int, int]] = {}
        self.joint_links = [geometry.joint_child.get(j, "") for j in model.joint_names]
        self.handle = geometry.handle
        links = list(model.link_names)
        self.parts = parts = [v for v in geometry.visuals if v.link in links]
        insets = box_insets(parts, model.kinematics(q).poses(), links)
        inset = dict(zip(map(id, parts), insets, strict=True))
        kinds = sorted({p.kind for p in parts})
        scene = server.scene

        def batch(root: str, kind: str, opacity: float | None) -> _Batch:
            chosen = [p for p in parts if p.kind == kind]
            insets = [inset[id(p)] for p in chosen]
            return _Batch(scene, f"{root}/{kind}", kind, chosen, links, opacity, insets)

        self._batch, self._kinds = batch, kinds
        self.batches = [batch("/puppet", k, None) for k in kinds]
        self.ghosts = [batch("/ghost", k, GHOST_OPACITY) for k in kinds]
        size = model.characteristic_length
        self.pins: dict[str, viser.IcosphereHandle] = {}
        self.pin_radius = 0.025 * size
        self.target = scene.add_icosphere(
            "/drag/target", radius=0.03 * size, color=TARGET, visible=False, cast_shadow=False
        )
        self.line = scene.add_spline_catmull_rom(
            "/drag/line", np.zeros((2, 3)), color=TARGET, thickness=0.01 * size, visible=False
        )
        self._sent: dict[str, np.ndarray] = {}
        self.support: viser.LineSegmentsHandle | None = None  # drawn while balance is on
        self.com = scene.add_icosphere(
            "/balance/com", radius=0.02 * size, color=BALANCED, visible=False, cast_shadow=False
        )

    def add_copy(self, root: str, q: np.ndarray, opacity: float) -> list:
        """Another copy of the puppet under scene path `root`, posed at q (rad), drawn
        at `opacity`: a planned pose, say. Its nodes' handles (remove() them)."""
        copy = [self._batch(root, kind, opacity) for kind in self._kinds]
        poses = self.model.kinematics(q).poses()
        for batch in copy:
            batch.place(poses)
        return [batch.handle for batch in copy]

    def pick(self, q: np.ndarray, origin, direction) -> str | None:
        """The link a click's ray (origin, direction; world) meets first on the solid
        copy posed at q (the one a press drags), as a press drags it (Geometry.handle);
        None when it meets none."""
        poses = self.model.kinematics(q).poses()
        direction = np.asarray(direction, float) / np.linalg.norm(direction)
        best, link = np.inf, None
        for part in self.parts:
            t = _ray_hits(part, poses[self.model.link_index(part.link)], origin, direction)
            if t < best:
                best, link = t, self.handle.get(part.link, part.link)
        return link

    def show(self, state: State, faulted: set[str]) -> None:
        """Pose both copies, colour the links, place pins and the drag target."""
        model = self.model
        commanded = model.kinematics(state.commanded).poses()
        measured_q = np.where(np.isfinite(state.measured), state.measured, state.commanded)
        measured = model.kinematics(measured_q).poses()
        with self.server.atomic():
            for batch in self.batches:
                batch.place(commanded)
            for ghost in self.ghosts:
                ghost.place(measured)
            self._color(state, faulted)
            self._show_pins(state, commanded)
            self._show_target(state, commanded)
            self._show_balance(state)

    def _place(self, node, key: str, T: np.ndarray) -> None:
        last = self._sent.get(key)
        if last is not None and np.max(np.abs(T[:3, 3] - last[:3, 3])) < MOVED_M:
            return
        node.position = T[:3, 3]
        self._sent[key] = T.copy()

    def _color(self, state: State, faulted: set[str]) -> None:
        model = self.model
        q = state.commanded
        near = (q - model.lower < LIMIT_NEAR) | (model.upper - q < LIMIT_NEAR)
        near_links = {self.joint_links[j] for j in np.flatnonzero(near)}
        touching = {link for c in state.contacts for link in (c.link_a, c.link_b)}
        for name, node in self.obstacles.items():
            color = CONTACT if name in touching else OBSTACLE
            if self._sent_colors.get(name) != color:  # a message only on a change
                node.color = self._sent_colors[name] = color
        for batch in self.batches:
            colors = batch.colors.copy()
            for i, part in enumerate(batch.parts):
                if part.link in faulted:
                    colors[i] = FAULT
                elif part.link in touching:
                    colors[i] = CONTACT
                elif part.link in near_links:
                    colors[i] = NEAR
            batch.paint(colors)

    def _show_pins(self, state: State, poses: np.ndarray) -> None:
        for link in list(self.pins):
            if link not in state.pins:
                self.pins.pop(link).remove()
        for link in state.pins:
            if link not in self.pins:
                self.pins[link] = self.server.scene.add_icosphere(
                    f"/pins/{link}", radius=self.pin_radius, color=PIN, cast_shadow=False
                )
            where = poses[self.model.link_index(link)][:3, 3]
            self._place(self.pins[link], f"p/{link}", _at(where))

    def _show_balance(self, state: State) -> None:
        """The support polygon on the ground and the CoM's ground point, green inside
        and red at the edge (less than EDGE_M of its margin left)."""
        balance = state.balance
        if balance is None:
            self.com.visible = False
            if self.support is not None:
                self.support.visible = False
            return
        corners = np.column_stack((balance.support, np.zeros(len(balance.support))))
        segments = np.stack((corners, np.roll(corners, -1, axis=0)), axis=1)
        if self.support is not None and self.support.points.shape == segments.shape:
            self.support.points = segments
        else:
            if self.support is not None:
                self.support.remove()
            self.support = self.server.scene.add_line_segments(
                "/balance/support", segments, BALANCED, thickness=3.0, thickness_units="screen"
            )
        self.support.visible = True
        self.com.visible = True
        self.com.color = BALANCED if balance.margin >= EDGE_M else TIPPING
        self._place(self.com, "com", _at(np.array([*balance.com[:2], 0.0])))

    def _show_target(self, state: State, poses: np.ndarray) -> None:
        if state.dragging is None or state.drag_target is None:
            self.target.visible = self.line.visible = False
            return
        link = poses[self.model.link_index(state.dragging)][:3, 3]
        target = np.asarray(state.drag_target)
        self.target.visible = True
        self._place(self.target, "target", _at(target))
        apart = np.linalg.norm(target - link) > 0.02 * self.model.characteristic_length
        self.line.visible = bool(apart)
        if apart:
            self.line.points = np.stack([link, target])


def add_obstacle(scene, obstacle: ik.Obstacle):
    """Draw an obstacle (world frame) at /obstacles/NAME, translucent; its handle."""
    shape, name = obstacle.shape, f"/obstacles/{obstacle.name}"
    pose = dict(
        wxyz=_wxyz(shape.origin[None, :3, :3])[0], position=shape.origin[:3, 3],
        opacity=OBSTACLE_OPACITY, cast_shadow=False,
    )  # fmt: skip
    if shape.kind == "box":
        return scene.add_box(name, OBSTACLE, tuple(2 * shape.half), **pose)
    if shape.kind == "sphere":
        return scene.add_icosphere(name, shape.radius, OBSTACLE, **pose)
    import trimesh  # comes with yourdfpy

    mesh = trimesh.creation.capsule(height=2 * shape.half[2], radius=shape.radius, count=(12, 24))
    vertices, faces = np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.uint32)
    return scene.add_mesh_simple(name, vertices, faces, color=OBSTACLE, **pose)


def _at(position: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = position
    return T
