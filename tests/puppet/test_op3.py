"""The bundled free-standing puppet, op3 (ROBOTIS OP3): its description, a lean that
balance stops, and both UIs on it (a real pty; a real Chromium, with an obstacle)."""

from __future__ import annotations

import io
import os
import re
import time
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import ik
import puppet
from puppet.control import commands as cmd

from .browser import Camera, browser_on, wait_for
from .conftest import MODELS, run
from .test_teleop_keyboard import keyboard_session, last_status, read_screen
from .test_teleop_web import violet_pixels

ROBOTIS_IDS = {
    "r_sho_pitch": 1, "l_sho_pitch": 2, "r_sho_roll": 3, "l_sho_roll": 4, "r_el": 5, "l_el": 6,
    "r_hip_yaw": 7, "l_hip_yaw": 8, "r_hip_roll": 9, "l_hip_roll": 10, "r_hip_pitch": 11,
    "l_hip_pitch": 12, "r_knee": 13, "l_knee": 14, "r_ank_pitch": 15, "l_ank_pitch": 16,
    "r_ank_roll": 17, "l_ank_roll": 18, "head_pan": 19, "head_tilt": 20,
}  # fmt: skip
FEET = ("l_foot", "r_foot")


def op3_text(**replace: str) -> str:
    """The bundled op3 TOML, its URDF named by absolute path, with replacements."""
    text = (MODELS / "op3.toml").read_text(encoding="utf-8")
    text = text.replace('urdf = "op3.urdf"', f'urdf = "{MODELS / "op3.urdf"}"')
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new)
    return text


def lowest_point(model: ik.Model, q: np.ndarray) -> float:
    kin = model.kinematics(q)
    lowest = np.inf
    for shape in model.shapes:
        pose = kin.pose(model.link_index(shape.link)) @ shape.origin
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        points = pose[:3, 3] + (corners * shape.half) @ pose[:3, :3].T
        lowest = min(lowest, points[:, 2].min() - shape.radius)
    return lowest


def test_op3_is_robotis_op3_standing_on_the_floor():
    description = puppet.load("op3")
    model = description.model
    assert model.floating_base and model.nq == 26 and model.joint_names[:6] == ik.BASE_COORDS
    assert {s.joint: s.id for s in description.servos} == ROBOTIS_IDS
    assert {s.model for s in description.servos} == {"XM430-W350"}
    links = ET.parse(MODELS / "op3.urdf").getroot().findall("link")
    assert all(link.find("inertial/mass") is not None for link in links)
    assert len(links) == len(model.link_names) and np.all(model.masses > 0)
    assert 2.5 < model.mass < 4.0  # kg: OP3 is about 3.5 kg with its battery
    home = description.home
    assert lowest_point(model, home) == pytest.approx(0.0, abs=1e-9)  # stands on z = 0
    for foot in FEET:
        assert model.link_pose(home, foot)[2, 3] == pytest.approx(0.0, abs=1e-9)
    assert description.default_pins == FEET and description.priority == "pins_first"
    assert description.balance.enabled and description.balance.support == FEET
    assert description.collision.enabled
    assert not description.self_collision().overlapping_at_home  # nothing touches at home


def lean(description, forward: float = 0.4, ticks: int = 300):
    """Drag op3's head `forward` m over 200 ticks on the simulated bus; per tick the
    CoM's slack over the feet (m, beyond the margin) at what was sent, and at what
    the servos report (a tick behind, to their resolution)."""
    bus = puppet.sim_bus(description, clock="virtual")
    chain, _ = puppet.open_chain(description, "sim", bus=bus, clock=bus.now)
    controller = puppet.Controller(description, chain, clock=bus.now)
    model = description.model
    balance = ik.balance.Balance(model, FEET, 0.01, 20.0, 1.0)
    state = run(controller, bus, 5)
    head = model.link_pose(state.commanded, "head")[:3, 3]
    feet = [model.link_pose(state.commanded, f)[:3, 3] for f in FEET]
    slacks = []
    for k in range(ticks):
        controller.drag("head", head + np.array([forward, 0.0, 0.0]) * min(k, 200) / 200)
        state = run(controller, bus, 1)
        measured = state.measured.copy()
        measured[:6] = state.commanded[:6]  # the base: no servo reports it
        sent = balance.slack(model.kinematics(state.commanded))
        slacks.append((sent, balance.slack(model.kinematics(measured))))
        for foot, start in zip(FEET, feet, strict=True):
            assert np.linalg.norm(model.link_pose(state.commanded, foot)[:3, 3] - start) < 1e-3
    moved = model.link_pose(state.commanded, "head")[:3, 3] - head
    return np.array(slacks), moved, state


def test_op3_dragged_by_the_head_keeps_its_com_over_its_feet_and_leaves_them_without(tmp_path):
    slack, moved, state = lean(puppet.load("op3"))
    assert slack[:, 0].min() >= 0.0  # at least the margin inside the feet, as sent
    assert slack[:, 1].min() >= -1e-3  # and as the servos stand
    assert slack[:, 0].min() < 0.005 and moved[0] > 0.05  # it leant to the edge, no further
    assert state.balance.margin >= 0 and not state.faults
    path = tmp_path / "op3-off.toml"
    path.write_text(op3_text(**{"enabled = true\nsupport": "enabled = false\nsupport"}))
    slack_off, moved_off, state_off = lean(puppet.load(path))
    assert state_off.balance is None
    assert slack_off[:, 0].min() < -0.02 and moved_off[0] > moved[0]  # over its toes


@pytest.fixture
def keyboard_op3(tmp_path):
    with keyboard_session("op3", tmp_path) as (ui, controller, _, master, _):
        yield ui, controller, master


