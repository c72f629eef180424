"""The compiled step (ik.kernel) gives ik.solver's numpy commands to 1e-9 rad.

Both solvers get the same q at every step (the numpy one's command), so a
difference never compounds: each step is compared on its own, over random
drags, pins, points, joint targets, locked joints, priorities, idle posture and
starts at the range's ends (which make the clamp lock joints and re-solve).

Where a step is ill-conditioned (redundant pins resting on joint limits: weights
of 10 beside a damping floor of 1e-6), the numpy step itself moves by more than
1e-9 rad when its input moves by 1e-15 rad; there the bound is ten times that
sensitivity, measured on copies of the numpy solver over four directions of
the 1e-15 rad move (one direction alone once missed it: 7e-11 rad, where two
others moved the step by 4.5e-9 rad).
"""

import copy
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ik
from ik import kernel, so3

from .conftest import URDF

MARIONETTE = Path(__file__).parents[2] / "puppet" / "models" / "marionette.urdf"
MODELS = {
    "arm7": ik.load_urdf(URDF / "arm7.urdf"),
    "humanoid": ik.load_urdf(URDF / "humanoid.urdf"),  # mimic joints
    "marionette": ik.load_urdf(MARIONETTE),
    "humanoid, floating": ik.load_urdf(URDF / "humanoid.urdf", floating_base=True),
    "marionette, floating": ik.load_urdf(MARIONETTE, floating_base=True),
}
TOLERANCE = 1e-9  # rad


@pytest.fixture(scope="module", autouse=True)
def compiled_kernel():
    assert ik.kernel_ready(timeout=None)  # compiled (minutes on a fresh machine) or loaded


vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3)


@st.composite
def scenarios(draw):
    model = MODELS[draw(st.sampled_from(sorted(MODELS)))]
    unit = np.array(draw(st.lists(st.floats(0, 1), min_size=model.nq, max_size=model.nq)))
    ends = draw(st.lists(st.booleans(), min_size=model.nq, max_size=model.nq))
    unit = np.where(ends, np.round(unit), unit)  # some joints start at a bound
    lo = np.where(np.isfinite(model.lower), model.lower, -np.pi)
    hi = np.where(np.isfinite(model.upper), model.upper, np.pi)
    q = lo + (hi - lo) * unit
    links = st.sampled_from(model.link_names)
    axes = st.sampled_from(
        ["position", "orientation", "pose", "z", "xy", "xyz rz", "rx", "y rz", "x ry", "ry rz"]
    )
    pins = draw(st.lists(st.tuples(links, axes), max_size=4, unique_by=lambda p: p[0]))
    joints = st.sampled_from([j for j in model.joint_names if j not in ik.BASE_COORDS])
    return dict(
        model=model,
        q=q,
        pins=pins,
        point=draw(st.none() | vectors),
        drag=draw(st.none() | links),
        oriented=draw(st.booleans()),
        offsets=draw(st.lists(vectors, min_size=1, max_size=4)),
        jogs=draw(st.lists(st.tuples(joints, st.floats(-3, 3)), max_size=2)),
        locked=draw(st.lists(joints, max_size=2)),
        dt=draw(st.floats(0.002, 0.05)),
        priority=draw(st.sampled_from(["drag_first", "pins_first"])),
        idle_posture=draw(st.booleans()),
        coupling=draw(st.none() | st.tuples(joints, joints, st.floats(-1.5, 1.5))),
        com=draw(st.none() | st.sampled_from(["xy", "z", "position"])),
    )


def sensitivity(solver, q, q_ref, step) -> float:
    """How far the numpy step moves (rad) when its q moves by 1e-15 rad: the most over
    four directions (all up, all down, alternating both ways; one alone can miss
    it), each on a fresh copy of `solver` as it was before the step."""
    signs = np.where(np.arange(len(q)) % 2, 1.0, -1.0)
    worst = 0.0
    for delta in (1e-15, -1e-15, 1e-15 * signs, -1e-15 * signs):
        probe = copy.deepcopy(solver, {id(solver.model): solver.model})
        worst = max(worst, float(np.max(np.abs(step(probe, q + delta) - q_ref))))
    return worst


