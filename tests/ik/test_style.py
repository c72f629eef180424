"""Style-based IK (ik.style): learning, the style file, and solving with a style.

The style is learned in the tests from a known family of marionette poses (an arm
wave of phase t and amplitude a, the torso and head following), so that held-out
members of the family are poses the style should reproduce from their hands alone.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

import ik
from ik.style_learn import learn

MARIONETTE = Path(__file__).resolve().parents[2] / "puppet" / "models" / "marionette.urdf"
FEET, HANDS = ("l_foot", "r_foot"), ("l_hand", "r_hand")


@pytest.fixture(scope="module")
def model() -> ik.Model:
    return ik.load_urdf(MARIONETTE)


def wave(model: ik.Model, t: float, a: float) -> np.ndarray:
    """A member of the family: phase t (rad), amplitude a (0.6-1)."""
    q = np.zeros(model.nq)
    values = {
        "r_shoulder_pitch": -1.2 * a * (1 + np.sin(t)) / 2 - 0.3,
        "r_shoulder_roll": -0.4 * a * np.cos(t),
        "r_elbow": -0.8 * a * (1 + np.cos(t)) / 2,
        "l_shoulder_pitch": 0.4 * a * np.sin(t),
        "l_elbow": -0.5 - 0.3 * a * np.sin(t),
        "torso_yaw": 0.3 * a * np.sin(t),
        "head_pan": -0.3 * a * np.sin(t),
        "head_tilt": 0.2 * a * np.cos(t),
    }
    for joint, value in values.items():
        q[model.joint_index(joint)] = value
    return np.clip(q, model.lower, model.upper)


@pytest.fixture(scope="module")
def style(model) -> ik.StyleModel:
    rng = np.random.default_rng(1)
    phases, amplitudes = rng.uniform(0, 2 * np.pi, 120), rng.uniform(0.6, 1.0, 120)
    examples = [wave(model, t, a) for t, a in zip(phases, amplitudes, strict=True)]
    return learn(np.array(examples), model.joint_names, iterations=300)


def test_learning_on_tiny_data_gives_a_style_that_predicts_its_examples():
    rng = np.random.default_rng(0)
    t = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    poses = np.column_stack((np.sin(t), np.cos(t), 0.5 * np.sin(2 * t))) + rng.normal(
        0, 1e-3, (12, 3)
    )
    seen = []
    style = learn(poses, ("a", "b", "c"), iterations=100, progress=lambda *p: seen.append(p))
    assert style.joint_names == ("a", "b", "c") and style.latent_dim == 2
    assert seen and seen[-1][0] == seen[-1][1] == 100  # progress, to the end
    for pose, x in zip(poses, style.latent_train, strict=True):
        predicted, variance = style.predict(x)
        assert np.abs(predicted - pose).max() < 0.1 and variance > 0
    x = style.project(poses[3])
    assert np.abs(style.predict(x)[0] - poses[3]).max() < 0.1


def test_a_style_file_round_trips_and_a_bad_one_is_one_clear_error(style, tmp_path):
    path = tmp_path / "wave.style"
    style.save(path)
    again = ik.StyleModel.load(path)
    assert again.joint_names == style.joint_names
    x = style.latent_train[7]
    assert np.allclose(again.predict(x)[0], style.predict(x)[0], atol=1e-12)
    bad = tmp_path / "bad.style"
    for content, message in [
        (b"not a zip at all", "not a style file"),
        (b"", "not a style file"),
    ]:
        bad.write_bytes(content)
        with pytest.raises(ik.StyleError, match=message):
            ik.StyleModel.load(bad)
    with pytest.raises(ik.StyleError, match="no such style file"):
        ik.StyleModel.load(tmp_path / "missing.style")
    fields = dict(np.load(path))
    for change, message in [
        ({"version": np.array(99)}, "style version 99"),
        ({"format": np.array("other")}, "not a style file"),
        ({"kernel": np.array([1.0, np.nan, 0.1, 0.01])}, "'kernel' must be finite"),
        ({"scale": -fields["scale"]}, "scales"),
        ({"mean": fields["mean"][:3]}, "'mean' has shape"),
    ]:
        with open(bad, "wb") as f:
            np.savez(f, **{**fields, **change})
        with pytest.raises(ik.StyleError, match=message):
            ik.StyleModel.load(bad)


class _Payload:
    def __reduce__(self):  # what a hostile pickle would run on load
        return (Path.touch, (Path(MARKER),))


MARKER = "/tmp/puppet-style-hostile-marker"


def test_a_hostile_style_file_runs_no_code(style, tmp_path):
    Path(MARKER).unlink(missing_ok=True)
    path = tmp_path / "hostile.style"
    style.save(path)
    fields = dict(np.load(path))
    fields["joint_names"] = np.array([_Payload()], dtype=object)
    with open(path, "wb") as f:
        np.savez(f, **fields)
    assert b"puppet-style-hostile-marker" in path.read_bytes()  # the payload is in there
    with pytest.raises(ik.StyleError, match="not a style file"):
        ik.StyleModel.load(path)
    assert not Path(MARKER).exists()
    pickle.loads(pickle.dumps(_Payload()))  # the payload is a real one: unpickled, it runs
    assert Path(MARKER).exists()
    Path(MARKER).unlink()


def held_out(model, style, priority: str, weight: float, target: np.ndarray):
    """Solve from neutral with the feet pinned and the hands pinned where `target` has
    them; (joint RMS to target rad, worst pin error m, the final q)."""
    solver = ik.PinDragSolver(model, priority=priority, style=style, style_weight=weight,
                              idle_posture=True)  # fmt: skip
    for foot in FEET:
        solver.pin(foot)
    for hand in HANDS:
        solver.pin(hand, model.link_pose(target, hand)[:3, 3], axes="position")
    q = model.neutral()
    for _ in range(300):
        q = solver.step(q, 0.01)
    pins = max(np.linalg.norm(model.link_pose(q, h)[:3, 3] - model.link_pose(target, h)[:3, 3])
               for h in HANDS)  # fmt: skip
    return float(np.sqrt(np.mean((q - target) ** 2))), pins, q


def test_held_out_poses_come_back_from_their_hands_alone_with_the_style(model, style):
    """Six held-out members of the family, hands pinned where they have them, feet
    pinned: with the style the whole pose comes back much nearer than without."""
    rng = np.random.default_rng(7)
    ratios, plain_rms, style_rms = [], [], []
    for t, a in zip(rng.uniform(0, 2 * np.pi, 6), rng.uniform(0.6, 1.0, 6), strict=True):
        target = wave(model, t, a)
        plain = held_out(model, None, "pins_first", 1e-2, target)
        styled = held_out(model, style, "pins_first", 1e-2, target)
        assert styled[1] <= 2e-3  # the hands where they were pinned
        q = styled[2]
        assert np.all(q >= model.lower - 1e-9) and np.all(q <= model.upper + 1e-9)
        plain_rms.append(plain[0])
        style_rms.append(styled[0])
        ratios.append(styled[0] / plain[0])
    print(f"joint RMS, plain {np.mean(plain_rms):.3f} rad, styled {np.mean(style_rms):.3f} rad; "
          f"ratios {np.round(ratios, 2)}")  # fmt: skip
    assert np.mean(style_rms) <= 0.5 * np.mean(plain_rms)  # the bar; the goal is a quarter
    assert np.median(ratios) <= 0.5


@pytest.mark.parametrize("priority", ["drag_first", "pins_first"])
def test_the_compiled_and_numpy_style_steps_agree(model, style, priority):
    assert ik.kernel_ready(timeout=None)
    solvers = [ik.PinDragSolver(model, priority=priority, style=style, compiled=c)
               for c in (True, False)]  # fmt: skip
    q = model.neutral()
    hand = model.link_pose(q, "r_hand")[:3, 3]
    for s in solvers:
        s.pin("l_foot")
    for k in range(60):
        steps = []
        for s in solvers:
            s.drag("r_hand", hand + np.array([0.05, 0.0, 0.05]) * min(k, 40) / 40)
            steps.append(s.step(q, 0.01))
        assert np.abs(steps[0] - steps[1]).max() <= 1e-9
        q = steps[1]
    assert solvers[0].style_point is not None
    assert np.allclose(solvers[0].style_point[0], solvers[1].style_point[0])


def test_a_style_with_a_joint_the_model_lacks_is_refused(model):
    style = ik.StyleModel(("tail",), np.zeros((1, 2)), np.zeros((1, 1)), np.zeros(1), np.ones(1),
                          np.array([1.0, 1.0, 0.0, 0.01]), np.zeros((1, 2)))  # fmt: skip
    with pytest.raises(ik.StyleError, match="the style's joint 'tail' is not in model"):
        ik.PinDragSolver(model, style=style)
    solver = ik.PinDragSolver(model)
    with pytest.raises(ik.SolverError, match="style must be an ik.StyleModel"):
        solver.style = "wave.style"


def test_the_compiled_tracking_is_the_numpy_tracking(style):
    """ik.style_kernel.track against StyleModel.track then predict, from many starts."""
    from ik import style_kernel
    from ik.style import _SETTINGS

    assert ik.kernel_ready(timeout=None)
    model, train = style.packed()
    rng = np.random.default_rng(3)
    d, D = style.latent_dim, len(style.joint_names)
    out = np.empty(d + D + 2)
    for _ in range(20):
        x = style.latent_train[rng.integers(len(style.latent_train))] + rng.normal(0, 0.3, d)
        y = style.predict(x)[0] + rng.normal(0, 0.05, D)
        style_kernel.track(x, y, model, train, _SETTINGS, out)
        tracked = style.track(x, y)
        pose, s2 = style.predict(tracked)
        assert np.allclose(out[:d], tracked, atol=1e-9)
        assert np.allclose(out[d : d + D], pose, atol=1e-9) and abs(out[-2] - s2) < 1e-9
        assert abs(out[-1] + style.objective(tracked, y)[0]) < 1e-6


@pytest.mark.parametrize("priority", ["drag_first", "pins_first"])
def test_a_style_moves_no_pinned_link_and_breaks_no_limit(model, style, priority):
    """A hand dragged 10 cm with the feet and the other hand pinned: the pins hold as
    without a style, and every joint stays in range."""
    q = model.neutral()
    worst = {}
    for styled in (False, True):
        solver = ik.PinDragSolver(model, priority=priority, style=style if styled else None)
        pins = {link: model.link_pose(q, link)[:3, 3] for link in (*FEET, "l_hand")}
        for link in pins:
            solver.pin(link, axes="position")
        x, hand = q.copy(), model.link_pose(q, "r_hand")[:3, 3]
        errors = []
        for k in range(150):
            solver.drag("r_hand", hand + np.array([0.05, -0.05, 0.07]) * min(k, 100) / 100)
            x = solver.step(x, 0.01)
            assert np.all(x >= model.lower - 1e-12) and np.all(x <= model.upper + 1e-12)
            errors.append(
                max(np.linalg.norm(model.link_pose(x, p)[:3, 3] - t) for p, t in pins.items())
            )
        worst[styled] = max(errors)
    assert worst[True] <= max(1e-3, 2 * worst[False])  # the pins hold as they do without