def test_the_keyboard_moves_op3s_head_on_its_feet_and_shows_the_com_margin(keyboard_op3):
    ui, controller, master = keyboard_op3
    model = controller.model
    for _ in range(len(model.link_names)):
        if ui.selected == "head":
            break
        os.write(master, b"\t")
        read_screen(master, 0.1)
    assert ui.selected == "head"
    start = controller.state.commanded
    head = model.link_pose(start, "head")[:3, 3]
    feet = [model.link_pose(start, f)[:3, 3] for f in FEET]
    os.write(master, b"++" + b"i" * 8)  # 4 mm steps, 8 of them forward
    wait_for(lambda: controller.state.dragging == "head", what="the drag")
    time.sleep(1.5)
    screen = last_status(read_screen(master, 1.0))
    state = controller.state
    assert model.link_pose(state.commanded, "head")[0, 3] - head[0] > 0.01
    for foot, before in zip(FEET, feet, strict=True):
        assert np.linalg.norm(model.link_pose(state.commanded, foot)[:3, 3] - before) < 1e-3
    assert re.search(r"CoM margin \d+\.\d mm", screen), screen
    assert not state.faults and state.error is None


TABLE = (
    '\n[[obstacle]]\nname = "table"\nkind = "box"\nsize = [0.05, 0.12, 0.16]\n'
    "xyz = [0.13, 0.12, 0.15]\n"
)


def description_collision(description):
    """The description's pairs with the table (its link shapes and the table)."""
    return description.self_collision()


@pytest.fixture(scope="module")
def web_op3(tmp_path_factory):
    files = tmp_path_factory.mktemp("op3")
    path = files / "op3.toml"
    path.write_text(op3_text() + TABLE)
    with browser_on(puppet.load(path), files) as session:
        yield session


def green_pixels(page) -> np.ndarray:
    """(n, 2) pixels in the balance colour's hue (green well above red and blue)."""
    from PIL import Image

    image = np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB"), float)
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    ys, xs = np.nonzero((g > r + 50) & (g > b + 40))
    return np.column_stack((xs, ys))


def test_op3_in_the_browser_shows_its_balance_and_its_hand_stops_at_the_table(web_op3):
    """The support polygon and the CoM are drawn green; the hand is sent into the
    table's middle: held off it, the table turns violet where it is drawn, the panel
    lists the pair, and the feet hold."""
    session, page, client = web_op3
    controller = session.controller
    model = controller.model
    assert len(green_pixels(page)) > 50
    state = controller.state
    feet = [model.link_pose(state.commanded, f)[:3, 3] for f in FEET]
    (table,) = controller.puppet.obstacles
    controller.post(cmd.Drag.of("l_hand", table.pose[:3, 3]))

    def on_the_table() -> bool:
        return any("table" in (c.link_a, c.link_b) for c in controller.state.contacts)

    wait_for(on_the_table, what="a link held off the table", timeout=20)
    page.get_by_text(re.compile(r"table \d+\.\d mm|–table")).first.wait_for(timeout=10_000)
    time.sleep(1.0)
    violet = violet_pixels(page)
    centre = np.array(Camera(client).pixel(table.pose[:3, 3] - [0.025, 0, 0]))
    assert len(violet) > 200 and np.min(np.linalg.norm(violet - centre, axis=1)) < 40
    state = controller.state
    collision = description_collision(controller.puppet)
    kin = model.kinematics(state.commanded)
    n = len(collision.shapes) - 1  # the table: the last shape
    pairs = set(map(tuple, collision.shape_pairs.tolist()))
    gaps = [collision.distance(kin, n, s) for s in range(n) if (n, s) in pairs]
    assert len(gaps) > 10 and min(gaps) > -1e-3
    for foot, before in zip(FEET, feet, strict=True):
        assert np.linalg.norm(model.link_pose(state.commanded, foot)[:3, 3] - before) < 2e-3
    controller.post(cmd.Home())


def test_a_playback_moves_op3s_joints_with_its_feet_on_the_floor():
    """A take played back moves the joints alone; the base follows so that the feet
    stay where they are pinned (the body, not the feet, moves), and home goes back."""
    from puppet.control.trajectory import Trajectory

    description = puppet.load("op3")
    bus = puppet.sim_bus(description, clock="virtual")
    chain, _ = puppet.open_chain(description, "sim", bus=bus, clock=bus.now)
    controller = puppet.Controller(description, chain, clock=bus.now)
    model, layout = description.model, controller.layout
    state = run(controller, bus, 5)
    feet = [model.link_pose(state.commanded, f) for f in FEET]
    start = layout.from_model(np.zeros(len(layout.joints)), state.commanded)
    squat = start.copy()
    for joint, delta in (
        ("l_knee", 0.4),
        ("r_knee", -0.4),
        ("l_hip_pitch", -0.2),
        ("r_hip_pitch", 0.2),
        ("l_ank_pitch", 0.2),
        ("r_ank_pitch", -0.2),
    ):
        squat[layout.slot(joint)] += delta  # fmt: skip
    controller.post(cmd.Play(Trajectory(np.array([0.0, 1.0]), np.stack([start, squat]))))
    lowest = np.inf
    for _ in range(250):
        state = run(controller, bus, 1)
        lowest = min(lowest, model.link_pose(state.commanded, "head")[2, 3])
        for foot, before in zip(FEET, feet, strict=True):
            assert np.allclose(model.link_pose(state.commanded, foot), before, atol=1e-3)
    assert not state.playback.active
    assert lowest < model.link_pose(description.home, "head")[2, 3] - 0.01  # it squatted