def pair(case):
    solvers = []
    for compiled in (True, False):
        s = ik.PinDragSolver(
            case["model"],
            priority=case["priority"],
            idle_posture=case["idle_posture"],
            compiled=compiled,
        )
        for link, axes in case["pins"]:
            s.pin(link, axes=axes)
        for joint, angle in case["jogs"]:
            s.move_joint(joint, angle)
        for joint in case["locked"]:
            s.lock_joint(joint)
        if case.get("coupling") and case["coupling"][0] != case["coupling"][1]:
            s.couple(*case["coupling"])  # a row task at TOP
        if case.get("com"):
            s.pin("com", axes=case["com"])  # a row task beside the pins
        solvers.append(s)
    return solvers


def drag_all(solvers, case, start, offset):
    if case["drag"] is None:
        return
    rotation = None
    if case["oriented"]:
        rotation = so3.exp(np.array(offset))
    point = None if case["point"] is None else 0.1 * np.array(case["point"])
    for s in solvers:
        s.drag(case["drag"], start + 0.5 * np.array(offset), rotation, point)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenarios())
def test_compiled_and_numpy_steps_agree(case):
    model, q = case["model"], case["q"]
    compiled, reference = pair(case)
    assert compiled._compiled.ready and reference._compiled is None
    start = model.link_pose(q, case["drag"] or model.link_names[0])[:3, 3]
    for offset in case["offsets"]:
        drag_all((compiled, reference), case, start, offset)
        for _ in range(4):
            before = copy.deepcopy(reference, {id(model): model})
            q_ref = reference.step(q, case["dt"])
            q_fast = compiled.step(q, case["dt"])
            noise = sensitivity(before, q, q_ref, lambda s, x: s.step(x, case["dt"]))
            assert np.max(np.abs(q_fast - q_ref)) <= max(TOLERANCE, 10 * noise)
            a, b = compiled.report, reference.report
            assert a.active_limits == b.active_limits and a.moved == b.moved
            assert set(a.clamped) == set(b.clamped)
            assert a.pin_errors.keys() == b.pin_errors.keys()
            for link, err in a.pin_errors.items():
                assert np.allclose(err, b.pin_errors[link], atol=1e-9)
            assert np.isclose(a.drag_error, b.drag_error, atol=1e-9, equal_nan=True)
            assert np.allclose(a.damping, b.damping, rtol=1e-6, atol=1e-12)
            q = q_ref


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    hand=st.sampled_from(["l_hand", "r_hand"]),
    priority=st.sampled_from(["drag_first", "pins_first"]),
    offset=st.lists(st.floats(-0.01, 0.01), min_size=3, max_size=3),
    dt=st.floats(0.005, 0.02),
)
def test_compiled_and_numpy_steps_agree_with_contact_rows(hand, priority, offset, dt):
    """A hand driven into its shin, both feet pinned; at every step both solvers
    also solve it again with the same contact rows first at level 1 (those of
    every pair the guard watches there), as a held pair's re-solve does: the
    same commands both ways. The rows are given, not found by each: where two
    faces are parallel their closest points are not unique, and a 1e-16 m change
    of pose picks another point of the patch. (A contact row and the pins can
    be dependent at level 1: there, as in the test above, the bound is ten times
    the numpy step's own sensitivity.)"""
    model = MODELS["marionette"]
    q = np.zeros(model.nq)
    shin = next(s for s in model.shapes if s.link == hand.replace("hand", "shin"))
    goal = (model.kinematics(q).pose(shin.link) @ shin.origin)[:3, 3] + offset
    solvers = [
        ik.PinDragSolver(model, priority=priority, self_collision=True, compiled=compiled)
        for compiled in (True, False)
    ]
    for s in solvers:
        s.pin("l_foot")
        s.pin("r_foot")
    start, rows_seen = model.link_pose(q, hand)[:3, 3], 0
    for k in range(80):
        for s in solvers:
            s.drag(hand, start + min(1.0, (k + 1) / 40) * (goal - start))
        # The state a step starts from: its steps' contacts may differ (see above), and
        # with them the drag's trust after it.
        previous, trust = solvers[1]._state.drag.previous, solvers[1]._state.drag.trust
        solvers[0]._state.drag.trust = trust
        q_next = [s.step(q, dt) for s in solvers][1]
        contacts = solvers[1]._guard.near(q)
        if contacts:
            rows = solvers[1]._guard.rows(contacts, dt)
            before = copy.deepcopy(solvers[1], {id(model): model})
            before._state.drag.trust = trust
            results = []
            for s, compiled in zip(solvers, (True, False), strict=True):
                s._state.drag.previous, s._state.drag.trust = previous, trust
                results.append(s._held_step(q, dt, s._outside_rows(q, dt, rows), compiled))

            def held(s, x, previous=previous, rows=rows, trust=trust):
                s._state.drag.previous, s._state.drag.trust = previous, trust
                return s._held_step(x, dt, s._outside_rows(x, dt, rows), False)

            noise = sensitivity(before, q, results[1], held)
            assert np.max(np.abs(results[0] - results[1])) <= max(TOLERANCE, 10 * noise)
            rows_seen += 1
        q = q_next
    assert rows_seen > 5  # the hand came within the margin of its shin


