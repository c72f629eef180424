"""Both bundled puppets load; every broken description names its file and entry."""

from __future__ import annotations

import re

import numpy as np
import pytest

import ik
import puppet

from .conftest import marionette_text, run, write_description


@pytest.mark.parametrize("name", ["marionette", "arm7", "op3"])
def test_bundled_puppets_load(name):
    description = puppet.load(name)
    model = description.model
    assert description.name == name
    assert {s.joint for s in description.servos} >= set(model.joint_names) - set(ik.BASE_COORDS)
    assert np.all(model.lower <= description.home) and np.all(description.home <= model.upper)
    assert np.all(model.lower <= description.reference)
    for spec in description.servos:  # ranges narrowed to what the servos allow
        if spec.joint in model.joint_names:
            low, high = spec.angle_range
            i = model.joint_index(spec.joint)
            assert low - 1e-9 <= model.lower[i] and model.upper[i] <= high + 1e-9
            assert model.velocity_limit[i] <= spec.speed_limit + 1e-9


def test_marionette_has_the_links_the_uis_use():
    description = puppet.load("marionette")
    for link in ("torso", "head", "l_hand", "r_hand", "l_foot", "r_foot"):
        description.model.link_index(link)
    assert len(description.model.joint_names) == 17
    assert description.direct == ("jaw",)
    assert description.default_pins == ("l_foot", "r_foot")
    assert puppet.load("arm7").model.link_names[-1] == "tool"


def test_the_bundled_puppets_keep_their_links_apart():
    from puppet.control.motion import Motion

    description = puppet.load("marionette")
    assert description.collision.enabled and description.collision.margin == 0.01
    solver = Motion(description).solver
    assert solver.options.self_collision and solver.collision is not None
    assert ("r_foot", "base") in {p[:2] for p in solver.collision.overlapping_at_home}
    off = Motion(description, solver_options={"self_collision": False}).solver
    assert off.collision is None


def test_a_description_loads_from_a_path(tmp_path):
    path = write_description(tmp_path, marionette_text(), "mine.toml")
    assert puppet.load(path).name == "marionette"
    assert puppet.load(str(path)).path == path


def SHAPE(body: str) -> dict[str, str]:  # noqa: N802 (reads as the table it writes)
    """A replacement that adds one [[collision.shape]] with `body`."""
    return {"margin = 0.01": "margin = 0.01\n[[collision.shape]]\n" + body}


BROKEN = [
    (
        {'joint = "l_knee"': 'joint = "l_kne"'},
        "servo #2 (joint 'l_kne'): the URDF 'marionette' has no actuated joint 'l_kne'",
    ),
    ({"id = 2\n": "id = 1\n"}, "servo #2 (joint 'l_knee'): ID 1 is also the ID of joint 'l_ankle'"),
    (
        {'id = 2\nmodel = "XL330-M288"': 'id = 2\nmodel = "XL331"'},
        "servo #2 (joint 'l_knee'): unknown servo model 'XL331'",
    ),
    (
        {"min = -0.6\nmax = 0.6": "min = -3.6\nmax = 0.6"},
        "servo #9 (joint 'head_tilt'): limits [-3.6000, 0.6000] rad are outside the XL330-M288's",
    ),
    (
        {"velocity_limit = 3.0": "velocity_limit = 3.0\noffset = 9000"},
        "servo #7 (joint 'torso_yaw'): offset 9000 ticks is outside 0-4095",
    ),
    (
        {"id = 2\n": 'id = "two"\n'},
        "servo #2 (joint 'l_knee'): 'id' must be an integer, not a string",
    ),
    (
        {"l_elbow = -0.5\nr_elbow": "l_elbow = 3.0\nr_elbow"},
        "[reference] l_elbow: 3.0 rad is outside the joint's range",
    ),
    ({'pins = ["l_foot", "r_foot"]': 'pins = ["l_fot"]'}, "pins: 'l_fot' is not a link"),
    ({"baudrate = 1000000": "baudrate = 1000000\nparity = 1"}, "[bus]: unknown key 'parity'"),
    ({"ik = false\n": ""}, "servo #18 (joint 'jaw'): the URDF 'marionette' has no actuated joint"),
    ({"protocol = 2.0": "protocol = 1.0"}, "the XL330-M288 speaks Protocol 2.0, the bus 1.0"),
    ({'name = "marionette"': 'name = "marionette"\nnmae = 3'}, "top level: unknown key 'nmae'"),
    ({'name = "marionette"': 'name = "marionette'}, "invalid TOML"),
    ({"margin = 0.01": "margin = 0.2"}, "[collision]: margin must be > 0 and at most 0.05 m"),
    ({"margin = 0.01": "margin = 0.01\nexclude = [['l_palm', 'l_shn']]"}, "exclude #1: 'l_shn'"),
    ({"margin = 0.01": "margin = 0.01\nexclude = ['l_palm']"}, "exclude #1 must be two link names"),
    ({"enabled = true": "enabled = 1"}, "[collision]: 'enabled' must be"),
    ({"margin = 0.01": "margin = 0.01\nmargn = 1"}, "[collision]: unknown key 'margn'"),
    (
        SHAPE("link = 'l_hnd'\nkind = 'sphere'\nradius = 0.01"),
        "[[collision.shape]] #1: 'l_hnd' is not a link of 'marionette'",
    ),
    (
        SHAPE("link = 'l_hand'\nkind = 'cylinder'\nradius = 0.01"),
        "[[collision.shape]] #1: kind must be sphere, capsule or box, not 'cylinder'",
    ),
    (
        SHAPE("link = 'l_hand'\nkind = 'sphere'\nradius = -0.01"),
        "[[collision.shape]] #1: 'radius' must be > 0 and at most 10 m, not -0.01",
    ),
    (
        SHAPE("link = 'l_hand'\nkind = 'box'\nradius = 0.01"),
        "[[collision.shape]] #1: a box takes size, not 'radius'",
    ),
    (
        SHAPE("link = 'l_hand'\nkind = 'box'\nsize = [0.01, 0.02]"),
        "[[collision.shape]] #1: 'size' must be three numbers",
    ),
    (
        SHAPE("link = 'l_hand'\nkind = 'capsule'\nradius = 0.01"),
        "[[collision.shape]] #1: 'length' is missing",
    ),
    (
        SHAPE("link = 'l_hand'\nkind = 'sphere'\nradus = 0.01"),
        "[[collision.shape]] #1: unknown key 'radus'",
    ),
]


