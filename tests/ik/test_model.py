"""Kinematic model: loading real URDF files, FK and Jacobians, bad input."""

import re
import sysconfig
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import ik
from ik import so3

from .conftest import URDF, random_q

# example-robot-data (the test extra): published robot descriptions, as cmeel installs them
ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
FILES = ["arm7.urdf", "humanoid.urdf"]


def finite_difference_jacobian(model, q, link, point, h=1e-6):
    """Central differences of link_pose: linear velocity of the point, angular velocity."""
    J = np.zeros((6, model.nq))
    p = np.append(point, 1.0)
    R0 = model.link_pose(q, link)[:3, :3]
    for i in range(model.nq):
        dq = np.zeros(model.nq)
        dq[i] = h
        Tp, Tm = model.link_pose(q + dq, link), model.link_pose(q - dq, link)
        J[:3, i] = ((Tp @ p)[:3] - (Tm @ p)[:3]) / (2 * h)
        W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ R0.T  # [omega]x
        J[3:, i] = (W[2, 1], W[0, 2], W[1, 0])
    return J


def any_q(model, rng) -> np.ndarray:
    """A random q in range, and for a floating base a random base pose."""
    q = random_q(model, rng)
    if model.floating_base:
        q[:3] = rng.uniform(-1, 1, 3)
        q[3:6] = so3.log(so3.exp(rng.normal(size=3)))
    return q


@pytest.mark.parametrize("floating", [False, True])
@pytest.mark.parametrize("file", FILES)
def test_jacobian_matches_finite_differences(file, floating):
    model = ik.load_urdf(URDF / file, floating_base=floating)
    rng = np.random.default_rng(3)
    for _ in range(4):
        q = any_q(model, rng)
        for link in rng.choice(model.link_names, 5, replace=False):
            point = rng.uniform(-0.05, 0.05, 3)
            J = model.jacobian(q, link, point=point)
            assert np.abs(J - finite_difference_jacobian(model, q, link, point)).max() < 1e-7


def pinocchio_config(pm, model, q):
    """Pinocchio's q for our q: continuous joints as (cos, sin), mimic joints expanded."""
    tree = model.tree
    pq = np.zeros(pm.nq)
    for node, name in enumerate(tree.node_names):
        joint = pm.joints[pm.getJointId(name)]
        theta = tree.mult[node] * q[tree.master[node]] + tree.offset[node]
        if joint.nq == 2:
            pq[joint.idx_q : joint.idx_q + 2] = np.cos(theta), np.sin(theta)
        else:
            pq[joint.idx_q] = theta
    return pq