def test_a_pin_on_the_fixed_root_beside_dependent_orientation_pins():
    """The case CI's hypothesis run found: the root pinned (rows of zeros), torso and
    pelvis orientations pinned (dependent), every joint at a bound, idle posture,
    pins_first. One direction of the 1e-15 rad probe said 7e-11 rad here."""
    model = MODELS["marionette"]
    case = dict(
        model=model, q=model.lower.copy(), point=None, drag=None, oriented=False, jogs=[],
        pins=[("base", "position"), ("torso", "orientation"), ("r_palm", "position"),
              ("pelvis", "orientation")],
        locked=[], dt=0.03125, priority="pins_first", idle_posture=True,
    )  # fmt: skip
    case["q"][2] = 1.2  # as found: every joint at its lower end but this one, at its upper
    compiled, reference = pair(case)
    q = case["q"]
    for _ in range(4):
        before = copy.deepcopy(reference, {id(model): model})
        q_ref, q_fast = reference.step(q, case["dt"]), compiled.step(q, case["dt"])
        noise = sensitivity(before, q, q_ref, lambda s, x: s.step(x, case["dt"]))
        assert np.max(np.abs(q_fast - q_ref)) <= max(TOLERANCE, 10 * noise)
        q = q_ref


WIDE = {  # model: (dragged link, pose pins)
    "octopus80": ("a0_l19", ("a1_l19", "a2_l19", "a3_l19")),  # three groups of 20 joints
    "eel80": ("l79", ("l59",)),  # one group of 60 (pins_first) or 80 (drag_first)
}


@pytest.mark.parametrize("name", sorted(WIDE))
@pytest.mark.parametrize("priority", ["drag_first", "pins_first"])
def test_compiled_and_numpy_agree_on_a_tree_wider_than_the_explicit_form(name, priority):
    """80 coordinates, wider than EXPLICIT_WIDTH (the hypothesis test's models are all
    narrower): level 2 forms W D W group by group on the octopus (its pins move
    small groups of joints), and takes the low-rank form on the eel (one long group)."""
    model = ik.load_urdf(URDF / f"{name}.urdf")
    assert model.nq > kernel.EXPLICIT_WIDTH
    dragged, pins = WIDE[name]
    solvers = [ik.PinDragSolver(model, priority=priority, compiled=c) for c in (True, False)]
    q = np.clip(0.3 * np.sin(np.arange(model.nq)), model.lower, model.upper)
    tip = model.link_pose(q, dragged)[:3, 3]
    for s in solvers:
        for link in pins:
            s.pin(link)
    for k in range(12):
        target = tip + 0.05 * np.array([np.cos(k / 3), np.sin(k / 3), -0.5])
        steps = []
        for s in solvers:
            s.drag(dragged, target)
            steps.append(s.step(q, 0.01))
        assert np.abs(steps[0] - steps[1]).max() <= TOLERANCE
        assert np.abs(steps[0] - q).max() > 1e-4  # it moves
        q = steps[1]


def test_a_floating_base_takes_the_compiled_step():
    model = ik.load_urdf(URDF / "humanoid.urdf", floating_base=True)
    solver = ik.PinDragSolver(model)
    solver.pin("l_foot")
    solver.drag("head", model.link_pose(model.neutral(), "head")[:3, 3] + [0.05, 0, 0])
    solver.step(model.neutral(), 0.01)
    assert solver._compiled.warm and solver.report.moved


