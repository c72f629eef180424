"""Reading a URDF into plain joint and link records, with clear errors.

yourdfpy does the element parsing. The XML is first parsed strictly here,
because yourdfpy silently *recovers* from malformed XML, and a half-read
robot is a silent wrong answer; the strict parse also gives line numbers.
Mesh files are never opened.
"""

from __future__ import annotations

import io
import logging
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree

from .errors import ModelError
from .shapes import Shape

log = logging.getLogger("ik")
SUPPORTED = ("revolute", "continuous", "prismatic", "fixed")


@dataclass(frozen=True)
class JointRecord:
    """One URDF joint. origin: (4, 4) parent-link to joint frame (m); axis: unit, joint frame."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    velocity: float
    mimic: tuple[str, float, float] | None  # (master, multiplier, offset)
    line: int | None


@dataclass(frozen=True)
class RobotRecord:
    """The parsed robot: link names, joints in file order, and where it came from."""

    name: str
    source: str
    links: tuple[str, ...]
    joints: tuple[JointRecord, ...]
    root: str
    shapes: tuple[Shape, ...] = ()  # collision geometry (see collision_shapes)
    # Per link, in `links` order: mass (kg) and centre of mass (link frame, m); a link
    # without an <inertial> has mass 0.
    masses: tuple[float, ...] = ()
    centres: tuple[tuple[float, float, float], ...] = ()


def read_urdf(source: str | os.PathLike) -> RobotRecord:
    """Parse `source`, a path or a URDF XML string, and check that it is one tree."""
    data, where = _read_source(source)
    try:
        root_el = etree.fromstring(data, etree.XMLParser(remove_comments=True))
    except etree.XMLSyntaxError as exc:
        raise ModelError(f"{where}: malformed XML: {exc}") from None
    if etree.QName(root_el).localname != "robot":
        raise ModelError(f"{where}: the root element is <{root_el.tag}>, not <robot>")
    lines = {el.get("name"): el.sourceline for el in root_el.iterchildren("joint", "link")}
    _check_elements(root_el, where)
    import yourdfpy  # here, not at the top: it pulls in trimesh, half a second of start-up

    logger = logging.getLogger("yourdfpy")
    level = logger.level
    logger.setLevel(logging.CRITICAL)  # its warnings are about meshes we never load
    try:
        urdf = yourdfpy.URDF.load(
            io.BytesIO(data),
            build_scene_graph=False,
            load_meshes=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
        )
    except Exception as exc:  # yourdfpy raises bare Attribute/Value errors
        raise ModelError(f"{where}: cannot read the URDF: {exc}") from None
    finally:
        logger.setLevel(level)
    robot = urdf.robot
    links = tuple(link.name for link in robot.links)
    joints = tuple(_joint_record(j, where, lines.get(j.name)) for j in robot.joints)
    unlimited = [j.name for j in robot.joints if _zero_velocity(j)]
    if unlimited:
        log.warning(
            '%s: <limit velocity="0"> read as no velocity limit given (Pinocchio and '
            "yourdfpy load such files too), for joint%s %s",
            where, "s" * (len(unlimited) > 1), ", ".join(f"'{n}'" for n in unlimited),
        )  # fmt: skip
    root = _check_tree(links, joints, where)
    shapes = collision_shapes(robot)
    masses, centres = _inertials(robot, where, lines)
    return RobotRecord(robot.name or "robot", where, links, joints, root, shapes, masses, centres)


def _inertials(robot, where: str, lines: dict) -> tuple[tuple, tuple]:
    """Each link's mass (kg) and centre of mass in its frame (m); ModelError naming the
    link for a mass that is negative or not finite, or a centre that is not finite."""
    masses, centres = [], []
    for link in robot.links:
        inertial = link.inertial
        mass, centre = 0.0, (0.0, 0.0, 0.0)
        if inertial is not None and inertial.mass is not None:
            mass = float(inertial.mass)
            origin = np.eye(4) if inertial.origin is None else np.asarray(inertial.origin, float)
            centre = tuple(float(v) for v in origin[:3, 3])
            at = f"{where}:{lines[link.name]}" if lines.get(link.name) else where
            if not (np.isfinite(mass) and mass >= 0):
                raise ModelError(
                    f"{at}: link '{link.name}' <mass value=\"{mass}\"> must be >= 0 kg"
                )
            if not np.all(np.isfinite(centre)):
                raise ModelError(f"{at}: link '{link.name}' has a non-finite <inertial> origin")
        masses.append(mass)
        centres.append(centre)
    return tuple(masses), tuple(centres)


def collision_shapes(robot) -> tuple[Shape, ...]:
    """Each link's collision geometry: its <collision> primitives if it has any, else
    shapes that hold its <visual> primitives. A box stays a box, a sphere a sphere,
    a cylinder becomes the capsule of its radius and axis segment (which holds it).
    Meshes are left out (a puppet description can give their shapes)."""
    shapes = []
    for link in robot.links:
        parts = [c for c in link.collisions if _primitive(c.geometry)] or link.visuals
        for part in parts:
            shape = _shape_of(link.name, part)
            if shape is not None:
                shapes.append(shape)
    return tuple(shapes)


def _primitive(geometry) -> bool:
    return any(g is not None for g in (geometry.box, geometry.sphere, geometry.cylinder))


def _shape_of(link: str, part) -> Shape | None:
    g = part.geometry
    origin = np.eye(4) if part.origin is None else np.asarray(part.origin, float)
    if g.box is not None:
        return Shape.box(link, np.asarray(g.box.size, float), origin)
    if g.sphere is not None:
        return Shape.sphere(link, float(g.sphere.radius), origin)
    if g.cylinder is not None:
        return Shape.capsule(link, float(g.cylinder.radius), 0.5 * float(g.cylinder.length), origin)
    return None


def _read_source(source: str | os.PathLike) -> tuple[bytes, str]:
    if isinstance(source, str) and not source.strip():
        raise ModelError("the URDF source is empty: give a file path or URDF XML")
    if isinstance(source, os.PathLike) or (isinstance(source, str) and "<" not in source):
        path = Path(source)
        try:
            return path.read_bytes(), str(path)
        except OSError as exc:
            raise ModelError(f"{path}: cannot read the URDF: {exc.strerror}") from None
    if isinstance(source, str):
        return source.encode(), "<urdf string>"
    raise ModelError(f"a URDF source must be a path or an XML string, not {type(source).__name__}")


def _check_elements(root_el, where: str) -> None:
    for el in root_el.iterchildren("joint"):
        name = el.get("name")
        at = f"{where}:{el.sourceline}"
        if not name:
            raise ModelError(f"{at}: a <joint> has no name")
        for tag in ("parent", "child"):
            child = el.find(tag)
            if child is None or not child.get("link"):
                raise ModelError(f"{at}: joint '{name}' has no <{tag} link=...>")
        kind = el.get("type")
        if kind not in SUPPORTED:
            raise ModelError(
                f"{at}: joint '{name}' has type '{kind}'; supported: {', '.join(SUPPORTED)}"
            )
    for el in root_el.iterchildren("link"):
        if not el.get("name"):
            raise ModelError(f"{where}:{el.sourceline}: a <link> has no name")


def _joint_record(j, where: str, line: int | None) -> JointRecord:
    at = f"{where}:{line}" if line else where
    axis = _axis(j, at)
    origin = np.eye(4) if j.origin is None else np.asarray(j.origin, float)
    if not np.all(np.isfinite(origin)):
        raise ModelError(f"{at}: joint '{j.name}' has a non-finite origin")
    lower, upper, velocity = _limits(j, at)
    mimic = None
    if j.mimic is not None and j.type != "fixed":
        mult = 1.0 if j.mimic.multiplier is None else float(j.mimic.multiplier)
        offset = 0.0 if j.mimic.offset is None else float(j.mimic.offset)
        for name, value in (("multiplier", mult), ("offset", offset)):
            if not np.isfinite(value):
                raise ModelError(f"{at}: joint '{j.name}' <mimic {name}=\"{value}\"> is not finite")
        mimic = (j.mimic.joint, mult, offset)
    return JointRecord(
        j.name, j.type, j.parent, j.child, origin, axis, lower, upper, velocity, mimic, line
    )


def _axis(j, at: str) -> np.ndarray:
    """The joint's unit axis; ModelError naming the joint and the value."""
    axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, float)
    if axis.shape != (3,):
        raise ModelError(
            f"{at}: joint '{j.name}' <axis xyz=\"{' '.join(map(str, axis.ravel()))}\"> "
            "needs three numbers"
        )
    if j.type == "fixed":
        return axis
    norm = float(np.linalg.norm(axis))
    if not np.isfinite(norm) or norm < 1e-9:
        raise ModelError(f"{at}: joint '{j.name}' has a zero or invalid axis {axis.tolist()}")
    return axis / norm


