"""The IK benchmark's robots and tasks: example-robot-data humanoids and the panda,
trees of several humanoids, and chains of any length (URDF text made here).

A case is one drag and its pins: the dragged link (position), pose pins, and for
the panda a position pin at the elbow.
"""

from __future__ import annotations

import sysconfig
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"


@dataclass(frozen=True)
class Case:
    """A benchmark task on a URDF (its XML text)."""

    name: str
    urdf: str  # the XML text
    drag: str
    pins: tuple[str, ...]  # pose pins
    position_pins: tuple[str, ...] = ()

    @property
    def all_pins(self) -> tuple[str, ...]:
        return self.pins + self.position_pins


def _read(relative: str) -> str | None:
    path = ROBOTS / relative
    return path.read_text() if path.exists() else None


# name, URDF under ROBOTS, dragged link, pose pins, position pins
PEERS = (
    ("g1", "g1_description/urdf/g1_29dof_rev_1_0.urdf", "left_rubber_hand",
     ("right_rubber_hand", "left_ankle_roll_link", "right_ankle_roll_link"), ()),
    ("human", "human_description/robots/human.urdf", "left_hand",
     ("right_hand", "left_foot", "right_foot"), ()),
    ("talos", "talos_data/robots/talos_reduced.urdf", "wrist_left_ft_tool_link",
     ("wrist_right_ft_tool_link", "left_sole_link", "right_sole_link"), ()),
    ("panda", "panda_description/urdf/panda.urdf", "panda_hand", (), ("panda_link4",)),
)  # fmt: skip


def peer_cases() -> list[Case]:
    """The issue's four peers' tasks (empty when example-robot-data is absent)."""
    cases = []
    for name, relative, drag, pins, position_pins in PEERS:
        text = _read(relative)
        if text:
            cases.append(Case(name, text, drag, pins, position_pins))
    return cases


def humanoid_tree(copies: int) -> Case | None:
    """`copies` human.urdf humanoids on one root: 36 joints each. The first one's left
    hand is dragged; every foot, and the first one's right hand, are pinned."""
    text = _read("human_description/robots/human.urdf")
    if text is None:
        return None
    from lxml import etree

    source = etree.fromstring(text.encode())
    robot = etree.Element("robot", name=f"humans{copies}")
    etree.SubElement(robot, "link", name="stage")
    for c in range(copies):
        prefix = f"h{c}_"
        for el in source.iterchildren("link", "joint"):
            copy = etree.fromstring(etree.tostring(el))
            copy.set("name", prefix + copy.get("name"))
            for tag in ("parent", "child", "mimic"):
                for ref in copy.iter(tag):
                    key = "joint" if tag == "mimic" else "link"
                    ref.set(key, prefix + ref.get(key))
            robot.append(copy)
        root = _root_link(source)
        joint = etree.SubElement(robot, "joint", name=f"{prefix}mount", type="fixed")
        etree.SubElement(joint, "parent", link="stage")
        etree.SubElement(joint, "child", link=prefix + root)
        etree.SubElement(joint, "origin", xyz=f"{1.0 * c} 0 0", rpy="0 0 0")
    feet = [f"h{c}_{side}_foot" for c in range(copies) for side in ("left", "right")]
    pins = ["h0_right_hand", *feet]
    xml = etree.tostring(robot, encoding="unicode")
    return Case(f"humans x{copies}", xml, "h0_left_hand", tuple(pins))


def _root_link(robot) -> str:
    children = {j.find("child").get("link") for j in robot.iterchildren("joint")}
    names = (link.get("name") for link in robot.iterchildren("link"))
    return next(name for name in names if name not in children)


def chain(links: int) -> Case:
    """A serial chain of `links` links and links - 1 revolute joints, axes turning
    x, y, z, 0.1 m apart. Its tip is dragged and its middle link pinned."""
    parts = [f'<robot name="chain{links}">']
    parts += [f'<link name="l{i}"/>' for i in range(links)]
    axes = ("1 0 0", "0 1 0", "0 0 1")
    for i in range(1, links):
        parts.append(
            f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/>'
            f'<child link="l{i}"/><origin xyz="0 0 0.1"/><axis xyz="{axes[i % 3]}"/>'
            '<limit lower="-2" upper="2" velocity="4" effort="1"/></joint>'
        )
    parts.append("</robot>")
    return Case(f"chain {links}", "".join(parts), f"l{links - 1}", (f"l{links // 2}",))


def start_pose(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """A bent pose away from singularities and limits: 20 % of the way from the
    range's middle toward alternating ends (0.3 rad where a range is unbounded)."""
    with np.errstate(invalid="ignore"):  # a floating base's ranges: -inf + inf
        mid = np.where(np.isfinite(lower + upper), 0.5 * (lower + upper), 0.0)
    half = np.where(np.isfinite(upper - lower), 0.5 * (upper - lower), 1.5)
    sign = np.where(np.arange(len(lower)) % 2 == 0, 1.0, -1.0)
    return mid + 0.2 * half * sign