@pytest.mark.parametrize(("replace", "message"), BROKEN)
def test_broken_descriptions_name_the_file_and_the_entry(tmp_path, replace, message):
    path = write_description(tmp_path, marionette_text(**replace))
    with pytest.raises(puppet.DescriptionError) as raised:
        puppet.load(path)
    assert str(raised.value).startswith(str(path))
    assert message in str(raised.value)
    assert "\n" not in str(raised.value)


def test_an_actuated_joint_without_a_servo_must_be_passive(tmp_path):
    text = marionette_text(**{'[[servo]]\njoint = "l_wrist"\nid = 13\nmodel = "XL330-M288"\n': ""})
    with pytest.raises(puppet.DescriptionError, match="actuated joint 'l_wrist' has no servo"):
        puppet.load(write_description(tmp_path, text))
    text = text.replace(
        'pins = ["l_foot", "r_foot"]', 'pins = ["l_foot", "r_foot"]\npassive = ["l_wrist"]'
    )
    description = puppet.load(write_description(tmp_path, text, "passive.toml"))
    i = description.model.joint_index("l_wrist")
    assert description.model.lower[i] == description.model.upper[i] == description.reference[i]


def test_missing_urdf_and_unknown_puppet(tmp_path):
    text = marionette_text().replace('urdf = "@marionette"', 'urdf = "nowhere.urdf"')
    with pytest.raises(puppet.DescriptionError, match="urdf: 'nowhere.urdf' does not exist"):
        puppet.load(write_description(tmp_path, text))
    with pytest.raises(puppet.DescriptionError, match="no puppet 'sparrow'"):
        puppet.load("sparrow")


def test_a_described_shape_replaces_the_urdfs_and_keeps_its_link_apart(tmp_path):
    """A 15 mm sphere on the hand point (a link the URDF draws nothing on) is watched:
    the hand dragged into its shin stops with the sphere, not just the palm, off it;
    a box given for the shin replaces the URDF's shin shapes."""
    shapes = (
        "margin = 0.01\n[[collision.shape]]\nlink = 'l_hand'\nkind = 'sphere'\n"
        "radius = 0.015\n[[collision.shape]]\nlink = 'l_shin'\nkind = 'box'\n"
        "size = [0.03, 0.03, 0.09]\nxyz = [0, 0, -0.045]\nrpy = [0, 0, 0.1]"
    )
    description = puppet.load(
        write_description(tmp_path, marionette_text(**{"margin = 0.01": shapes}))
    )
    model, home = description.model, description.home
    own = [s for s in description.collision_shapes if s.link in ("l_hand", "l_shin")]
    assert [(s.link, s.kind) for s in own] == [("l_hand", "sphere"), ("l_shin", "box")]
    assert own[1].origin[2, 3] == -0.045 and abs(own[1].origin[0, 1] + np.sin(0.1)) < 1e-12
    checker = description.self_collision()
    assert ("l_shin", "l_hand") in checker.pairs or ("l_hand", "l_shin") in checker.pairs
    solver = ik.PinDragSolver(model, priority="pins_first", self_collision=True)
    solver.collision = checker
    for foot in ("l_foot", "r_foot"):
        solver.pin(foot)
    goal = (model.kinematics(home).pose("l_shin") @ own[1].origin)[:3, 3]
    q = home.copy()
    for _ in range(150):
        solver.drag("l_hand", goal)
        q = solver.step(q, 0.01)
    kin = model.kinematics(q)
    sphere, shin = (checker.shapes.index(s) for s in own)
    gap = checker.distance(kin, sphere, shin)
    assert -1e-3 < gap < 0.025  # the sphere came to the shin and stayed out


