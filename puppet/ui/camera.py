"""Driving the web UI from a script (the browser tests, bench/loop_rate.py --ui,
scripts/screenshot.py): headless Chromium's launch settings, and the browser's
camera as the viser client reports it, from world points to page pixels.

viser's camera pose is camera-to-world with OpenCV axes (+z forward, +y down),
fov is vertical (rad), and the image is the canvas in CSS pixels.
"""

from __future__ import annotations

import shutil

import numpy as np
import viser.transforms as vtf

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"  # Debian's; Playwright downloads none
CHROMIUM_FLAGS = (  # what works headless here: software WebGL, no network chatter
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
)
VIEWPORT = {"width": 1280, "height": 800}


def launch_chromium(playwright):
    """A headless Debian chromium through Playwright."""
    return playwright.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_FLAGS))


class Camera:
    """The browser's camera as the client reported it: world point -> page pixel."""

    def __init__(self, client) -> None:
        camera = client.camera
        self.R = vtf.SO3(np.asarray(camera.wxyz)).as_matrix()  # camera to world, OpenCV axes
        self.position = np.asarray(camera.position, float)
        self.height = camera.image_height
        self.width = camera.image_width
        self.f = 0.5 * self.height / np.tan(0.5 * camera.fov)

    def pixel(self, point) -> tuple[float, float]:
        p = self.R.T @ (np.asarray(point, float) - self.position)
        assert p[2] > 0, "behind the camera"
        return (
            self.width / 2 + self.f * p[0] / p[2],
            self.height / 2 + self.f * p[1] / p[2],
        )

    def world_offset(self, point, dx: float, dy: float) -> np.ndarray:
        """The world point that `point` moves to when dragged dx, dy pixels on the
        camera-facing plane through it."""
        depth = (self.R.T @ (np.asarray(point, float) - self.position))[2]
        return np.asarray(point, float) + self.R @ np.array([dx, dy, 0.0]) * depth / self.f
