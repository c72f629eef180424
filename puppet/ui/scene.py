"""The puppet in a viser scene: its URDF's visual primitives, posed from a State.

Two copies of the links: the commanded pose (solid, draggable) and a
translucent ghost of the measured pose, so that a lagging, stalled or missing
servo shows at a glance. Pins are red spheres at the pinned links' origins,
the drag target a yellow sphere with a line from the link when they are apart.
Colours of a link: grey as the URDF says; orange when one of its joints is
within LIMIT_NEAR of a range end; red when its servo reports a fault.

Only what changed is sent: a link whose pose moved less than 0.1 mm and
1 mrad since it was last sent is left alone, so a still puppet costs nothing.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import viser
import viser.transforms as vtf

import ik

from ..state import State

LIMIT_NEAR = 0.05  # rad from a range end: the link is drawn orange
NEAR, FAULT, PIN, TARGET = (255, 150, 30), (220, 40, 40), (230, 30, 30), (250, 210, 40)
GHOST_OPACITY = 0.3
MOVED_M, MOVED_RAD = 1e-4, 1e-3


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


def _add(scene: viser.SceneApi, name: str, visual: Visual, opacity: float | None):
    pose = vtf.SE3.from_matrix(visual.origin)
    common = dict(
        color=visual.color,
        opacity=opacity,
        cast_shadow=False,
        receive_shadow=False,
        wxyz=pose.rotation().wxyz,
        position=pose.translation(),
    )
    if visual.kind == "box":
        return scene.add_box(name, dimensions=visual.size, **common)
    if visual.kind == "cylinder":
        radius, length = visual.size
        return scene.add_cylinder(name, radius=radius, height=length, **common)
    return scene.add_icosphere(name, radius=visual.size[0], subdivisions=2, **common)


class PuppetScene:
    """Scene nodes of one puppet on a viser server (module docstring).

    links: the link names of `model`; handles: link -> its solid visuals (what a
    drag or click lands on), in the order of `visuals`.
    """

    def __init__(self, server: viser.ViserServer, model: ik.Model, geometry: Geometry) -> None:
        self.server, self.model = server, model
        parts = geometry.visuals
        self.joint_links = [geometry.joint_child.get(j, "") for j in model.joint_names]
        self.handle = geometry.handle
        scene = server.scene
        self.frames: dict[str, viser.FrameHandle] = {}
        self.ghosts: dict[str, viser.FrameHandle] = {}
        self.handles: dict[str, list] = {}
        for link in model.link_names:
            self.frames[link] = scene.add_frame(f"/puppet/{link}", show_axes=False)
            self.ghosts[link] = scene.add_frame(f"/ghost/{link}", show_axes=False)
        self._colors: dict[str, tuple[int, int, int]] = {}
        for k, part in enumerate(parts):
            if part.link not in self.frames:
                continue
            handle = _add(scene, f"/puppet/{part.link}/v{k}", part, None)
            self.handles.setdefault(part.link, []).append((handle, part.color))
            _add(scene, f"/ghost/{part.link}/v{k}", part, GHOST_OPACITY)
        size = model.characteristic_length
        self.pins: dict[str, viser.IcosphereHandle] = {}
        self.pin_radius = 0.06 * size
        self.target = scene.add_icosphere(
            "/drag/target", radius=0.05 * size, color=TARGET, visible=False, cast_shadow=False
        )
        self.line = scene.add_spline_catmull_rom(
            "/drag/line", np.zeros((2, 3)), color=TARGET, thickness=0.01 * size, visible=False
        )
        self._sent: dict[str, np.ndarray] = {}

    def show(self, state: State, faulted: set[str]) -> None:
        """Pose both copies, colour the links, place pins and the drag target."""
        model = self.model
        commanded = model.kinematics(state.commanded).poses()
        measured_q = np.where(np.isfinite(state.measured), state.measured, state.commanded)
        measured = model.kinematics(measured_q).poses()
        with self.server.atomic():
            for i, link in enumerate(model.link_names):
                self._place(self.frames[link], f"c/{link}", commanded[i])
                self._place(self.ghosts[link], f"m/{link}", measured[i])
            self._color(state, faulted)
            self._show_pins(state, commanded)
            self._show_target(state, commanded)

    def _place(self, frame, key: str, T: np.ndarray) -> None:
        last = self._sent.get(key)
        if last is not None:
            moved = np.max(np.abs(T[:3, 3] - last[:3, 3]))
            turned = np.max(np.abs(T[:3, :3] - last[:3, :3]))
            if moved < MOVED_M and turned < MOVED_RAD:
                return
        pose = vtf.SE3.from_matrix(T)
        frame.wxyz, frame.position = pose.rotation().wxyz, pose.translation()
        self._sent[key] = T.copy()

    def _color(self, state: State, faulted: set[str]) -> None:
        model = self.model
        q = state.commanded
        near = (q - model.lower < LIMIT_NEAR) | (model.upper - q < LIMIT_NEAR)
        near_links = {self.joint_links[j] for j in np.flatnonzero(near)}
        for link, parts in self.handles.items():
            for handle, own in parts:
                color = FAULT if link in faulted else NEAR if link in near_links else own
                key = f"{link}/{id(handle)}"
                if self._colors.get(key) != color:
                    handle.color = color
                    self._colors[key] = color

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


def _at(position: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = position
    return T
