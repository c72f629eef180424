"""Kinesthetic input: joints released and moved by hand, the IK keeps the pins."""

from __future__ import annotations

import numpy as np

from puppet.performance.recorder import servo_vector

from .conftest import virtual_controller
from .test_playback import on_time


def test_a_knee_moved_by_hand_and_the_rest_keeps_the_feet_pinned():
    controller, bus = virtual_controller()
    on_time(controller, bus, 5)
    model, layout = controller.model, controller.layout
    q0 = controller.state.commanded.copy()
    r_foot = model.link_pose(q0, "r_foot")
    spec = controller.puppet.servo("l_knee")
    knee = bus.servo(spec.id)
    controller.by_hand(["l_knee"])
    state = on_time(controller, bus, 3)
    assert state.by_hand == ("l_knee",) and state.dragging == "l_thigh"
    assert controller.solver.locked_joints == ("l_knee",)  # no task moves it
    assert knee.control_table["torque_enable"].value == 0
    assert not any(f.what == "torque off" for f in state.faults)  # on purpose: no fault
    knee.received.clear()
    start = knee.read(132, 4)
    for k in range(100):  # 0.2 rad by hand over a second
        knee.move_by_hand(start - round(k * 0.002 / spec.servo.rad_per_tick))
        state = on_time(controller, bus)
        q = state.commanded
        pose = model.link_pose(q, "r_foot")
        assert np.linalg.norm(pose[:3, 3] - r_foot[:3, 3]) < 0.002  # the pin holds
    state = on_time(controller, bus, 3)  # the hand stops: the IK has its last angle
    assert not knee.received  # never a goal while torque-off
    i = model.joint_index("l_knee")
    assert state.commanded[i] == state.measured[i]  # the IK takes the hand's angle
    assert abs(state.commanded[i] - q0[i]) > 0.15
    right = [model.joint_index(j) for j in ("r_hip", "r_knee", "r_ankle")]
    assert np.max(np.abs(state.commanded[right] - q0[right])) > 0.05  # the rest moved
    # Taken back: torque on where the hand left it, no jump.
    here = servo_vector(layout, state, "measured")[layout.slot("l_knee")]
    controller.by_hand(())
    state = on_time(controller, bus, 5)
    assert state.by_hand == () and state.dragging is None
    assert controller.solver.locked_joints == ()
    assert knee.control_table["torque_enable"].value == 1
    goals = [g for _, g in knee.received]
    assert goals and abs(spec.to_angle(goals[0]) - here) <= 2 * spec.servo.rad_per_tick
    assert abs(state.commanded[i] - here) < 1e-3


def test_by_hand_of_an_arm_holds_the_forearm_where_the_hand_puts_it():
    controller, bus = virtual_controller()
    on_time(controller, bus, 5)
    controller.by_hand(["l_shoulder_roll", "l_elbow"])
    state = on_time(controller, bus, 2)
    assert state.dragging == "l_forearm"  # the link both joints move
    elbow = bus.servo(controller.puppet.servo("l_elbow").id)
    elbow.received.clear()
    elbow.move_by_hand(elbow.read(132, 4) - 300)
    state = on_time(controller, bus, 20)
    i = controller.model.joint_index("l_elbow")
    assert abs(state.commanded[i] - state.measured[i]) < 1e-9
    assert not elbow.received
    controller.estop()  # an emergency stop ends by-hand: resume drives every joint
    controller.resume()
    state = on_time(controller, bus, 3)
    assert state.by_hand == () and all(
        s.control_table["torque_enable"].value == 1 for s in bus.servos
    )


def test_a_pinned_hand_holds_while_its_elbow_is_moved_by_hand_and_the_torso_compensates():
    controller, bus = virtual_controller()  # drag_first: by hand, the pins come first
    on_time(controller, bus, 5)
    model = controller.model
    controller.pin("l_hand")
    on_time(controller, bus, 3)
    q0 = controller.state.commanded.copy()
    hand = model.link_pose(q0, "l_hand")
    controller.by_hand(["l_elbow"])
    on_time(controller, bus, 3)
    spec = controller.puppet.servo("l_elbow")
    elbow = bus.servo(spec.id)
    start = elbow.read(132, 4)
    for k in range(60):
        elbow.move_by_hand(start - round(k * 0.003 / spec.servo.rad_per_tick))
        state = on_time(controller, bus)
        pose = model.link_pose(state.commanded, "l_hand")
        assert np.linalg.norm(pose[:3, 3] - hand[:3, 3]) < 0.002
    q = on_time(controller, bus, 10).commanded
    assert abs(q[model.joint_index("l_elbow")] - q0[model.joint_index("l_elbow")]) > 0.15
    upstream = [model.joint_index(j) for j in ("torso_yaw", "l_shoulder_pitch")]
    assert np.max(np.abs(q[upstream] - q0[upstream])) > 0.02
    assert controller.state.priority == "drag_first"  # the user's mode is untouched