def test_a_point_change_on_the_same_drag_moves_the_point(arm):
    """Changing only the dragged point rebuilds the rows (it used to keep the old one)."""
    for compiled in (True, False):
        s = ik.PinDragSolver(arm, compiled=compiled)
        q = np.clip(arm.neutral() + 0.3, arm.lower, arm.upper)
        tip = arm.link_pose(q, "tool")
        s.drag("tool", tip[:3, 3], point=[0.0, 0.0, 0.0])
        s.step(q, 0.01)
        s.drag("tool", tip[:3, 3], point=[0.0, 0.0, 0.2])
        s.step(q, 0.01)
        assert s.report.drag_error == pytest.approx(0.2, rel=1e-6)


def test_the_kernels_entry_point_takes_any_q_and_task_change(arm):
    """Steps go through the kernel's cached entry point once the argument types are
    known. A read-only q, a strided q and a new task set must give what a fresh
    solver gives, and no q makes numba compile the step for another type (a
    minute inside a tick): the odd ones are copied."""
    q0 = np.clip(arm.neutral() + 0.3, arm.lower, arm.upper)
    tip = arm.link_pose(q0, "tool")[:3, 3]

    def run(make_q):
        s = ik.PinDragSolver(arm)
        q = q0.copy()
        for k in range(6):
            if k == 3:
                s.pin("link2")  # a new task set: new task arrays
            s.drag("tool", tip + [0.0, 0.01 * k, 0.0])
            q = s.step(make_q(q), 0.01)
        return q

    plain = run(lambda q: q.copy())
    signatures = len(kernel.step.overloads)
    frozen = run(lambda q: _read_only(q))
    strided = run(lambda q: np.repeat(q, 2)[::2])
    listed = run(lambda q: q.tolist())
    assert len(kernel.step.overloads) == signatures
    assert np.allclose(listed, plain, atol=1e-12)
    assert np.allclose(frozen, plain, atol=1e-12)
    assert np.allclose(strided, plain, atol=1e-12)
    assert not np.allclose(plain, q0)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_q_that_is_not_finite_is_refused_by_the_compiled_step_as_by_numpy(arm, bad):
    """The compiled step checks q's finiteness in the kernel, not in Python: the error
    still names the joint, the drag's feed-forward memory is not moved on, and a
    list q (which takes Model.check_q) is refused the same way."""
    q0 = np.clip(arm.neutral() + 0.3, arm.lower, arm.upper)
    tip = arm.link_pose(q0, "tool")[:3, 3]
    messages = []
    for compiled in (True, False):
        s = ik.PinDragSolver(arm, compiled=compiled)
        s.drag("tool", tip)
        q = s.step(q0, 0.01)
        s.drag("tool", tip + [0.0, 0.01, 0.0])
        previous = s._state.drag.previous
        for make in (np.array, list):
            broken = q.copy()
            broken[2] = bad
            with pytest.raises(ValueError, match=f"not finite at {arm.joint_names[2]}") as e:
                s.step(make(broken), 0.01)
            messages.append(str(e.value))
        assert s._state.drag.previous is previous
        assert np.all(np.isfinite(s.step(q, 0.01)))
    assert len(set(messages)) == 1


def _read_only(q: np.ndarray) -> np.ndarray:
    q = q.copy()
    q.flags.writeable = False
    return q


@pytest.mark.parametrize("case", ["separate", "rank-deficient", "tie", "zero"])
def test_smallest_eigenvalue_matches_lapack(case):
    rng = np.random.default_rng(7)
    values = {
        "separate": [1e-3, 0.5, 1.0, 2.0, 3.0],
        "rank-deficient": [0.0, 0.0, 0.4, 1.0, 2.0],
        "tie": [5e-3, 5e-3 + 1e-15, 5.1e-3, 1.0, 2.0],
        "zero": [0.0] * 5,
    }[case]
    U, _ = np.linalg.qr(rng.standard_normal((5, 5)))
    G = (U * values) @ U.T
    G = 0.5 * (G + G.T)
    expected = max(np.linalg.eigvalsh(G)[0], 0.0)
    assert kernel._smallest_eigenvalue(G) == pytest.approx(expected, abs=1e-14)


