"""Planned moves in both UIs on marionette-shelf: "Plan to here" and "Go to keyframe"
in a real headless Chromium, and the keyboard UI's go-to key in a real pty. Each
move is judged by the commanded poses sampled while it plays: clear of the
shelf and of the puppet itself, the feet where they were."""

from __future__ import annotations

import io
import os
import shutil
import threading
import time

import numpy as np
import pytest

import ik
import puppet
from puppet.performance.keyframes import KeyframeStore

from .browser import browser_on, wait_for
from .test_teleop_keyboard import keyboard_session, last_status, read_screen

OVER = np.array([0.07, -0.12, 0.20])  # m, world: above the shelf


@pytest.fixture(scope="module")
def shelf():
    assert ik.kernel_ready(timeout=None)
    return puppet.load("marionette-shelf")


def keyframes_in(folder, description) -> None:
    """The bundled shelf keyframes as the session's keyframe file (folder / k.toml)."""
    shutil.copy(KeyframeStore(description).shipped, folder / "k.toml")


class Watch:
    """Samples the controller's commanded pose every 10 ms in a thread, until stop()."""

    def __init__(self, controller) -> None:
        self.controller, self.poses, self._stop = controller, [], threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(0.01):
            self.poses.append(self.controller.state.commanded.copy())

    def stop(self) -> np.ndarray:
        self._stop.set()
        self._thread.join()
        return np.array(self.poses)


def assert_clear(description, poses: np.ndarray, feet_from: np.ndarray) -> None:
    fresh = description.self_collision()
    start = description.model.kinematics(feet_from)
    for q in poses:
        kin = description.model.kinematics(q)
        assert not fresh.overlapping(kin.frames, 1e-3), fresh.overlapping(kin.frames, 1e-3)
        for foot in ("l_foot", "r_foot"):
            assert np.linalg.norm(kin.pose(foot)[:3, 3] - start.pose(foot)[:3, 3]) <= 1e-3


def played(controller, watch: Watch) -> np.ndarray:
    """The poses `watch` saw until the move that starts next (a new playback) ended."""

    def moving() -> bool:
        playback = controller.state.playback
        return playback is not None and playback.active

    wait_for(moving, timeout=30, what="the move")
    wait_for(lambda: not moving(), timeout=30, what="the move's end")
    return watch.stop()


@pytest.fixture(scope="module")
def web(shelf, tmp_path_factory):
    folder = tmp_path_factory.mktemp("plan_web")
    keyframes_in(folder, shelf)
    with browser_on(shelf, folder) as session:
        yield session


def screenshot(page) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB"), float)


def drawn(session, page, names) -> float:
    """How much the page changes when the scene nodes `names` are hidden (mean |dRGB|)."""
    nodes = [session.web.server.scene._handle_from_node_name[n] for n in names]
    shown = screenshot(page)
    for node in nodes:
        node.visible = False
    time.sleep(0.5)
    hidden = screenshot(page)
    for node in nodes:
        node.visible = True
    time.sleep(0.3)
    return float(np.abs(shown - hidden).mean())


def test_plan_to_here_draws_the_path_and_plays_it_around_the_shelf(web, shelf):
    session, page, _ = web
    ui, controller = session.web, session.controller
    assert drawn(session, page, ["/obstacles/shelf"]) > 0.05  # the shelf is drawn
    ui.select("r_hand")
    page.get_by_text("Place plan target (gizmo)").click()
    wait_for(lambda: ui.plan_view.placing_target, what="placing the target")
    ui.plan_view.place(OVER)  # where the gizmo put it (the gizmo's drag posts this)
    before = controller.state.commanded.copy()
    page.get_by_role("button", name="Plan to here").click()
    wait_for(lambda: ui.plan_view.move is not None, timeout=30, what="the plan")
    assert np.array_equal(controller.state.commanded, before)  # nothing moved yet
    assert "planned r_hand" in ui.panel.message
    scene = ui.server.scene._handle_from_node_name
    ghosts = [n for n in scene if n.startswith("/plan/pose") and n.count("/") == 2]
    assert "/plan/path" in scene and len(ghosts) >= 3
    assert drawn(session, page, ["/plan/path", *ghosts]) > 0.05
    watch = Watch(controller)
    page.get_by_role("button", name="Play plan").click()
    poses = played(controller, watch)
    assert_clear(shelf, poses, before)
    hand = controller.model.link_pose(controller.state.commanded, "r_hand")[:3, 3]
    assert np.linalg.norm(hand - OVER) <= 5e-3
    assert not any(n.startswith("/plan/pose") for n in ui.server.scene._handle_from_node_name)


def test_cancel_drops_the_plan_and_a_blocked_target_is_said(web):
    session, page, _ = web
    ui = session.web
    ui.select("r_hand")
    ui.plan_view.place(np.array([0.075, -0.12, 0.17]))  # inside the shelf
    page.get_by_role("button", name="Plan to here").click()
    wait_for(lambda: "no plan" in ui.panel.message, what="the refusal")
    assert "inside the obstacle 'shelf'" in ui.panel.message
    ui.plan_view.place(OVER - [0.03, 0.0, 0.0])
    page.get_by_role("button", name="Plan to here").click()
    wait_for(lambda: ui.plan_view.move is not None, timeout=30, what="the plan")
    page.get_by_role("button", name="Cancel plan").click()
    wait_for(lambda: ui.plan_view.move is None, what="the plan dropped")
    assert not any(n.startswith("/plan/") and n != "/plan/target"
                   for n in ui.server.scene._handle_from_node_name)  # fmt: skip


def test_go_to_keyframe_plans_around_the_shelf_in_the_browser(web, shelf):
    session, page, _ = web
    ui, controller = session.web, session.controller
    for name in ("under_shelf", "over_shelf"):
        ui.panel._keyframes.value = name
        time.sleep(0.3)
        start = controller.state.commanded.copy()
        watch = Watch(controller)
        page.get_by_role("button", name="Go to keyframe").click()
        poses = played(controller, watch)
        assert_clear(shelf, poses, start)
    assert "by a planned move" in ui.panel.message or "at keyframe" in (ui.panel.message)
    vector = KeyframeStore(shelf, None).vector("over_shelf")
    now = controller.layout.from_model(vector, controller.state.commanded)
    np.testing.assert_allclose(now, vector, atol=1e-3)


def test_the_keyboard_go_to_key_plans_around_the_shelf(tmp_path, shelf):
    keyframes_in(tmp_path, shelf)
    with keyboard_session("marionette-shelf", tmp_path) as (ui, controller, _, master, _):
        said = []
        for _ in ("under_shelf", "over_shelf"):
            start = controller.state.commanded.copy()
            watch = Watch(controller)
            os.write(master, b"g")
            poses = played(controller, watch)
            said.append(last_status(read_screen(master)))
            assert_clear(shelf, poses, start)
        assert "by a planned move" in said[1] and "shelf" in said[1]