@pytest.mark.parametrize("file", FILES)
def test_agrees_with_pinocchio(file):
    model = ik.load_urdf(URDF / file)
    pm = pin.buildModelFromUrdf(str(URDF / file))
    data = pm.createData()
    tree = model.tree
    columns = np.zeros((pm.nv, model.nq))  # Pinocchio v -> our q, with mimic multipliers
    for node, name in enumerate(tree.node_names):
        columns[pm.joints[pm.getJointId(name)].idx_v, tree.master[node]] = tree.mult[node]
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = random_q(model, rng)
        pin.computeJointJacobians(pm, data, pinocchio_config(pm, model, q))
        pin.updateFramePlacements(pm, data)
        for link in model.link_names:
            fid = pm.getFrameId(link)
            assert np.allclose(model.link_pose(q, link), data.oMf[fid].homogeneous, atol=1e-12)
            Jp = pin.getFrameJacobian(pm, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            assert np.allclose(model.jacobian(q, link), Jp @ columns, atol=1e-12)


def test_joint_table(humanoid):
    names = humanoid.joint_names
    assert len(names) == 30
    assert "l_finger_mirror" not in names and "l_finger" in names  # mimic follows its master
    assert "l_palm" not in names  # fixed
    assert names[:2] == ("waist_yaw", "waist_pitch")  # file order
    i = humanoid.joint_index("head_yaw")
    assert humanoid.lower[i] == -np.inf and humanoid.upper[i] == np.inf
    assert humanoid.velocity_limit[i] == 6.0
    k = humanoid.joint_index("l_knee")
    assert (humanoid.lower[k], humanoid.upper[k]) == (-0.05, 2.4)
    assert np.all(humanoid.neutral() >= humanoid.lower)
    assert humanoid.neutral()[humanoid.joint_index("l_finger")] == 0.0


def test_mimic_joint_moves_with_master(humanoid):
    q = humanoid.neutral()
    q[humanoid.joint_index("l_finger")] = 0.015
    a = humanoid.link_pose(q, "l_finger_a")[:3, 3]
    b = humanoid.link_pose(q, "l_finger_b")[:3, 3]
    hand = humanoid.link_pose(q, "l_hand")
    gap = hand[:3, :3].T @ (a - b)
    assert gap[0] == pytest.approx(0.03 + 2 * 0.015)  # each finger opens by 15 mm


def test_floating_base_coordinates():
    model = ik.load_urdf(URDF / "arm7.urdf", floating_base=True)
    assert model.joint_names[:6] == ik.BASE_COORDS
    assert np.all(np.isinf(model.lower[:6]))
    q = model.neutral()
    q[:3] = (0.1, -0.2, 0.3)
    q[3:6] = (0.0, 0.0, np.pi / 2)
    T = model.link_pose(q, "base")
    assert np.allclose(T[:3, 3], (0.1, -0.2, 0.3))
    assert np.allclose(T[:3, :3] @ [1, 0, 0], [0, 1, 0])


def test_urdf_from_string_equals_file(arm):
    text = (URDF / "arm7.urdf").read_text()
    model = ik.load_urdf(text)
    q = np.linspace(-1, 1, 7)
    assert np.allclose(model.link_pose(q, "tool"), arm.link_pose(q, "tool"))


def test_mesh_files_are_never_opened(humanoid):
    # humanoid.urdf names package:// meshes and collision meshes that do not exist.
    assert "package://" in (URDF / "humanoid.urdf").read_text()
    assert len(humanoid.link_names) == 42


ROBOT = """<robot name="r">{}</robot>"""
LINK = '<link name="{}"/>'
JOINT = (
    '<joint name="{n}" type="{t}"><parent link="{p}"/><child link="{c}"/>'
    '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
)


@pytest.mark.parametrize(
    ("xml", "message"),
    [
        ("<robot name='r'><link name='a'>", "malformed XML"),
        (ROBOT.format(LINK.format("a") + LINK.format("b")), "2 roots (a, b)"),
        (
            ROBOT.format(
                LINK.format("a")
                + LINK.format("b")
                + JOINT.format(n="j1", t="revolute", p="a", c="b")
                + JOINT.format(n="j2", t="revolute", p="b", c="a")
            ),
            "loop",
        ),
        (
            ROBOT.format(
                LINK.format("a")
                + LINK.format("b")
                + LINK.format("c")
                + JOINT.format(n="j1", t="revolute", p="a", c="c")
                + JOINT.format(n="j2", t="revolute", p="b", c="c")
            ),
            "child of both",
        ),
        (
            ROBOT.format(LINK.format("a") + JOINT.format(n="j1", t="revolute", p="a", c="zz")),
            "unknown link 'zz'",
        ),
        (
            ROBOT.format(
                LINK.format("a") + LINK.format("b") + JOINT.format(n="j1", t="planar", p="a", c="b")
            ),
            "type 'planar'",
        ),
        (
            ROBOT.format(
                LINK.format("a")
                + LINK.format("b")
                + '<joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>'
            ),
            "has no <limit>",
        ),
        (
            ROBOT.format(
                LINK.format("a")
                + LINK.format("b")
                + JOINT.format(n="j", t="revolute", p="a", c="b").replace(
                    "</joint>", '<mimic joint="ghost"/></joint>'
                )
            ),
            "mimics unknown joint 'ghost'",
        ),
        ("<model/>", "not <robot>"),
    ],
)
def test_bad_urdf_is_named(xml, message):
    with pytest.raises(ik.ModelError, match=message.replace("(", r"\(").replace(")", r"\)")):
        ik.load_urdf(xml)


def test_bad_file_names_file_and_line(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text(
        '<robot name="r">\n<link name="a"/>\n<joint name="j" type="revolute">\n</robot>\n'
    )
    with pytest.raises(ik.ModelError, match=r"broken\.urdf.*line 4"):
        ik.load_urdf(path)
    with pytest.raises(ik.ModelError, match="missing.urdf"):
        ik.load_urdf(tmp_path / "missing.urdf")


def test_unknown_names_and_bad_q(arm):
    with pytest.raises(ik.ModelError, match="unknown link 'hand'"):
        arm.link_pose(arm.neutral(), "hand")
    with pytest.raises(ik.ModelError, match="unknown joint 'elbow'"):
        arm.joint_index("elbow")
    with pytest.raises(ValueError, match="shape"):
        arm.link_pose(np.zeros(6), "tool")
    with pytest.raises(ValueError, match="not finite at joint3"):
        arm.link_pose([0, 0, np.nan, 0, 0, 0, 0], "tool")


def two_links(joint_attrs: str = "", limit: str = 'lower="-1" upper="1"', extra: str = "") -> str:
    return ROBOT.format(
        LINK.format("a")
        + LINK.format("b")
        + LINK.format("c")
        + '<joint name="j0" type="revolute"><parent link="a"/><child link="b"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        f'<joint name="j" type="revolute"><parent link="b"/><child link="c"/>'
        f'<axis xyz="{joint_attrs or "0 0 1"}"/><limit {limit} effort="1" velocity="1"/>'
        f"{extra}</joint>"
    )


@pytest.mark.parametrize(
    ("xml", "message"),
    [
        (two_links(limit='lower="nan" upper="1"'), "joint 'j' <limit lower=\"nan\">"),
        (two_links(limit='lower="-1" upper="inf"'), "joint 'j' <limit upper=\"inf\">"),
        (two_links(extra='<mimic joint="j0" multiplier="nan"/>'), 'mimic multiplier="nan"'),
        (two_links(extra='<mimic joint="j0" offset="inf"/>'), 'mimic offset="inf"'),
        (two_links(joint_attrs="0 1"), "joint 'j' <axis xyz=\"0.0 1.0\">"),
    ],
)
def test_non_finite_or_malformed_numbers_name_the_joint_attribute_and_value(xml, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        ik.load_urdf(xml)


@pytest.mark.parametrize("velocity", ["nan", "-5", "inf"])
def test_a_velocity_limit_that_is_not_positive_is_refused(tmp_path, velocity):
    path = tmp_path / "v.urdf"
    path.write_text(two_links().replace('velocity="1"', f'velocity="{velocity}"', 1))
    shown = re.escape(f'<limit velocity="{float(velocity)}">')
    with pytest.raises(ValueError, match=rf"v\.urdf:\d+: joint 'j0' {shown} must be a number > 0"):
        ik.load_urdf(path)


@pytest.mark.parametrize("zero", ["0", "0.0"])
def test_a_zero_velocity_limit_is_read_as_none_given_with_one_warning(tmp_path, caplog, zero):
    """Vendor files write velocity="0" for "no limit" (Pinocchio and yourdfpy load them)."""
    path = tmp_path / "v.urdf"
    path.write_text(two_links().replace('velocity="1"', f'velocity="{zero}"'))
    with caplog.at_level("WARNING", logger="ik"):
        model = ik.load_urdf(path)
    assert np.all(np.isinf(model.velocity_limit))
    warned = [r.getMessage() for r in caplog.records if r.name == "ik"]
    assert len(warned) == 1 and "v.urdf" in warned[0] and "'j0', 'j'" in warned[0]


def test_romeo_whose_hands_say_velocity_0_loads():
    model = ik.load_urdf(ROBOTS / "romeo_description/urdf/romeo.urdf")  # the test extra's
    assert np.isinf(model.velocity_limit[model.joint_index("LHand")])
    assert np.isfinite(model.velocity_limit[model.joint_index("LKneePitch")])


def test_an_empty_source_is_named_as_such():
    with pytest.raises(ValueError, match="the URDF source is empty"):
        ik.load_urdf("")


def test_the_demo_runs_from_any_folder_on_the_bundled_humanoid(tmp_path):
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "ik.demo"], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert (ik.EXAMPLES / "humanoid.urdf").is_file()


PUPPETS = Path(__file__).resolve().parents[2] / "puppet" / "models"
COM_FILES = [
    URDF / "humanoid.urdf",
    URDF / "arm7.urdf",
    PUPPETS / "marionette.urdf",
    PUPPETS / "op3.urdf",
    ROBOTS / "g1_description/urdf/g1_29dof_rev_1_0.urdf",
    ROBOTS / "talos_data/robots/talos_reduced.urdf",
    ROBOTS / "romeo_description/urdf/romeo.urdf",
]


def free_flyer_config(pm, model, q):
    """Pinocchio's free-flyer q for our floating q: base position, its rotation vector
    as a quaternion (x, y, z, w), then the joints."""
    pq = pinocchio_config(pm, model, q)
    pq[:3] = q[:3]
    pq[3:7] = pin.Quaternion(so3.exp(q[3:6])).coeffs()
    return pq


@pytest.mark.parametrize("path", COM_FILES, ids=lambda p: p.stem)
def test_centre_of_mass_matches_pinocchio(path):
    """Pinocchio with a free flyer counts the root link's mass too: our fixed-base
    model at a given q is its free flyer at the identity, and our floating base any."""
    fixed, floating = ik.load_urdf(path), ik.load_urdf(path, floating_base=True)
    pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    data = pm.createData()
    assert fixed.mass == pytest.approx(pin.computeTotalMass(pm), abs=1e-12)
    rng = np.random.default_rng(7)
    for _ in range(4):
        q = random_q(floating, rng)
        q[:3] = rng.uniform(-1, 1, 3)
        q[3:6] = rng.uniform(-1.5, 1.5, 3)
        expected = pin.centerOfMass(pm, data, free_flyer_config(pm, floating, q))
        assert np.allclose(floating.com(q), expected, atol=1e-9)
        q[:6] = 0.0
        expected = pin.centerOfMass(pm, data, free_flyer_config(pm, floating, q))
        assert np.allclose(fixed.com(q[6:]), expected, atol=1e-9)


@pytest.mark.parametrize("floating", [False, True])
@pytest.mark.parametrize("file", FILES)
def test_com_jacobian_matches_finite_differences(file, floating):
    model = ik.load_urdf(URDF / file, floating_base=floating)
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = any_q(model, rng)
        h = 1e-6
        numeric = np.column_stack(
            [(model.com(q + h * e) - model.com(q - h * e)) / (2 * h) for e in np.eye(model.nq)]
        )
        assert np.allclose(model.com_jacobian(q), numeric, atol=1e-7)


def test_a_model_without_inertials_says_so_when_asked_for_its_com():
    model = ik.load_urdf(two_links())
    assert model.mass == 0.0
    with pytest.raises(ValueError, match="has no mass: its URDF gives no <inertial>"):
        model.com(model.neutral())


def test_a_negative_mass_names_the_link(tmp_path):
    text = two_links().replace(
        '<link name="b"/>', '<link name="b"><inertial><mass value="-1"/></inertial></link>'
    )
    path = tmp_path / "m.urdf"
    path.write_text(text)
    with pytest.raises(
        ValueError, match=r"m\.urdf:\d+: link 'b' <mass value=\"-1.0\"> must be >= 0 kg"
    ):
        ik.load_urdf(path)
