"""pins_first promises that pins hold whatever the drag asks (while the pins agree).

Each case drags a link over 1.5 s at 100 Hz to another link's origin, often out of
reach, and holds the target for 1.5 s more; every pin must stay within 1 mm and
0.1 degree of where it started at every step. These drags slipped the pins by 5-43 mm
while level 1 was damped in every direction at once (see ik/linalg.py).
"""

import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

import ik

from .conftest import URDF, humanoid_start

MODELS = Path(__file__).parents[2] / "puppet" / "models"
SLIP_M, SLIP_RAD = 1e-3, np.radians(0.1)


def worst_slip(model, q, pins, dragged, goal, axes="pose", priority="pins_first"):
    """(worst position slip m, worst orientation slip rad) over 300 steps."""
    solver = ik.PinDragSolver(model, priority=priority)
    for link in pins:
        solver.pin(link, axes=axes)
    held = {link: model.link_pose(q, link) for link in pins}
    start = model.link_pose(q, dragged)[:3, 3]
    worst = np.zeros(2)
    for k in range(300):
        solver.drag(dragged, start + min(1.0, (k + 1) / 150) * (goal - start))
        q = solver.step(q, 0.01)
        assert np.all(np.isfinite(q))
        for link, T0 in held.items():
            T = model.link_pose(q, link)
            slip = np.linalg.norm(T[:3, 3] - T0[:3, 3])
            turn = np.linalg.norm(ik.so3.log(T[:3, :3] @ T0[:3, :3].T))
            worst = np.maximum(worst, (slip, turn if axes == "pose" else 0.0))
    return worst, q


@pytest.fixture(scope="module")
def marionette():
    return ik.load_urdf(MODELS / "marionette.urdf")


def marionette_home(model):
    """The bundled description's home pose (knees and elbows bent), read from its TOML."""
    home = tomllib.loads((MODELS / "marionette.toml").read_text())["home"]
    q = model.neutral()
    for joint, angle in home.items():
        if joint in model.joint_names:
            q[model.joint_index(joint)] = angle
    return q


@pytest.mark.parametrize("into", ["pelvis", "l_thigh", "torso", "head"])
def test_marionette_feet_hold_while_a_hand_is_dragged_to_another_link(marionette, into):
    home = marionette_home(marionette)
    goal = marionette.link_pose(home, into)[:3, 3]
    (slip, turn), q = worst_slip(marionette, home, ["l_foot", "r_foot"], "r_hand", goal)
    assert slip < SLIP_M and turn < SLIP_RAD
    # The drag still did what the pins allow: the hand moved most of the way.
    start = marionette.link_pose(home, "r_hand")[:3, 3]
    reached = marionette.link_pose(q, "r_hand")[:3, 3]
    assert np.linalg.norm(reached - goal) < 0.6 * np.linalg.norm(start - goal)


def test_arm_elbow_pin_holds_while_the_tool_is_dragged_out_of_reach(arm):
    q = np.full(arm.nq, 0.3)
    goal = arm.link_pose(q, "tool")[:3, 3] + [0.3, -0.4, 0.2]
    (slip, _), _ = worst_slip(arm, q, ["link4"], "tool", goal, axes="position")
    assert slip < SLIP_M


def three_humanoids(tmp_path) -> Path:
    """A 90-DOF tree: three copies of the test humanoid on one base, as a URDF file."""
    text = (URDF / "humanoid.urdf").read_text()
    body = text[text.index("<link") : text.rindex("</robot>")]
    parts = []
    for k, prefix in enumerate("abc"):
        renamed = re.sub(r'(link|parent|child|joint) name="', rf'\1 name="{prefix}_', body)
        renamed = re.sub(r'(parent|child) link="', rf'\1 link="{prefix}_', renamed)
        renamed = renamed.replace('joint="', f'joint="{prefix}_')  # mimic masters
        parts.append(renamed)
        parts.append(
            f'<joint name="{prefix}_mount" type="fixed"><parent link="base"/>'
            f'<child link="{prefix}_pelvis"/><origin xyz="0 {0.4 * k} 0"/></joint>'
        )
    path = tmp_path / "three_humanoids.urdf"
    path.write_text(f'<robot name="three"><link name="base"/>{"".join(parts)}</robot>')
    return path


def test_big_tree_pins_hold(tmp_path, humanoid):
    model = ik.load_urdf(three_humanoids(tmp_path))
    assert model.nq == 3 * humanoid.nq
    one = humanoid_start(humanoid)
    q = np.concatenate([one, one, one])
    assert list(model.joint_names[: humanoid.nq]) == [f"a_{j}" for j in humanoid.joint_names]
    pins = ["a_l_foot", "a_r_foot", "a_l_hand", "b_l_hand", "b_r_foot", "c_head"]
    goal = model.link_pose(q, "a_torso")[:3, 3]
    (slip, turn), _ = worst_slip(model, q, pins, "a_r_hand", goal)
    assert slip < SLIP_M and turn < SLIP_RAD


def test_drag_first_lets_pins_give_way_where_pins_first_does_not(marionette):
    """The two modes differ where they should: the same drag slips the feet more in
    drag_first (the drag wins) than pins_first allows."""
    q = marionette_home(marionette)
    goal = marionette.link_pose(q, "l_thigh")[:3, 3]
    drag_first, _ = worst_slip(
        marionette, q, ["l_foot", "r_foot"], "r_hand", goal, priority="drag_first"
    )
    pins_first, _ = worst_slip(marionette, q, ["l_foot", "r_foot"], "r_hand", goal)
    assert drag_first[0] > SLIP_M > pins_first[0]
