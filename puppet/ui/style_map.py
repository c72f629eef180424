"""The style's latent space in the web scene (Grochow et al.'s figures): a square on
the floor beside the puppet, shaded by the style's predicted variance (bright
where it is sure), the training poses as white dots, the current latent point as a
red sphere that moves as the puppet is dragged (on the square's edge when it is
beyond it). A click on the square moves the
puppet to the pose the style predicts there, as a planned move at the safe speed
(a one-frame Play). Everything is placed by one map from latent to floor
coordinates, so that what is drawn and what a click means agree.
"""

from __future__ import annotations

import numpy as np
import viser

import ik

from ..control import commands as cmd
from ..control.state import State
from ..control.trajectory import Trajectory

GRID = 40  # shading points per side
SURE, UNSURE = np.array([250, 240, 200]), np.array([40, 50, 90])  # low and high variance
NOW = (230, 30, 30)


class StyleMap:
    """The latent map of `style` for `ui` (a WebTeleop), `size` m wide, its centre at
    `centre` (world, m) on the floor."""

    def __init__(self, ui, style: ik.StyleModel, centre: np.ndarray, size: float) -> None:
        self.ui, self.style = ui, style
        self.centre, self.size = np.asarray(centre, float), float(size)
        latent = style.latent_train if len(style.latent_train) else style.latent_active
        span = latent.max(axis=0)[:2] - latent.min(axis=0)[:2]
        self.low = latent.min(axis=0)[:2] - 0.1 * span
        self.span = np.maximum(1.2 * span, 1e-6)
        scene = ui.server.scene
        u, v = np.meshgrid(*(np.linspace(0, 1, GRID),) * 2)
        grid = self.low + np.column_stack((u.ravel(), v.ravel())) * self.span
        variance = np.array([style.predict(self._full(x))[1] for x in grid])
        sure = (variance.max() - variance) / max(np.ptp(variance), 1e-12)
        colours = (UNSURE + sure[:, None] * (SURE - UNSURE)).astype(np.uint8)
        step = self.size / GRID
        scene.add_point_cloud("/style/variance", self.to_world(grid), colours, point_size=step)
        white = np.full((len(latent), 3), 255, np.uint8)
        points = self.to_world(latent[:, :2]) + [0.0, 0.0, 0.002]
        scene.add_point_cloud("/style/examples", points, white, point_size=0.4 * step)
        self.now = scene.add_icosphere("/style/now", 0.04 * size, NOW, visible=False)
        pad = scene.add_box(
            "/style/pad", (200, 200, 200), (self.size, self.size, 0.002),
            position=tuple(self.centre - [0.0, 0.0, 0.002]), opacity=0.0,
        )  # fmt: skip
        pad.on_click(self._clicked)

    def _full(self, x: np.ndarray) -> np.ndarray:
        """A latent point from its first two coordinates (a third at the examples' mean)."""
        d = self.style.latent_dim
        full = np.zeros(d)
        full[:2] = x[:2]
        if d > 2:
            full[2:] = self.style.latent_train.mean(axis=0)[2:]
        return full

    def to_world(self, latent: np.ndarray) -> np.ndarray:
        """(k, 3) floor points (world, m) of latent points (k, 2)."""
        unit = (np.atleast_2d(latent)[:, :2] - self.low) / self.span - 0.5
        return self.centre + np.column_stack((unit * self.size, np.zeros(len(unit))))

    def to_latent(self, point: np.ndarray) -> np.ndarray:
        """The latent point (d,) under a floor point (world, m)."""
        unit = (np.asarray(point, float)[:2] - self.centre[:2]) / self.size + 0.5
        return self._full(self.low + unit * self.span)

    def show(self, state: State) -> None:
        """The current latent point, while the style is on."""
        if state.style is None:
            self.now.visible = False
            return
        inside = np.clip(np.array(state.style.latent)[:2], self.low, self.low + self.span)
        self.now.position = tuple(
            self.to_world(inside)[0] + [0.0, 0.0, 0.01]
        )  # at the edge when off
        self.now.visible = True

    def _clicked(self, event: viser.SceneNodePointerEvent) -> None:
        origin, direction = np.array(event.ray_origin), np.array(event.ray_direction)
        if abs(direction[2]) < 1e-9:
            return
        t = (self.centre[2] - origin[2]) / direction[2]
        self.go_to(self.to_latent(origin + t * direction))

    def go_to(self, x: np.ndarray) -> None:
        """Move the puppet to the pose the style predicts at latent point x, at the
        safe speed (the other joints hold)."""
        controller = self.ui.controller
        model, layout, style = controller.model, controller.layout, self.style
        q = np.array(controller.state.commanded, float)
        index = [model.joint_index(j) for j in style.joint_names]
        pose = style.predict(x)[0]
        q[index] = np.clip(pose, model.lower[index], model.upper[index])
        vector = layout.from_model(np.full(len(layout.joints), np.nan), q)
        self.ui.post(cmd.Play(Trajectory(np.zeros(1), vector[None, :])))
        self.ui.panel.say("moving to the style's pose there")