COUPLING = '\n[[coupling]]\njoint = "head_pan"\nmaster = "torso_yaw"\nratio = -1.0\n'


def test_a_coupling_entry_holds_while_the_puppet_is_dragged(tmp_path):
    """[[coupling]]: the head counter-turns the torso through a whole drag."""
    description = puppet.load(write_description(tmp_path, marionette_text() + COUPLING))
    assert description.couplings == (puppet.description.Coupling("head_pan", "torso_yaw", -1.0),)
    bus = puppet.sim_bus(description, clock="virtual")
    chain, _ = puppet.open_chain(description, "sim", bus=bus, clock=bus.now)
    controller = puppet.Controller(description, chain, clock=bus.now)
    model = description.model
    head, torso = model.joint_index("head_pan"), model.joint_index("torso_yaw")
    state = run(controller, bus, 5)
    hand = model.link_pose(state.commanded, "l_hand")[:3, 3]
    turned = 0.0
    for k in range(150):
        controller.drag("l_hand", hand + np.array([0.0, 0.0006, 0.0]) * min(k, 100))
        state = run(controller, bus, 1)
        q = state.commanded
        assert abs(q[head] + q[torso]) <= 1e-4
        turned = max(turned, abs(q[torso]))
    assert turned > 0.01  # the torso took part


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ('joint = "head_pan"\nmaster = "tail"', "[[coupling]] #1: master 'tail' is not a joint"),
        ('joint = "head_pan"\nmaster = "head_pan"', "joint 'head_pan' is coupled to itself"),
        ('joint = "head_pan"\nmaster = "torso_yaw"\nratio = "2"', "'ratio' must be"),
        ('joint = "head_pan"\nmaster = "torso_yaw"\ngain = 2', "unknown key 'gain'"),
        ('master = "torso_yaw"', "[[coupling]] #1: 'joint' is missing"),
        ('joint = "head_pan"\nmaster = "torso_yaw"\noffset = inf', "'offset' must be a finite"),
    ],
)
def test_bad_coupling_entries_name_the_entry_and_the_key(tmp_path, entry, message):
    path = write_description(tmp_path, marionette_text() + f"\n[[coupling]]\n{entry}\n")
    with pytest.raises(puppet.DescriptionError, match=re.escape(message)):
        puppet.load(path)


BALANCE = '\n[balance]\nenabled = true\nsupport = ["l_foot", "r_foot"]\nmargin = 0.01\n'


def test_a_balanced_puppet_keeps_its_com_over_its_feet_through_a_lean(tmp_path):
    """[balance]: every command keeps it (here a drag of the head 40 cm forward), and
    the state says where the CoM is and how much margin is left."""
    description = puppet.load(write_description(tmp_path, marionette_text() + BALANCE))
    assert description.balance == puppet.description.BalanceConfig(True, ("l_foot", "r_foot"), 0.01)
    bus = puppet.sim_bus(description, clock="virtual")
    chain, _ = puppet.open_chain(description, "sim", bus=bus, clock=bus.now)
    controller = puppet.Controller(description, chain, clock=bus.now)
    model = description.model
    state = run(controller, bus, 5)
    assert state.balance is not None and state.balance.margin > 0
    head = model.link_pose(state.commanded, "head")[:3, 3]
    least = np.inf
    for k in range(250):
        controller.drag("head", head + np.array([0.4, 0.0, 0.0]) * min(k, 200) / 200)
        state = run(controller, bus, 1)
        least = min(least, state.balance.margin)
        assert state.balance.margin >= 0.0
        assert state.balance.support.shape[1] == 2 and state.balance.com.shape == (3,)
    assert least < 0.003  # it leant to the edge of what balance allows
    assert not puppet.load("marionette").balance.enabled  # the bundled one: off


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ("enabled = true", "[balance]: 'support' must name the links it stands on"),
        ('support = ["l_fot"]', "[balance]: support 'l_fot' is not a link"),
        ('enabled = true\nsupport = ["l_foot"]\nmargin = 0.5', "'margin' must be in [0, 0.1] m"),
        ('enabled = true\nsupport = ["l_foot"]\nkeep = 1', "[balance]: unknown key 'keep'"),
        ('enabled = "yes"', "'enabled' must be"),
    ],
)
def test_bad_balance_tables_name_the_key(tmp_path, table, message):
    path = write_description(tmp_path, marionette_text() + f"\n[balance]\n{table}\n")
    with pytest.raises(puppet.DescriptionError, match=re.escape(message)):
        puppet.load(path)


