"""The bundled real robots, ROBOTIS OpenManipulator-X and the Koch v1.1 follower, as
published: checked, dragged (the keyboard teleop in a real pty) and gripping on the
simulated bus; and `puppet list`."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

import puppet
from puppet.app.cli import main

from .conftest import run, virtual_controller
from .test_teleop_keyboard import keyboard_session, read_screen


def test_openmanipulator_x_is_robotis_arm():
    """ROBOTIS's joint origins: stretched out, the end effector is 0.012 + 0.024 +
    0.124 + 0.126 m out and 0.0595 + 0.128 m up; its servos are IDs 11-15."""
    arm = puppet.load("openmanipulator-x")
    model = arm.model
    stretched = model.link_pose(model.neutral(), "end_effector_link")[:3, 3]
    np.testing.assert_allclose(stretched, [0.286, 0.0, 0.1875], atol=1e-9)
    assert [s.id for s in arm.servos] == [11, 12, 13, 14, 15]
    assert {s.model for s in arm.servos} == {"XM430-W350"} and arm.direct == ("gripper",)
    assert abs(model.mass - 0.593) < 0.01


def test_openmanipulator_x_is_dragged_and_grips_on_the_simulated_bus(capsys):
    assert main(["check", "openmanipulator-x"]) == 0
    assert "ok: 5 servos, 4 IK joints" in capsys.readouterr().out
    controller, bus = virtual_controller("openmanipulator-x")
    run(controller, bus, 5)
    start = controller.model.link_pose(controller.state.commanded, "end_effector_link")[:3, 3]
    target = start + np.array([0.03, 0.04, -0.02])
    controller.drag("end_effector_link", target)
    controller.set_joint("gripper", 0.5)
    state = run(controller, bus, 300)
    reached = controller.model.link_pose(state.commanded, "end_effector_link")[:3, 3]
    assert np.linalg.norm(reached - target) < 2e-3
    gripper = bus.servo(15)
    spec = controller.puppet.servo("gripper")
    assert (
        abs(spec.to_angle(gripper.table.value("goal_position")) - 0.5) < 2 * spec.servo.rad_per_tick
    )
    for spec in controller.puppet.servos:
        low, high = spec.tick_limits
        goals = [g for _, g in bus.servo(spec.id).received]
        assert goals and low <= min(goals) and max(goals) <= high


def test_koch_follower_is_the_koch_v1_1_arm():
    """The v1.1 CAD's joint origins: at q = 0 the gripper's tip is where their sum puts
    it; LeRobot's IDs and models; about 287 g (servos and printed parts)."""
    arm = puppet.load("koch-follower")
    tip = arm.model.link_pose(np.zeros(arm.model.nq), "gripper_tip")[:3, 3]
    np.testing.assert_allclose(tip, [-0.23328, -0.001253, 0.1673], atol=1e-9)
    assert [(s.joint, s.id, s.model) for s in arm.servos] == [
        ("shoulder_pan", 1, "XL430-W250"), ("shoulder_lift", 2, "XL430-W250"),
        ("elbow_flex", 3, "XL330-M288"), ("wrist_flex", 4, "XL330-M288"),
        ("wrist_roll", 5, "XL330-M288"), ("gripper", 6, "XL330-M288"),
    ]  # fmt: skip
    assert abs(arm.model.mass - 0.287) < 0.005


@pytest.mark.parametrize("name, link", [("openmanipulator-x", "end_effector_link"),
                                        ("koch-follower", "gripper_tip")])  # fmt: skip
def test_the_keyboard_teleop_drags_each_real_robot_on_the_simulated_bus(tmp_path, name, link):
    with keyboard_session(name, tmp_path) as (ui, controller, bus, master, _):
        while ui.selected != link:
            os.write(master, b"\t")
            read_screen(master, 0.1)
        start = controller.model.link_pose(controller.state.commanded, link)[:3, 3]
        os.write(master, b"tttt")  # +z, four steps
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            now = controller.model.link_pose(controller.state.commanded, link)[:3, 3]
            if now[2] - start[2] > 3 * ui.step:
                break
            time.sleep(0.05)
        assert now[2] - start[2] > 3 * ui.step
        moved = [s.id for s in controller.puppet.servos if len(bus.servo(s.id).received) > 1]
        assert moved  # goals went out on the bus


def test_puppet_list_shows_every_bundled_puppet_with_a_line(capsys):
    assert main(["list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == puppet.bundled()
    said = dict(line.split(maxsplit=1) for line in lines)
    assert said["openmanipulator-x"].startswith("5 servos (XM430-W350): ROBOTIS OpenManipulator-X")
    assert "(on marionette)" in said["marionette-shelf"]
