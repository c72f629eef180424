"""The browser UI: a viser server that shows the puppet and posts commands.

It never touches the solver or the bus: mouse and panel events become
puppet commands (Controller.post), and a thread of its own redraws the scene
from the latest State at SCENE_HZ, never once per tick, so neither the
browser's rate (viser sends drag events about 20 times a second) nor a slow or
gone browser reaches the control loop. The loop chases the latest target at
its own rate, within the speed limits.

Dragging: press on a link and move (viser's scene-node drag): the link's
origin follows the pointer on a camera-facing plane through the grab point.
The target stays where the button was let go, so the loop finishes the move at
its own speed; "Release drag" (or a home) lets go. The transform gizmo on the
selected link drags it too, with its orientation when "Drag orientation" is
on, and follows the link a press drags (or, with "Place plan target" on, places
the target of a planned move: ui.plan_view). A click on a link selects it. P (or
the button) pins or unpins the selected link. The camera is viser's: a drag on
the background orbits, a right-drag pans, the wheel zooms, and W/A/S/D/Q/E and
the arrows move it. While e-stopped, drags are refused (the panel says so):
resume starts from the measured pose, and a target set meanwhile would be
dropped there.

Every tab sees the same puppet (the scene is the server's), and a reload shows
the current state. Nothing from the browser is evaluated: events carry
numbers and names, and names are checked against the model.
"""

from __future__ import annotations

import logging
import threading
import time

import numpy as np
import viser
import viser.transforms as vtf

from ..control import commands as cmd
from ..control.controller import Controller
from ..control.state import State
from ..performance.show_edit import ShowEditor
from ..performance.studio import Studio
from .panel import Panel
from .plan_view import PlanView
from .ports import check_http_port, is_loopback
from .scene import PuppetScene, load_geometry
from .style_map import StyleMap
from .timeline import TimelineView

log = logging.getLogger("puppet.web")
SCENE_HZ = 30.0