def _limits(j, at: str) -> tuple[float, float, float]:
    """(lower, upper, velocity) of a joint: rad or m, and rad/s or m/s (inf: none given
    for a continuous joint, or velocity="0"). Every number given must be finite,
    velocity > 0 or 0."""
    lower, upper, velocity = -np.inf, np.inf, np.inf
    if j.limit is None:
        if j.type in ("revolute", "prismatic"):
            raise ModelError(f"{at}: {j.type} joint '{j.name}' has no <limit>")
        return lower, upper, velocity
    if j.limit.velocity is not None and j.type != "fixed" and not _zero_velocity(j):
        velocity = float(j.limit.velocity)
        if not (np.isfinite(velocity) and velocity > 0):
            raise ModelError(
                f"{at}: joint '{j.name}' <limit velocity=\"{j.limit.velocity}\"> must be a "
                "number > 0 (rad/s or m/s)"
            )
    if j.type in ("revolute", "prismatic"):
        lower = float(j.limit.lower if j.limit.lower is not None else 0.0)
        upper = float(j.limit.upper if j.limit.upper is not None else 0.0)
        for name, value in (("lower", lower), ("upper", upper)):
            if not np.isfinite(value):
                raise ModelError(
                    f"{at}: joint '{j.name}' <limit {name}=\"{value}\"> is not a finite number"
                )
    if lower > upper:
        raise ModelError(f"{at}: joint '{j.name}' has lower limit {lower} > upper {upper}")
    return lower, upper, velocity