@pytest.mark.parametrize("n", range(1, kernel.JACOBI_ORDER + 2))
@pytest.mark.parametrize("case", ["random", "rank-deficient", "tie", "zero", "diagonal", "tiny"])
def test_small_eigendecompositions_match_lapack(n, case):
    """_eigh takes blocks up to JACOBI_ORDER apart by Jacobi rotations (one more: by
    LAPACK): the eigenvalues LAPACK gives, to rounding of |G|, orthonormal vectors
    that rebuild G, and a near-singular block's 1e-10 eigenvalue to the rounding of
    G's entries (1e-16 of 1e-10; the damping is a function of it)."""
    rng = np.random.default_rng(n)
    values = {
        "random": rng.uniform(-1.0, 2.0, n),
        "rank-deficient": np.r_[np.zeros(n // 2), rng.uniform(0.1, 2.0, n - n // 2)],
        "tie": np.r_[np.full(n - n // 2, 0.5), rng.uniform(0.1, 2.0, n // 2)],
        "zero": np.zeros(n),
        "diagonal": rng.uniform(0.0, 2.0, n),
        "tiny": np.r_[1e-10, rng.uniform(0.5, 2.0, n - 1)],
    }[case]
    U, _ = np.linalg.qr(rng.standard_normal((n, n)))
    G = np.diag(values) if case == "diagonal" else (U * values) @ U.T
    G = 0.5 * (G + G.T)
    lam, V = kernel._eigh(G)
    scale = max(np.abs(G).max(), 1e-300)
    assert np.allclose(lam, np.linalg.eigvalsh(G), rtol=0, atol=1e-14 * scale)
    assert np.all(np.diff(lam) >= 0)
    assert np.allclose(V.T @ V, np.eye(n), atol=1e-13)
    assert np.allclose((V * lam) @ V.T, G, rtol=0, atol=1e-14 * scale)
    if case == "tiny":
        assert lam[0] == pytest.approx(1e-10, rel=1e-6)


@given(
    st.lists(
        st.sampled_from([0.0, -0.0, 1.0, -1.0, np.nan, np.inf]) | st.floats(-10, 10), max_size=15
    )
)
def test_eigenvalue_order_is_argsorts(values):
    """The Jacobi solver's own sort: ascending, ties in their order, NaN last, as
    np.argsort's stable sort (and numba's, below 16 items) gives it."""
    lam = np.array(values, dtype=float)
    assert kernel._ascending(lam).tolist() == np.argsort(lam, kind="stable").tolist()


@pytest.mark.parametrize("sizes", [(6, 6, 6), (3, 1, 5), (7,), (2, 4)])
def test_level_one_by_blocks_matches_the_whole_gram(sizes):
    """Pins that share no joint, their rows interleaved, one of them near-singular:
    level 1 taken block by block gives Damping.inverses of the whole Gram matrix."""
    from ik.linalg import Damping

    rng = np.random.default_rng(11)
    n = 3 * sum(sizes)
    J = np.zeros((sum(sizes), n))
    row = col = 0
    for b, m in enumerate(sizes):
        block = rng.standard_normal((m, 2 * m))
        if b == 0:
            block[0] = block[-1] + 1e-3 * rng.standard_normal(2 * m)  # sigma << w0
        J[row : row + m, col : col + 2 * m] = block
        row, col = row + m, col + 3 * m
    J = J[rng.permutation(len(J))]
    v = rng.standard_normal(len(J))
    damping = Damping(k0=0.05, w0=0.1, floor=1e-6)
    damp = np.array([0.05, 0.1, 1e-6, 0.05, 0.1, 1e-6])
    task, null, k, sigma = damping.inverses(J @ J.T)
    x1, got_null, _, k1, s1, ok = kernel._level_one(J, v, damp)
    assert ok
    assert np.allclose(x1, J.T @ (task @ v), atol=1e-9)
    assert np.allclose(got_null, null, atol=1e-9 * np.abs(null).max())
    assert k1 == pytest.approx(k, rel=1e-9) and s1 == pytest.approx(sigma, rel=1e-6)


@pytest.mark.parametrize("case", ["identical", "one weak", "all weak", "all fine", "one"])
def test_level_two_damping_by_blocks_matches_the_whole_gram(case):
    """Level 2's damping from its Gram matrix's blocks (rows of pins that share no
    joint, interleaved) is Damping's of the whole: identical blocks (the feet of
    identical humanoids, whose eigenvalues tie), near-singular ones among
    well-conditioned ones, and a single block."""
    from ik.linalg import Damping

    rng = np.random.default_rng(17)
    base = rng.standard_normal((6, 8))
    base[0] = base[-1] + 2e-3 * rng.standard_normal(8)  # sigma << w0
    blocks = {
        "identical": [base, base, base],
        "one weak": [base, 3 * rng.standard_normal((6, 8)), 3 * rng.standard_normal((4, 8))],
        "all weak": [base, 0.5 * base, base + 1e-3],
        "all fine": [3 * rng.standard_normal((6, 8)), 3 * rng.standard_normal((5, 8))],
        "one": [base],
    }[case]
    S = np.zeros((sum(len(b) for b in blocks), 10 * len(blocks)))
    for i, b in enumerate(blocks):
        S[sum(len(c) for c in blocks[:i]) :][: len(b), 10 * i : 10 * i + 8] = b
    S = S[rng.permutation(len(S))]
    k, sigma = Damping(k0=0.05, w0=0.1, floor=1e-6)(S @ S.T)
    got_k, got_sigma = kernel._level_two_damping(S, 0.05, 0.1, 1e-6)
    assert (case == "all fine") == (got_sigma == 0.1 == sigma)
    assert got_k == pytest.approx(k, rel=1e-9) and got_sigma == pytest.approx(sigma, rel=1e-6)


@pytest.mark.parametrize("shape", ["blocks", "band", "arrow", "fill", "dense", "indefinite"])
def test_cholesky_on_the_envelope_matches_lapack(shape):
    """The loop Cholesky skips each row left of its first nonzero column: matrices
    whose rows start late (permuted blocks, a band, an arrow's last dense row),
    zeros inside rows that the factor fills in, a dense one, and one that is not
    positive definite."""
    rng = np.random.default_rng(23)
    n = 14
    M = rng.standard_normal((n, n))
    if shape == "blocks":
        cols = rng.permutation(n)
        M[np.ix_(cols[:5], cols[5:])] = M[np.ix_(cols[5:], cols[:5])] = 0.0
    elif shape == "band":
        M[np.abs(np.subtract.outer(range(n), range(n))) > 2] = 0.0
    elif shape == "arrow":
        M[: n - 1, : n - 1] = np.diag(np.diag(M)[: n - 1])
    G = M @ M.T if shape != "arrow" else M + M.T + 2 * n * np.eye(n)
    if shape == "fill":  # L[i, j] is not 0 where these are: rows i start at column 0
        G += n * np.eye(n)
        for i, j in ((5, 3), (9, 1), (13, 12)):
            G[i, j] = G[j, i] = 0.0
    if shape == "indefinite":
        G -= (np.linalg.eigvalsh(G)[2] + 1e-3) * np.eye(n)
    assert (np.count_nonzero(G) < n * n) == (shape in ("blocks", "band", "arrow", "fill"))
    L, ok = kernel._cholesky(G, 0.5)
    assert ok == (shape != "indefinite")
    if ok:
        expected = np.linalg.cholesky(G + 0.5 * np.eye(n))
        assert np.allclose(L, expected, rtol=1e-12, atol=1e-12)
        if shape == "fill":
            assert abs(expected[5, 3]) > 1e-3 and abs(expected[9, 1]) > 1e-3


def test_a_b_by_rows_of_b_skips_only_exact_zeros():
    rng = np.random.default_rng(29)
    A = rng.standard_normal((5, 7)) * (rng.random((5, 7)) < 0.4)
    B, C = rng.standard_normal((7, 4)), rng.standard_normal((5, 4))
    A[:, 0], B[0] = 0.0, 1e300
    A[0, 0] = 1e-300  # tiny, not zero: its row of B counts (1 in C's row 0)
    expected = C - A @ B
    assert np.allclose(kernel._add_ab(C.copy(), A, B, -1.0), expected, rtol=0, atol=1e-14)


@pytest.mark.parametrize(
    ("n", "r1", "r2"),
    [(12, 3, 4), (80, 30, 3), (80, 3, 30)],  # the explicit W, then the low-rank form
)
def test_woodbury_and_dense_solves_match_the_normal_matrix(n, r1, r2):
    assert (n <= kernel.EXPLICIT_WIDTH) == (n == 12)
    rng = np.random.default_rng(3)
    floor, k2 = 1e-6, 0.02
    F, S = rng.standard_normal((r1, n)), rng.standard_normal((r2, n))
    d = np.where(rng.random(n) < 0.3, 10.0, 1e-4)
    b = rng.standard_normal(n)
    gram = F @ F.T + floor * np.eye(r1)
    W = np.eye(n) - F.T @ np.linalg.solve(gram, F)
    A = S.T @ S + W @ np.diag(d) @ W + k2 * np.eye(n)
    expected = np.linalg.solve(A, b)
    null = np.linalg.inv(gram)
    assert np.allclose(kernel._woodbury(F, gram, S, d, k2, b), expected, atol=1e-10)
    assert np.allclose(kernel._dense_solve(F, null @ F, S, d, k2, b), expected, atol=1e-12)


def _pin_rows(rng, layout, n):
    """Rows (r, n) with each row set nonzero only on its columns: layout lists
    (rows, columns) per set; a set with no columns is a zero row."""
    F = np.zeros((sum(r for r, _ in layout), n))
    row = 0
    for r, cols in layout:
        for _ in range(r):
            F[row, list(cols)] = rng.standard_normal(len(cols))
            row += 1
    return F[rng.permutation(len(F))]


def test_column_groups_join_columns_through_shared_rows():
    rng = np.random.default_rng(5)
    # {0, 1} and {1, 2} share column 1; {4} alone; a zero row; 3 and 5 untouched.
    F = _pin_rows(rng, [(2, (0, 1)), (1, (1, 2)), (1, (4,)), (1, ())], 6)
    group, groups = kernel._column_groups(F)
    assert groups == 2
    assert group.tolist() == [0, 0, 0, -1, 1, -1]


@pytest.mark.parametrize(
    "layout",
    [
        [(6, range(0, 6)), (6, range(6, 12)), (6, (12, 13, 14, 20, 21, 22, 23))],  # three pins
        [(3, (0, 1, 2)), (2, (2, 3)), (1, ()), (3, (9, 10, 11))],  # a shared column, a zero row
        [(4, range(0, 16))],  # one pin over every column
    ],
)
def test_grouped_w_d_w_matches_the_dense_products(layout):
    """A += W D W with W = I - F^T NF, group by group, is the n x n products of
    ik.linalg: level 1's null block diagonal (as _level_one makes it), D with
    weights of 10 beside 1e-4, and columns no row touches."""
    rng = np.random.default_rng(9)
    n = 24 if len(layout) > 1 else 16
    F = _pin_rows(rng, layout, n)
    gram = F @ F.T
    null = np.zeros_like(gram)
    blocks = kernel._blocks(gram)
    for b in set(blocks.tolist()):
        rows = np.ix_(blocks == b, blocks == b)
        null[rows] = np.linalg.inv(gram[rows] + 1e-6 * np.eye(int(np.sum(blocks == b))))
    NF = null @ F
    d = np.where(rng.random(n) < 0.3, 10.0, 1e-4)
    A0 = rng.standard_normal((n, n))
    W = np.eye(n) - F.T @ NF
    expected = A0 + (W * d) @ W
    A = A0.copy()
    assert kernel._add_wdw(A, F, NF, d, True)
    assert np.allclose(A, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    # Unless forced, only where the groups' cubes cost no more than the low-rank form:
    cubes = sum(int(np.sum(kernel._column_groups(F)[0] == g)) ** 3 for g in range(n))
    cheaper = cubes <= 2 * len(F) * n * n
    A = A0.copy()
    assert kernel._add_wdw(A, F, NF, d, False) == cheaper
    assert np.array_equal(A, A0) != cheaper
    assert cheaper == (len(layout) > 1)  # one pin over all 16 columns: 16^3 > 2 4 16^2