class WebTeleop:
    """A viser server on host:port for `controller` (module docstring)."""

    def __init__(
        self,
        controller: Controller,
        *,
        host: str = "127.0.0.1",
        port: int = 8080,
        studio: Studio | None = None,
        show: ShowEditor | None = None,
    ):
        check_http_port(host, port)
        if not is_loopback(host):
            log.warning(
                "the web UI listens on %s: anyone who can reach it can move the puppet", host
            )
        self.controller, self.host, self.port = controller, host, port
        self.studio = studio if studio is not None else Studio(controller)
        self.model = model = controller.model
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.server.gui.set_panel_label(f"puppet: {controller.puppet.name}")
        scene = self.server.scene
        scene.set_up_direction("+z")
        scene.configure_default_lights(True, cast_shadow=False)
        scene.configure_environment_map(None)  # light for software rendering: no HDRI
        scene.add_light_hemisphere("/fill", ground_color=(90, 90, 100), intensity=2.0)
        geometry = load_geometry(model.source)
        self.scene = PuppetScene(
            self.server, model, geometry, controller.state.commanded, controller.puppet.obstacles
        )
        self.selected = _first_link(controller)
        self._grab: dict | None = None  # the drag in progress: link, grab point, origin
        self._gizmo_held = False
        size = model.characteristic_length
        self.gizmo = scene.add_transform_controls("/gizmo", scale=0.35 * size, depth_test=False)
        self.gizmo.on_update(self._gizmo_moved)
        self.style_map = self._style_map()
        self.panel = Panel(self)
        self.plan_view = PlanView(self)
        self.timeline = TimelineView(self, show) if show is not None else None
        self._frame_camera()
        self._bind_links()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._redraw, name="puppet-web", daemon=True)

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}"

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()
        self.server.stop()

    # ---- commands from the browser ----------------------------------------------------

    def post(self, command: cmd.Command) -> None:
        """Post, and show a refusal in the panel instead of raising in viser's thread."""
        if isinstance(command, cmd.Drag) and self.controller.state.estopped:
            self.panel.say("E-STOP: drag refused; press Resume first")
            return
        try:
            self.controller.post(command)
        except ValueError as error:
            self.panel.say(f"refused: {error}")

    def select(self, link: str) -> None:
        if link in self.model.link_names:
            self.selected = link
            self.panel.selected(link)

    def toggle_pin(self) -> None:
        """Unpin the selected link, or pin it on the panel's axes."""
        link = self.selected
        pinned = link in self.controller.state.pins
        self.post(cmd.Unpin(link) if pinned else cmd.Pin(link, axes=self.panel.pin_axes))

    def repin(self, axes: str) -> None:
        """The panel's pin axes changed: a pinned selected link takes them."""
        if self.selected in self.controller.state.pins:
            self.post(cmd.Pin(self.selected, axes=axes))
            self.panel.say(f"pinned {self.selected} on {axes}")

    def _bind_links(self) -> None:
        """Drags on the batches (never clicks: see ui.scene); clicks by the scene's ray."""
        for batch in self.scene.batches:
            links = [self.scene.handle.get(p.link, p.link) for p in batch.parts]
            batch.handle.on_drag(self._link_drag(links))
        self.server.scene.on_click()(self._clicked)

    def _clicked(self, event: viser.SceneClickEvent) -> None:
        state = self.controller.state
        link = self.scene.pick(state.commanded, event.ray_origin, event.ray_direction)
        if link is not None:
            self.select(link)

    def _link_drag(self, links: list[str]):
        async def on_drag(event: viser.SceneNodeDragEvent) -> None:  # async: in order
            index = event.instance_index
            if index is None or not 0 <= index < len(links):
                return  # no instance under the press: nothing of ours to drag
            link = links[index]
            if event.phase == "start":
                self.select(link)
                pose = self.model.link_pose(self.controller.state.commanded, link)
                self._grab = {
                    "link": link,
                    "grab": np.array(event.start_position, float),
                    "origin": pose[:3, 3].copy(),
                    "rotation": pose[:3, :3].copy(),
                }
            elif self._grab is not None and self._grab["link"] == link:
                moved = np.array(event.end_position, float) - self._grab["grab"]
                rotation = self._grab["rotation"] if self.panel.orientation else None
                self.post(cmd.Drag.of(link, self._grab["origin"] + moved, rotation))
                if event.phase == "end":
                    self._grab = None

        return on_drag

    def _gizmo_moved(self, event) -> None:
        phase = getattr(event, "phase", "update")
        if phase == "start":
            self._gizmo_held = True
        elif phase == "end":
            self._gizmo_held = False
        if not self._gizmo_held:
            return
        if self.plan_view.placing_target:  # it places a plan's target: no drag
            self.plan_view.place(np.asarray(self.gizmo.position, float))
            return
        rotation = vtf.SO3(np.asarray(self.gizmo.wxyz)).as_matrix()
        self.post(
            cmd.Drag.of(
                self.selected,
                np.asarray(self.gizmo.position),
                rotation if self.panel.orientation else None,
            )
        )

    # ---- the view ---------------------------------------------------------------------

    def _style_map(self) -> StyleMap | None:
        """The style's latent map on the floor beside the puppet, if it has a style."""
        style = self.controller.motion.style
        if style is None:
            return None
        points = self.model.kinematics(self.controller.state.commanded).poses()[:, :3, 3]
        size = self.model.characteristic_length
        # beside the puppet, on the side the initial camera shows left of it
        left = np.array([-1.2, -1.0]) / np.hypot(1.2, 1.0)
        xy = points[:, :2].mean(axis=0) + left * 0.9 * size
        return StyleMap(self, style, np.array([*xy, points[:, 2].min()]), 0.6 * size)

    def _frame_camera(self) -> None:
        """The whole puppet in view, centred in the part the panel leaves free."""
        poses = self.model.kinematics(self.controller.state.commanded).poses()
        points = poses[:, :3, 3]
        low, high = points.min(axis=0), points.max(axis=0)
        centre = (low + high) / 2
        radius = max(float(np.linalg.norm(high - low)) / 2, 0.5 * self.model.characteristic_length)
        distance = radius / np.tan(np.radians(25)) * 1.05
        direction = np.array([1.0, -1.2, 0.5])
        direction /= np.linalg.norm(direction)
        right = np.cross(-direction, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        # The panel covers about the right quarter of a laptop-sized view: aim right of
        # the centre so that the puppet sits in the middle of what is left.
        look_at = centre + right * 0.25 * distance * np.tan(np.radians(25)) * 1.6
        self.server.initial_camera.look_at = tuple(look_at)
        self.server.initial_camera.position = tuple(look_at + direction * distance)
        self.server.initial_camera.up = (0.0, 0.0, 1.0)

    def _redraw(self) -> None:
        period = 1.0 / SCENE_HZ
        last_tick, next_panel = -1, 0.0
        while not self._stop.wait(period):
            state = self.controller.state
            try:
                if state.tick != last_tick:
                    last_tick = state.tick
                    self._show(state)
                now = time.monotonic()
                if now >= next_panel:
                    next_panel = now + 0.2
                    self.panel.show(state)
            except Exception:  # a drawing bug must not end the UI
                log.exception("web UI redraw failed")

    def _show(self, state: State) -> None:
        faulted = {
            self.scene.joint_links[self.model.joint_index(f.joint)]
            for f in state.faults
            if f.joint in self.model.joint_names
        }
        self.scene.show(state, faulted)
        if self.style_map is not None:
            self.style_map.show(state)
        if not self._gizmo_held and not self.plan_view.placing_target:  # on the selected link
            pose = vtf.SE3.from_matrix(self.model.link_pose(state.commanded, self.selected))
            self.gizmo.position = pose.translation()
            self.gizmo.wxyz = pose.rotation().wxyz


def _first_link(controller: Controller) -> str:
    """A hand if the puppet has one, else its last link (an arm's tool)."""
    names = controller.model.link_names
    for name in ("l_hand", "r_hand", "tool"):
        if name in names:
            return name
    return names[-1]
