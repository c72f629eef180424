"""`puppet plan` and planned keyframe moves on marionette-shelf: the recordings they
write, what the simulated servos receive when they are played, and the refusals."""

from __future__ import annotations

import numpy as np
import pytest

import ik
import puppet
from puppet.app.cli import main
from puppet.control.joints import JointLayout
from puppet.performance.keyframes import KeyframeStore, build
from puppet.performance.playback import trajectory_of
from puppet.performance.recording import read_recording

from .conftest import virtual_controller
from .test_cli import cli
from .test_playback import play_and_watch

OVER = ("0.07", "-0.12", "0.2")


@pytest.fixture(scope="module")
def shelf():
    assert ik.kernel_ready(timeout=None)
    return puppet.load("marionette-shelf")


def model_rows(description, recording) -> np.ndarray:
    layout = JointLayout.of(description)
    angles = recording.angles[:, [recording.joints.index(j) for j in layout.joints]]
    return np.array([layout.to_model(row) for row in angles])


def assert_clear(description, rows: np.ndarray, feet_at: np.ndarray) -> None:
    """No pair 1 mm deep (the URDF's shapes and the shelf), the feet within 1 mm."""
    fresh = description.self_collision()
    start = description.model.kinematics(feet_at)
    for q in rows:
        kin = description.model.kinematics(q)
        assert not fresh.overlapping(kin.frames, 1e-3)
        for foot in ("l_foot", "r_foot"):
            slip = kin.pose(foot)[:3, 3] - start.pose(foot)[:3, 3]
            assert np.linalg.norm(slip) <= 1e-3


def test_puppet_plan_writes_a_recording_that_reaches_the_goal(shelf, tmp_path, capsys):
    out = tmp_path / "over.csv"
    argv = ["plan", "marionette-shelf", "--link", "r_hand", "--to", *OVER, "-o", str(out)]
    assert main(argv) == 0
    said = capsys.readouterr().out
    assert f"wrote {out}: r_hand to 0.07 -0.12 0.2" in said and "samples" in said
    recording = read_recording(out)
    assert recording.source == "planned" and recording.puppet == "marionette-shelf"
    rows = model_rows(shelf, recording)
    np.testing.assert_allclose(rows[0], shelf.home, atol=1e-6)  # home is where it starts
    hand = shelf.model.kinematics(rows[-1]).pose("r_hand")[:3, 3]
    assert np.linalg.norm(hand - np.array(OVER, float)) <= 5e-3
    assert_clear(shelf, rows, shelf.home)
    assert main(argv) == 2  # the file exists: refused, kept
    assert "already exists" in capsys.readouterr().err
    assert read_recording(out).angles.shape == recording.angles.shape


def test_the_played_plan_is_what_the_servos_receive(shelf, tmp_path):
    out = tmp_path / "over.csv"
    assert (
        main(["plan", "marionette-shelf", "--link", "r_hand", "--to", *OVER, "-o", str(out)]) == 0
    )
    recording = read_recording(out)
    controller, bus = virtual_controller("marionette-shelf")
    trajectory = trajectory_of(recording, controller.layout, "marionette-shelf")
    for spec in shelf.servos:
        bus.servo(spec.id).received.clear()
    _, state = play_and_watch(controller, bus, trajectory)
    assert state.playback.guarded == ()  # within every limit: no guard had to act
    layout = controller.layout
    sent = {
        spec.joint: [spec.to_angle(g) for _, g in bus.servo(spec.id).received]
        for spec in shelf.servos
    }
    count = min(len(v) for v in sent.values())
    assert count >= len(recording.times)
    vectors = np.array([[sent[j][k] for j in layout.joints] for k in range(count)])
    tick = max(spec.servo.rad_per_tick for spec in shelf.servos)
    np.testing.assert_allclose(vectors[-1], trajectory.vectors[-1], atol=tick)
    rows = np.array([layout.to_model(v) for v in vectors])
    assert_clear(shelf, rows, shelf.home)