WALL = (
    '\n[[obstacle]]\nname = "wall"\nkind = "box"\nsize = [0.04, 0.2, 0.3]\n'
    "xyz = [0.07, 0.04, 0.15]\n"
)


def test_an_obstacle_entry_stops_a_hand_dragged_into_it(tmp_path):
    """[[obstacle]]: the left hand is dragged through a wall; what the servos report
    keeps every link off it (1 mm), the pins hold, and the state names the pair."""
    description = puppet.load(write_description(tmp_path, marionette_text() + WALL))
    (wall,) = description.obstacles
    assert wall.name == "wall" and np.allclose(wall.pose[:3, 3], [0.07, 0.04, 0.15])
    bus = puppet.sim_bus(description, clock="virtual")
    chain, _ = puppet.open_chain(description, "sim", bus=bus, clock=bus.now)
    controller = puppet.Controller(description, chain, clock=bus.now)
    model = description.model
    collision = model.self_collision(obstacles=description.obstacles, self_pairs=False)
    state = run(controller, bus, 5)
    hand = model.link_pose(state.commanded, "l_hand")[:3, 3]
    touched = set()
    for k in range(200):
        controller.drag("l_hand", hand + np.array([0.2, 0.0, 0.0]) * min(k, 100) / 100)
        state = run(controller, bus, 1)
        kin = model.kinematics(state.measured[controller.layout.ik_coords])
        wall_index = len(collision.shapes) - 1
        for i, _ in enumerate(collision.shapes[:-1]):
            if (wall_index, i) in map(tuple, collision.shape_pairs):
                assert collision.distance(kin, wall_index, i) > -1e-3
        touched |= {c.link_a + c.link_b for c in state.contacts if "wall" in (c.link_a, c.link_b)}
    assert touched == {"l_palmwall"}  # held off the wall, and the state said so
    reached = model.link_pose(state.commanded, "l_hand")[:3, 3]
    assert reached[0] < 0.05  # short of the wall's face (x = 0.05 m)
    assert not state.faults


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ('kind = "box"\nsize = [1, 1, 1]', "[[obstacle]] #1: 'name' is missing"),
        (
            'name = "head"\nkind = "sphere"\nradius = 0.1',
            "[[obstacle]] #1: 'name' 'head' is a link's",
        ),
        ('name = "w"\nkind = "cone"', "[[obstacle]] #1: kind must be sphere, capsule or box"),
        (
            'name = "w"\nkind = "box"\nradius = 0.1',
            "[[obstacle]] #1: a box takes size, not 'radius'",
        ),
        ('name = "w"\nkind = "box"\nsize = [1, -1, 1]', "[[obstacle]] #1: 'size' must be each > 0"),
        (
            'name = "w"\nkind = "sphere"\nradius = 0.1\nlink = "head"',
            "[[obstacle]] #1: unknown key 'link'",
        ),
        (
            'name = "w"\nkind = "sphere"\nradius = 0.1\nxyz = [0, 0]',
            "[[obstacle]] #1: 'xyz' must be three numbers",
        ),
        ('name = "w"\nkind = "capsule"\nradius = 0.1', "[[obstacle]] #1: 'length' is missing"),
    ],
)
def test_bad_obstacle_entries_name_the_entry_and_the_key(tmp_path, entry, message):
    path = write_description(tmp_path, marionette_text() + f"\n[[obstacle]]\n{entry}\n")
    with pytest.raises(puppet.DescriptionError, match=re.escape(message)):
        puppet.load(path)


def test_a_second_obstacle_of_the_same_name_is_refused(tmp_path):
    twice = WALL + WALL.replace("xyz = [0.07", "xyz = [0.5")
    path = write_description(tmp_path, marionette_text() + twice)
    with pytest.raises(
        puppet.DescriptionError,
        match=re.escape("[[obstacle]] #2: 'name' 'wall' is another obstacle's"),
    ):
        puppet.load(path)