def _zero_velocity(j) -> bool:
    """velocity="0", as vendor files write "no limit" (Romeo's hands, Kinova's fingers)."""
    limit = j.limit
    return j.type != "fixed" and limit is not None and limit.velocity is not None and (
        float(limit.velocity) == 0.0)  # fmt: skip


def _check_tree(links: tuple[str, ...], joints: tuple[JointRecord, ...], where: str) -> str:
    """Return the root link; raise on duplicates, unknown links, loops or several roots."""
    if not links:
        raise ModelError(f"{where}: the robot has no links")
    for names, what in ((links, "link"), ([j.name for j in joints], "joint")):
        seen: set[str] = set()
        for name in names:
            if name in seen:
                raise ModelError(f"{where}: two {what}s are named '{name}'")
            seen.add(name)
    known = set(links)
    parent_of: dict[str, JointRecord] = {}
    for j in joints:
        at = f"{where}:{j.line}" if j.line else where
        for end in (j.parent, j.child):
            if end not in known:
                raise ModelError(f"{at}: joint '{j.name}' names unknown link '{end}'")
        if j.child in parent_of:
            other = parent_of[j.child].name
            raise ModelError(
                f"{at}: link '{j.child}' is the child of both '{other}' and '{j.name}' "
                "(a kinematic loop; a URDF must be a tree)"
            )
        parent_of[j.child] = j
    roots = [name for name in links if name not in parent_of]
    if len(roots) != 1:
        if not roots:
            raise ModelError(f"{where}: every link has a parent (a kinematic loop)")
        raise ModelError(
            f"{where}: the URDF has {len(roots)} roots ({', '.join(roots)}); "
            "it must have exactly one"
        )
    rooted = {roots[0]}  # links known to reach the root: each link is walked once
    for name in links:  # a cycle detached from the root shows as a link not reaching it
        path, link = [], name
        while link not in rooted:
            if link in path:
                raise ModelError(f"{where}: links around '{link}' form a kinematic loop")
            path.append(link)
            link = parent_of[link].parent
        rooted.update(path)
    return roots[0]
