"""ik.collision: GJK distances against a brute-force minimisation, and distance
gradients against finite differences on a real URDF."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

import ik
from ik.collision import Core, Shape, core_distance

KINDS = ("sphere", "capsule", "box")


def _shape(kind: str, rng: np.random.Generator) -> Shape:
    if kind == "sphere":
        return Shape.sphere("a", rng.uniform(0.005, 0.03))
    if kind == "capsule":
        return Shape.capsule("a", rng.uniform(0.005, 0.02), rng.uniform(0.0, 0.05))
    return Shape.box("a", rng.uniform(0.002, 0.08, 3))


def _pose(rng: np.random.Generator, spread: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.random(random_state=rng.integers(1 << 31)).as_matrix()
    T[:3, 3] = rng.uniform(-spread, spread, 3)
    return T


def _brute_force(a: Core, b: Core, rng: np.random.Generator) -> float:
    """min |p_a - p_b| over both cores, each point c + R (e * t), t in [-1, 1]^3."""

    def gap(x):
        pa = a.centre + a.rotation @ (a.half * x[:3])
        pb = b.centre + b.rotation @ (b.half * x[3:])
        return float((pa - pb) @ (pa - pb))

    best = np.inf
    for _ in range(4):  # convex: every start ends at the minimum, up to tolerance
        result = minimize(
            gap,
            rng.uniform(-1, 1, 6),
            method="L-BFGS-B",
            bounds=[(-1, 1)] * 6,
            options={"ftol": 1e-24, "gtol": 1e-16, "maxiter": 2000},
        )
        best = min(best, result.fun)
    return float(np.sqrt(max(best, 0.0)))


@settings(max_examples=80, deadline=None)
@given(st.sampled_from(KINDS), st.sampled_from(KINDS), st.integers(0, 2**31), st.floats(0.0, 0.12))
def test_gjk_distance_matches_a_brute_force_minimisation(kind_a, kind_b, seed, spread):
    rng = np.random.default_rng(seed)
    a, b = _shape(kind_a, rng), _shape(kind_b, rng)
    core_a = Core(_pose(rng, spread) @ a.origin, a.half)
    core_b = Core(_pose(rng, spread) @ b.origin, b.half)
    closest = core_distance(core_a, core_b)
    expected = _brute_force(core_a, core_b, rng)
    assert closest.distance == pytest.approx(expected, abs=2e-7)
    if closest.distance > 0:
        # the witnesses lie on their cores and are as far apart as reported
        assert np.linalg.norm(closest.on_a - closest.on_b) == pytest.approx(closest.distance)
        for core, point in ((core_a, closest.on_a), (core_b, closest.on_b)):
            local = core.rotation.T @ (point - core.centre)
            assert np.all(np.abs(local) <= core.half + 1e-9)


def test_touching_boxes_and_a_sphere_inside_a_box_meet():
    box = Shape.box("a", [0.1, 0.1, 0.1])
    moved = np.eye(4)
    moved[0, 3] = 0.1  # face to face
    closest = core_distance(Core(np.eye(4), box.half), Core(moved, box.half))
    assert closest.distance == pytest.approx(0.0, abs=1e-12)
    inside = core_distance(Core(np.eye(4), box.half), Core(np.eye(4), np.zeros(3)))
    assert inside.distance == 0.0


def test_parallel_capsules_side_by_side():
    capsule = Shape.capsule("a", 0.01, 0.05)
    beside = np.eye(4)
    beside[1, 3] = 0.05
    closest = core_distance(Core(np.eye(4), capsule.half), Core(beside, capsule.half))
    assert closest.distance == pytest.approx(0.05, abs=1e-12)
    assert closest.on_a[1] == pytest.approx(0.0) and closest.on_b[1] == pytest.approx(0.05)


MARIONETTE = Path(__file__).resolve().parents[2] / "puppet" / "models" / "marionette.urdf"


@pytest.fixture(scope="module")
def marionette():
    return ik.load_urdf(MARIONETTE)


def test_the_marionettes_shapes_come_from_its_urdf_visuals(marionette):
    collision = marionette.self_collision()
    assert len(collision.shapes) == 29 and {s.kind for s in collision.shapes} == {"box", "capsule"}
    pairs = {frozenset(p) for p in collision.pairs}
    assert frozenset(("l_palm", "l_shin")) in pairs  # what a hand must not sink into
    assert frozenset(("l_shin", "l_thigh")) not in pairs  # joined by the knee
    assert frozenset(("l_foot", "l_shin")) not in pairs
    assert frozenset(("l_foot", "base")) not in pairs  # one body: a fixed joint
    # The chain runs from the left foot (fixed to the plate) to the right foot, which
    # stands on the plate at home: touching by design, so reported and left out.
    touching = {frozenset(p[:2]) for p in collision.overlapping_at_home}
    assert touching == {frozenset(("r_foot", "base"))}
    assert frozenset(("r_foot", "base")) not in pairs
    fewer = marionette.self_collision(exclude=[("l_palm", "l_shin")])
    assert frozenset(("l_palm", "l_shin")) not in {frozenset(p) for p in fewer.pairs}


def numeric_gradient(collision, q: np.ndarray, shapes: tuple[int, int], h: float = 1e-6):
    """The distance of two shapes differentiated by central differences (m per rad)."""
    model = collision.model
    numeric = np.empty(model.nv)
    for k in range(model.nv):
        step = np.zeros(model.nv)
        step[k] = h
        plus = collision.distance(model.kinematics(q + step), *shapes)
        minus = collision.distance(model.kinematics(q - step), *shapes)
        numeric[k] = (plus - minus) / (2 * h)
    return numeric


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**31))
def test_distance_gradients_match_finite_differences(marionette, seed):
    collision = marionette.self_collision()
    rng = np.random.default_rng(seed)
    q = rng.uniform(marionette.lower, marionette.upper)
    for contact in collision.near(marionette.kinematics(q), 0.05):
        if contact.distance <= 1e-4:
            continue  # the gradient is one-sided where the cores meet
        numeric = numeric_gradient(collision, q, contact.shapes)
        assert np.allclose(contact.row, numeric, atol=2e-5), (contact.link_a, contact.link_b)


@pytest.mark.parametrize(
    ("kind_a", "kind_b"), [(a, b) for i, a in enumerate(KINDS) for b in KINDS[i:]]
)
def test_every_primitive_pairs_gradient_matches_finite_differences(marionette, kind_a, kind_b):
    """Each of the six pairs of kinds, one on the left palm and one on the left
    shin (with an offset pose), at random configurations of the real URDF."""
    rng = np.random.default_rng(len(kind_a) * 7 + len(kind_b))
    origin = np.eye(4)
    origin[:3, :3] = Rotation.from_euler("xyz", [0.3, -0.2, 0.5]).as_matrix()
    origin[:3, 3] = [0.01, -0.005, 0.02]
    a, b = _shape(kind_a, rng), _shape(kind_b, rng)
    a = Shape("l_palm", a.kind, origin, a.half, a.radius)
    b = Shape("l_shin", b.kind, origin @ origin, b.half, b.radius)
    collision = marionette.self_collision(shapes=(a, b))
    assert collision.pairs == (("l_shin", "l_palm"),)
    checked = 0
    while checked < 4:
        q = rng.uniform(marionette.lower, marionette.upper)
        (contact,) = collision.near(marionette.kinematics(q), 1.0)
        if contact.distance <= 1e-4:
            continue  # the gradient is one-sided where the cores meet
        numeric = numeric_gradient(collision, q, contact.shapes)
        assert np.allclose(contact.row, numeric, atol=2e-5), (kind_a, kind_b)
        checked += 1


@pytest.mark.parametrize("compiled", [True, False])
def test_the_broad_phase_keeps_every_pair_nearer_than_asked(marionette, compiled, monkeypatch):
    from ik import collision as module

    if compiled:
        assert ik.kernel_ready(None)
    else:  # as before the warm-up has compiled ik.gjk
        monkeypatch.setattr(module, "_compiled_ready", lambda: False)
    collision = marionette.self_collision()
    rng = np.random.default_rng(5)
    for _ in range(20):
        kin = marionette.kinematics(rng.uniform(marionette.lower, marionette.upper))
        found = {c.shapes: c.distance for c in collision.near(kin, 0.03)}
        every = {
            (i, j): collision.distance(kin, i, j) for i, j in map(tuple, collision.shape_pairs)
        }
        nearer = {pair for pair, d in every.items() if d < 0.03 - 1e-9}
        assert nearer and nearer <= set(found)  # a pair 1e-9 m from the edge may go either way
        assert all(every[pair] < 0.03 + 1e-9 for pair in found)
        assert all(abs(found[pair] - every[pair]) < 1e-12 for pair in found)


def test_penetration_depth_of_overlapping_cores():
    from ik.collision import penetration

    box = Shape.box("a", [0.1, 0.06, 0.04])
    moved = np.eye(4)
    moved[:3, 3] = [0.08, 0.01, 0.0]  # 2 cm into the other along x, the shallowest way
    depth, axis = penetration(Core(moved, box.half), Core(np.eye(4), box.half))
    assert depth == pytest.approx(0.02) and np.allclose(np.abs(axis), [1, 0, 0])
    assert axis[0] > 0  # from b toward a
    inside = np.eye(4)
    inside[:3, 3] = [0.115, 0.01, 0.0]  # 1.5 cm from the moved box's +x face
    depth, axis = penetration(Core(inside, np.zeros(3)), Core(moved, box.half))
    assert depth == pytest.approx(0.015) and np.allclose(axis, [1, 0, 0])
    apart = np.eye(4)
    apart[0, 3] = 0.2
    assert penetration(Core(apart, box.half), Core(np.eye(4), box.half))[0] == 0.0


def test_a_solver_reports_the_pairs_that_held_its_step(marionette):
    solver = ik.PinDragSolver(marionette, self_collision=True, priority="pins_first")
    assert solver.collision is not None and solver.collision.pairs
    off = ik.PinDragSolver(marionette)
    assert off.collision is None and off.report.contacts == ()
    with pytest.raises(ik.SolverError, match="collision_margin"):
        ik.PinDragSolver(marionette, self_collision=True, collision_margin=-0.01)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(KINDS), st.sampled_from(KINDS), st.integers(0, 2**31), st.floats(0.0, 0.12))
def test_the_compiled_gjk_gives_the_python_ones_numbers(kind_a, kind_b, seed, spread):
    from ik import gjk
    from ik.collision import _compiled_measure, _measure

    rng = np.random.default_rng(seed)
    a, b = _shape(kind_a, rng), _shape(kind_b, rng)
    Ta, Tb = _pose(rng, spread) @ a.origin, _pose(rng, spread) @ b.origin
    ours, normal = _compiled_measure(Ta, a.half, Tb, b.half)
    reference, expected = _measure(Ta, a.half, Tb, b.half)
    assert ours.distance == pytest.approx(reference.distance, abs=1e-12)
    if abs(reference.distance) > 1e-9:  # touching cores have no one way apart
        assert np.allclose(normal, expected, atol=1e-9)
    if reference.distance > 0:
        assert np.allclose(ours.on_a, reference.on_a, atol=1e-12)
        assert np.allclose(ours.on_b, reference.on_b, atol=1e-12)
    assert gjk.posed_distance.signatures  # it ran compiled, not interpreted


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31))
def test_the_compiled_contacts_match_the_numpy_ones(marionette, seed):
    """The guard's compiled path (the step's frames, ik.gjk's narrow phase,
    ik.kernel's rows) against SelfCollision.near on numpy kinematics."""
    assert ik.kernel_ready(None)
    rng = np.random.default_rng(seed)
    q = rng.uniform(marionette.lower, marionette.upper)
    solver = ik.PinDragSolver(marionette, self_collision=True, collision_margin=0.03)
    solver.drag("l_hand", marionette.link_pose(q, "l_hand")[:3, 3] + 0.01)
    solver.step(q, 0.01)  # leaves the frames at q in the compiled step
    guard = solver._guard
    ours = {c.shapes: c for c in guard.near(q, solver._compiled)}
    reference = {c.shapes: c for c in guard.collision.near(marionette.kinematics(q), 0.03)}
    assert ours.keys() == reference.keys()
    for pair, c in ours.items():
        r = reference[pair]
        assert (c.link_a, c.link_b) == (r.link_a, r.link_b)
        assert c.distance == pytest.approx(r.distance, abs=1e-12)
        assert np.allclose(c.normal, r.normal, atol=1e-9)
        # The row at our own witnesses, by numpy's point Jacobians (where the closest
        # points are not unique, the two paths may pick different ones).
        links = [marionette.link_index(c.link_a), marionette.link_index(c.link_b)]
        _, J = marionette.kinematics(q).point_jacobians(links, [c.on_a, c.on_b])
        assert np.allclose(c.row, c.normal @ (J[0, :3] - J[1, :3]), atol=1e-12)
        # Witnesses: where parallel cores have many closest points, a 1e-16 m change of
        # pose picks another; any is right if it is the core gap apart along the normal.
        kin = marionette.kinematics(q)
        a, b = (guard.collision.shapes[k] for k in pair)
        core_gap = c.distance + a.radius + b.radius
        if core_gap > 1e-9:
            pa = kin.pose(c.link_a)[:3, :3] @ c.on_a + kin.pose(c.link_a)[:3, 3]
            pb = kin.pose(c.link_b)[:3, :3] @ c.on_b + kin.pose(c.link_b)[:3, 3]
            assert np.allclose(pa - pb, core_gap * c.normal, atol=1e-9)


def test_the_steps_broad_phase_keeps_every_near_pair_along_a_walk(marionette):
    """The compiled step's broad phase skips pairs that were far at its last full
    test (a Verlet list): along a random walk of small moves, with jumps, it must
    still keep every pair that SelfCollision.near finds."""
    assert ik.kernel_ready(None)
    rng = np.random.default_rng(11)
    solver = ik.PinDragSolver(marionette, self_collision=True, collision_margin=0.03)
    guard = solver._guard
    q = rng.uniform(marionette.lower, marionette.upper)
    seen = 0
    for k in range(300):
        q = q + rng.normal(0.0, 0.01, marionette.nq) if k % 100 else rng.uniform(-1, 1) * q
        q = np.clip(q, marionette.lower, marionette.upper)
        solver.drag("l_hand", marionette.link_pose(q, "l_hand")[:3, 3] + 0.01)
        solver.step(q, 0.01)
        ours = {c.shapes for c in guard.near(q, solver._compiled)}
        reference = {c.shapes for c in guard.collision.near(marionette.kinematics(q), 0.03)}
        assert ours == reference, k
        seen += len(reference)
    assert seen > 100
