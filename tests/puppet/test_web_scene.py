"""The web scene's geometry, without a browser: faces that never coincide, and the
ray pick that selects the link a click lands on (puppet.ui.scene)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import viser

import puppet
from puppet.ui.scene import PuppetScene, box_insets, load_geometry

from .browser import free_port


def drawn_faces(part, pose, inset):
    """The six faces of a box as drawn, as (normal, offset, centre, half sizes in the
    face's plane along the box's two other axes)."""
    size = np.maximum(np.asarray(part.size) - 2 * inset, np.asarray(part.size) / 2)
    T = pose @ part.origin
    for axis in range(3):
        others = [a for a in range(3) if a != axis]
        for sign in (-1.0, 1.0):
            normal = sign * T[:3, axis]
            centre = T[:3, 3] + normal * size[axis] / 2
            yield normal, centre, T[:3, others], size[others] / 2


def coincident_faces(description, q, insets) -> list[tuple[str, str]]:
    """Pairs of boxes (links) with faces in one plane that overlap there, as drawn."""
    model = description.model
    parts = [v for v in load_geometry(model.source).visuals if v.link in model.link_names]
    poses = model.kinematics(q).poses()
    found = []
    for i, j in itertools.combinations(range(len(parts)), 2):
        a, b = parts[i], parts[j]
        if a.kind != "box" or b.kind != "box":
            continue
        pose_a, pose_b = (poses[model.link_index(p.link)] for p in (a, b))
        for na, ca, axes_a, half_a in drawn_faces(a, pose_a, insets[i]):
            for nb, cb, axes_b, half_b in drawn_faces(b, pose_b, insets[j]):
                if abs(abs(na @ nb) - 1) > 1e-9 or abs(na @ (cb - ca)) > 1e-7:
                    continue
                # overlap in the plane, along a's two in-plane axes (the boxes are aligned)
                reach_b = np.abs(axes_a.T @ axes_b) @ half_b
                if np.all(np.abs(axes_a.T @ (cb - ca)) < half_a + reach_b - 1e-7):
                    found.append((a.link, b.link))
    return found


@pytest.mark.parametrize("name", ["marionette", "arm7", "op3"])
def test_no_two_boxes_are_drawn_with_faces_in_one_plane(name):
    """The marionette is built of boxes face to face (66 pairs of faces in one plane
    at home, drawn as they are): each is drawn a step inside the others."""
    description = puppet.load(name)
    model = description.model
    parts = [v for v in load_geometry(model.source).visuals if v.link in model.link_names]
    q = description.home
    as_given = coincident_faces(description, q, [0.0] * len(parts))
    if name == "marionette":
        assert len(as_given) > 20  # the test sees them where they are
    insets = box_insets(parts, model.kinematics(q).poses(), list(model.link_names))
    assert coincident_faces(description, q, insets) == []
    assert max(insets) < 0.002  # drawn within 2 mm of the URDF's sizes


@pytest.fixture(scope="module")
def scene():
    description = puppet.load("marionette")
    model = description.model
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        yield description, PuppetScene(server, model, load_geometry(model.source), description.home)
    finally:
        server.stop()


def test_a_click_picks_the_link_whose_primitive_its_ray_meets_first(scene):
    description, puppet_scene = scene
    model = description.model
    q = description.home
    geometry = load_geometry(model.source)
    rng = np.random.default_rng(3)
    checked = 0
    for part in geometry.visuals:
        centre = (model.link_pose(q, part.link) @ part.origin)[:3, 3]
        for _ in range(4):
            direction = rng.normal(size=3)
            origin = centre + 2.0 * direction / np.linalg.norm(direction)
            link = puppet_scene.pick(q, origin, centre - origin)
            assert link is not None  # a ray through a primitive's centre meets something
            if link == geometry.handle[part.link]:
                checked += 1
            # A ray away from the puppet, or past it, meets nothing.
            assert puppet_scene.pick(q, origin, origin - centre) is None
    assert checked > len(geometry.visuals)  # most are not hidden behind another part


def test_a_pick_follows_the_pose(scene):
    """The ray is met where the link is now, not where it was when the scene began."""
    description, puppet_scene = scene
    model = description.model
    q = description.home.copy()
    part = next(v for v in load_geometry(model.source).visuals if v.link == "l_palm")
    moved = q.copy()
    moved[model.joint_index("l_shoulder_pitch")] += 0.8
    centre = (model.link_pose(moved, "l_palm") @ part.origin)[:3, 3]
    origin = centre + np.array([0.0, 2.0, 0.0])
    assert puppet_scene.pick(moved, origin, centre - origin) == "l_hand"
    assert puppet_scene.pick(q, origin, centre - origin) != "l_hand"


def test_the_support_polygon_and_the_com_are_drawn_green_inside_red_at_the_edge(scene):
    from puppet.control.state import Balance, State

    description, drawn = scene
    q = description.home
    square = np.array([[0.1, 0.1], [-0.1, 0.1], [-0.1, -0.1], [0.1, -0.1]])
    state = State(0.0, 0, q, q, balance=Balance(square, np.array([0.02, 0.01, 0.3]), 0.05))
    drawn.show(state, set())
    assert drawn.support.visible and drawn.com.visible
    assert drawn.support.points.shape == (4, 2, 3)
    assert np.allclose(drawn.support.points[:, 1], np.roll(drawn.support.points[:, 0], -1, 0))
    assert np.allclose(drawn.com.position, [0.02, 0.01, 0.0])  # on the ground
    assert tuple(drawn.com.color) == (40, 180, 70)
    edge = State(0.0, 1, q, q, balance=Balance(square, np.array([0.099, 0.0, 0.3]), 0.0005))
    drawn.show(edge, set())
    assert tuple(drawn.com.color) == (220, 40, 40)
    drawn.show(State(0.0, 2, q, q), set())
    assert not drawn.support.visible and not drawn.com.visible
