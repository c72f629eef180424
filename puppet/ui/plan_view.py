"""The web UI's "Plan a move": a target placed by the gizmo, a collision-free move of
the selected link to it (puppet.performance.planning, ik.plan), shown before it is played.

With "Place plan target" on, the gizmo moves a target (a violet sphere) instead of
dragging the selected link (a plan turns it off). "Plan to here" plans the selected link from the
commanded pose to it, around the description's obstacles (drawn translucent)
and the puppet itself; the planned path is drawn as a line, with a few ghost
poses along it. "Play plan" plays it (ramp-in and guards as any playback) if
the puppet has not moved since it was planned; "Cancel plan" drops it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

import ik

from ..performance.planning import PlannedMove
from ..performance.recorder import servo_vector

if TYPE_CHECKING:
    from .web import WebTeleop

PATH, GHOSTS, GHOST_OPACITY = (150, 60, 255), 3, 0.25  # the plan's colour, poses shown
MOVED = 1e-4  # rad: the puppet moved since the plan, which then starts elsewhere


class PlanView:
    """The "Plan a move" folder and its drawings for one WebTeleop."""

    def __init__(self, ui: WebTeleop) -> None:
        self.ui = ui
        gui, scene = ui.server.gui, ui.server.scene
        size = ui.model.characteristic_length
        self.move: PlannedMove | None = None
        self._start: np.ndarray | None = None
        self._drawn: list = []
        self.target = scene.add_icosphere(
            "/plan/target", radius=0.03 * size, color=PATH, visible=False, cast_shadow=False
        )
        with gui.add_folder("Plan a move", expand_by_default=True):
            self.placing = gui.add_checkbox("Place plan target (gizmo)", False)
            self.placing.on_update(lambda e: e.client and self._placing_changed())
            gui.add_button("Plan to here").on_click(lambda _: self.plan())
            gui.add_button("Play plan").on_click(lambda _: self.play())
            gui.add_button("Cancel plan").on_click(lambda _: self.cancel("plan cancelled"))

    @property
    def placing_target(self) -> bool:
        return bool(self.placing.value)

    def place(self, position: np.ndarray) -> None:
        """The gizmo moved while placing: the target goes with it (world, m)."""
        self.target.position = tuple(float(x) for x in position)
        self.target.visible = True

    def _placing_changed(self) -> None:
        if self.placing_target:
            self.place(np.asarray(self.ui.gizmo.position, float))
            self.ui.panel.say("move the gizmo to the target, then press Plan to here")

    def plan(self) -> None:
        """Plan the selected link to the target (the gizmo's position if none is placed)."""
        ui = self.ui
        self.cancel("")
        planner = ui.studio.move_planner()
        start = servo_vector(ui.controller.layout, ui.controller.state, "commanded")
        goal = np.asarray(self.target.position if self.target.visible else ui.gizmo.position)
        link = ui.selected
        ui.panel.say(f"planning {link} to {_xyz(goal)} ...")
        try:
            move = planner.to_place(start, link, goal)
        except (ik.PlanError, ValueError) as error:
            ui.panel.say(f"no plan: {error}")
            return
        self.placing.value = False  # the gizmo back on the link: the target and path in view
        self._draw(move)
        stats = move.plan.stats
        ui.panel.say(
            f"planned {link} to {_xyz(goal)}: a {move.trajectory.duration:.2f} s move, found in "
            f"{stats.total_s:.2f} s ({stats.samples} samples); Play plan or Cancel plan"
        )
        self._start, self.move = start, move  # last: a plan shown and said is one to play

    def play(self) -> None:
        ui = self.ui
        if self.move is None:
            ui.panel.say("no plan to play: place a target and press Plan to here")
            return
        now = servo_vector(ui.controller.layout, ui.controller.state, "commanded")
        if np.nanmax(np.abs(now - self._start)) > MOVED:
            self.cancel("the puppet moved since the plan: plan again")
            return
        ui.controller.play(self.move.trajectory)
        self.cancel("playing the plan")

    def cancel(self, message: str) -> None:
        """Drop the plan and its drawings; say `message` (if any)."""
        for handle in self._drawn:
            handle.remove()
        self._drawn, self.move, self._start = [], None, None
        if message:
            self.ui.panel.say(message)

    def _draw(self, move: PlannedMove) -> None:
        scene = self.ui.server.scene
        size = self.ui.model.characteristic_length
        path = move.plan.link_path
        self._drawn.append(
            scene.add_spline_catmull_rom("/plan/path", path, color=PATH, thickness=0.01 * size)
        )
        rows = move.plan.q
        for k, i in enumerate(np.linspace(0, len(rows) - 1, GHOSTS + 2).round().astype(int)[1:]):
            root = f"/plan/pose{k}"  # removing the frame removes the copy under it
            self._drawn.append(scene.add_frame(root, show_axes=False))
            self.ui.scene.add_copy(root, rows[i], GHOST_OPACITY)


def _xyz(p) -> str:
    return "(" + ", ".join(f"{x:.3f}" for x in p) + ") m"
