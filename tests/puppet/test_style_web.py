"""The style in the web UI, in a real headless Chromium: the latent map on the floor,
a click on it moving the puppet to the style's pose there, and the Style checkbox."""

from __future__ import annotations

import dataclasses
import io
import time

import numpy as np
import pytest

import puppet
from puppet.description import style_path

from .browser import Camera, browser_on, wait_for


@pytest.fixture(scope="module")
def web_style(tmp_path_factory):
    marionette = puppet.load("marionette")
    description = dataclasses.replace(marionette, style=style_path("marionette-wave"))
    with browser_on(description, tmp_path_factory.mktemp("style")) as session:
        yield session


def screenshot(page) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB"), float)


def test_the_latent_map_is_drawn_and_a_click_on_it_moves_the_puppet_there(web_style):
    session, page, client = web_style
    controller, style_map = session.controller, session.web.style_map
    style = controller.motion.style
    camera = Camera(client)
    # drawn: the map's square differs from the floor without it, where it is projected
    half = 0.4 * style_map.size  # (inside its edges)
    corners = [style_map.centre + [dx, dy, 0.0] for dx in (-half, half) for dy in (-half, half)]
    pixels = np.array([camera.pixel(c) for c in corners])
    x0, y0 = np.clip(pixels.min(axis=0).astype(int), 0, None)
    x1, y1 = pixels.max(axis=0).astype(int)
    shown = screenshot(page)[y0:y1, x0:x1]
    nodes = [session.web.server.scene._handle_from_node_name.get(n) for n in
             ("/style/variance", "/style/examples")]  # fmt: skip
    for node in nodes:
        node.visible = False
    time.sleep(0.5)
    hidden = screenshot(page)[y0:y1, x0:x1]
    for node in nodes:
        node.visible = True
    assert np.abs(shown - hidden).mean() > 5  # the map is in its square
    # the current latent point is drawn while the style is on
    wait_for(lambda: controller.state.style is not None, what="the style's latent point")
    assert style_map.now.visible
    # a click on the map, at a training pose far from the current one: the puppet goes there
    now = np.array(controller.state.style.latent)
    far = style.latent_train[np.argmax(np.linalg.norm(style.latent_train - now, axis=1))]
    goal = style.predict(far)[0]
    index = [controller.model.joint_index(j) for j in style.joint_names]
    before = np.abs(controller.state.commanded[index] - goal).max()
    x, y = camera.pixel(style_map.to_world(far)[0])
    page.mouse.click(x, y)
    wait_for(lambda: controller.state.playback is not None, what="the planned move")
    wait_for(lambda: not controller.state.playback.active, timeout=20, what="the move's end")
    after = np.abs(controller.state.commanded[index] - goal)
    clipped = controller.model.upper[index] - controller.model.lower[index] < 1e-9
    assert before > 0.1 and np.max(np.where(clipped, 0, after)) < 0.5 * before


def test_the_style_checkbox_turns_it_off_and_on(web_style):
    session, page, _ = web_style
    controller = session.controller
    page.get_by_text("Style", exact=True).first.click()
    wait_for(lambda: controller.solver.style is None, what="the style off")
    wait_for(lambda: controller.state.style is None and not session.web.style_map.now.visible,
             what="no latent point shown")  # fmt: skip
    page.get_by_text("Style", exact=True).first.click()
    wait_for(lambda: controller.solver.style is not None, what="the style on again")