def test_a_plan_to_a_keyframe_ends_in_it(shelf, tmp_path, capsys):
    out = tmp_path / "k.csv"
    argv = ["plan", "marionette-shelf", "--from", "under_shelf", "--to-keyframe", "over_shelf"]
    assert main([*argv, "-o", str(out)]) == 0
    recording = read_recording(out)
    store = KeyframeStore(shelf)
    np.testing.assert_allclose(recording.angles[0], store.vector("under_shelf"), atol=1e-6)
    np.testing.assert_allclose(recording.angles[-1], store.vector("over_shelf"), atol=1e-6)
    under = model_rows(shelf, recording)[0]
    assert_clear(shelf, model_rows(shelf, recording), under)


def test_keyframe_build_plans_the_move_that_would_go_through_the_shelf(shelf, tmp_path, capsys):
    store = KeyframeStore(shelf)
    recording = build(store, ["under_shelf", "over_shelf", "under_shelf"])
    assert recording.meta["planned"] == "under_shelf->over_shelf over_shelf->under_shelf"
    rows = model_rows(shelf, recording)
    assert_clear(shelf, rows, rows[0])
    speed = np.abs(np.diff(recording.angles, axis=0)) / np.diff(recording.times)[:, None]
    assert np.all(speed <= JointLayout.of(shelf).speed * (1 + 1e-6))
    stretched = build(store, ["under_shelf", "over_shelf"], duration=3.0)
    assert stretched.duration == pytest.approx(3.0, abs=0.02)
    assert_clear(shelf, model_rows(shelf, stretched), rows[0])
    out = tmp_path / "m.csv"
    assert main(["keyframe", "build", "under_shelf", "over_shelf", "--puppet", "marionette-shelf",
                 "-o", str(out)]) == 0  # fmt: skip
    assert "planned around what a straight move would hit: under_shelf->over_shelf" in (
        capsys.readouterr().out
    )
    plain = build(KeyframeStore(puppet.load("marionette")), ["rest", "wave_up"])
    assert "planned" not in plain.meta  # a clear straight move is left straight


@pytest.mark.parametrize(
    "extra, words",
    [
        (["--link", "r_hand", "--to", "0.075", "-0.12", "0.17"], "inside the obstacle 'shelf'"),
        (["--link", "r_hand", "--to", "0.5", "-0.12", "0.17"], "cannot reach"),
        (["--from", "under_shelf", "--link", "r_hand", "--to", *OVER, "--timeout", "0.001"],
         "no path found in 0.001 s"),
        (["--link", "nope", "--to", *OVER], "unknown link 'nope'"),
        (["--to", *OVER], "--to needs --link"),
        (["--link", "r_hand"], "give one goal"),
        (["--to-keyframe", "over_shelf", "--orientation", "0", "0", "0"], "goes with --to"),
        (["--to-keyframe", "nope"], "no keyframe 'nope'"),
        (["--link", "r_hand", "--to", "0.07", "x", "0.2"], "--to"),
        (["--link", "r_hand", "--to", *OVER, "--timeout", "-1"], "--timeout"),
    ],
)  # fmt: skip
def test_what_cannot_be_planned_is_one_line_and_no_file(shelf, tmp_path, capsys, extra, words):
    out = tmp_path / "x.csv"
    try:
        code = main(["plan", "marionette-shelf", *extra, "-o", str(out)])
    except SystemExit as exit:  # argparse's: a malformed argument
        code = exit.code
    assert code == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists()


def test_plan_then_play_as_a_user_runs_them(tmp_path):
    """Two processes, as a shell runs them: `puppet plan`, then `puppet play` of what it
    wrote on the simulated bus; each says what it did and nothing else on stderr."""
    out = tmp_path / "over.csv"
    planned = cli("plan", "marionette-shelf", "--link", "r_hand", "--to", *OVER, "-o", str(out),
                  timeout=300)  # fmt: skip
    assert planned.returncode == 0, planned.stderr
    assert "wrote" in planned.stdout and planned.stderr == ""
    played = cli("play", str(out), "--port", "sim", timeout=300)
    assert played.returncode == 0, played.stderr
    assert "to the last frame" in played.stdout
    assert "Traceback" not in played.stderr and "leaked" not in played.stderr
