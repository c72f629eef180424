"""Shows (puppet.performance.show and show_render, `puppet show render|new`): the cues
reached at their times, the IK cue's link at its place with the pins held, every joint within
its limits, the jaw following the loudness, and every refusal one line."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import soundfile
from hypothesis import given, settings
from hypothesis import strategies as st

import ik
import puppet
from puppet.app.cli import main
from puppet.control.trajectory import Trajectory
from puppet.performance.audio import loudness, read_audio
from puppet.performance.easing import EASES
from puppet.performance.keyframes import KeyframeStore
from puppet.performance.recording import read_recording
from puppet.performance.show import ShowError, load_show
from puppet.performance.show_render import ShowRenderer, follow

RATE = 16_000
BURSTS = [(0.5, 0.9), (1.6, 2.3), (3.1, 3.4)]  # s: when the clip is loud
TARGET = [0.07, -0.12, 0.2]  # m: where the IK cue puts the right hand (world)


def clip(path: Path, length: float = 4.0) -> Path:
    """A clip of tone bursts (loud during BURSTS, near silence between)."""
    t = np.arange(int(length * RATE)) / RATE
    loud = np.zeros_like(t)
    for a, b in BURSTS:
        loud[(t >= a) & (t < b)] = 1.0
    sound = 0.6 * loud * np.sin(2 * np.pi * 220 * t) + 0.001 * np.sin(2 * np.pi * 50 * t)
    soundfile.write(path, sound.astype(np.float32), RATE)
    return path


SHOW = """\
version = 1
puppet = "marionette"
audio = "talk.wav"
start = "rest"

[lipsync]
joint = "jaw"
closed = 0.0
open = 0.4

[[cue]]
time = 1.0
keyframe = "wave_up"
ease = "ease-in-out"

[[cue]]
time = 1.7
keyframe = "wave_out"
ease = "linear"

[[cue]]
time = 2.6
drag = { link = "r_hand", position = [0.07, -0.12, 0.2] }
pins = ["l_foot", "r_foot"]
ease = "ease-in"

[[cue]]
time = 3.5
keyframe = "rest"
ease = "step"
"""


def write_show(folder: Path, text: str = SHOW, name: str = "talk.show.toml") -> Path:
    if not (folder / "talk.wav").exists():
        clip(folder / "talk.wav")
    path = folder / name
    path.write_text(text)
    return path


def renderer(description, path: Path) -> ShowRenderer:
    return ShowRenderer(load_show(path), description, KeyframeStore(description))


@pytest.fixture(scope="module")
def marionette():
    assert ik.kernel_ready(timeout=None)
    return puppet.load("marionette")


@pytest.fixture(scope="module")
def rendered(marionette, tmp_path_factory):
    show = load_show(write_show(tmp_path_factory.mktemp("show")))
    renderer = ShowRenderer(show, marionette, KeyframeStore(marionette))
    return show, renderer, renderer.render()


def test_every_cue_is_reached_at_its_time(rendered):
    show, renderer, recording = rendered
    trajectory = Trajectory(recording.times, recording.angles)
    jaw = renderer.layout.slot("jaw")
    poses = renderer.poses()
    assert [p.time for p in poses] == [0.0, 1.0, 1.7, 2.6, 3.5]
    store = renderer.store
    for pose in poses[1:]:
        got = trajectory.sample(pose.time)
        error = np.abs(np.delete(got - pose.vector, jaw))
        assert error.max() < 1e-3, (pose.cue.describe(), error.max())
        if pose.cue.keyframe:  # the keyframe's own angles, not only the pose computed
            for joint, angle in store.get(pose.cue.keyframe).items():
                if joint != "jaw":
                    assert abs(got[renderer.layout.slot(joint)] - angle) < 1e-3


def test_the_ik_cue_has_its_link_at_the_place_and_the_pins_held(rendered, marionette):
    _, renderer, recording = rendered
    layout = renderer.layout
    trajectory = Trajectory(recording.times, recording.angles)
    model = marionette.model
    start = model.kinematics(layout.to_model(trajectory.sample(0.0)))
    at = model.kinematics(layout.to_model(trajectory.sample(2.6)))
    assert np.linalg.norm(at.pose("r_hand")[:3, 3] - TARGET) < 2e-3
    for foot in ("l_foot", "r_foot"):
        assert np.linalg.norm(at.pose(foot)[:3, 3] - start.pose(foot)[:3, 3]) < 1e-3
    before = model.kinematics(layout.to_model(trajectory.sample(1.7)))
    assert np.linalg.norm(before.pose("r_hand")[:3, 3] - TARGET) > 0.02  # it did move there


def test_every_joint_keeps_its_speed_and_acceleration_and_range(rendered):
    _, renderer, recording = rendered
    layout = renderer.layout
    dt = np.diff(recording.times)[:, None]
    velocity = np.diff(recording.angles, axis=0) / dt
    assert np.all(np.abs(velocity) <= layout.speed * (1 + 1e-6) + 1e-9)
    acceleration = np.diff(velocity, axis=0) / dt[1:]
    assert np.all(np.abs(acceleration) <= layout.acceleration * 1.05 + 1e-6)
    assert np.all(recording.angles >= layout.lower - 1e-9)
    assert np.all(recording.angles <= layout.upper + 1e-9)


def test_the_show_lasts_as_long_as_its_audio(rendered):
    show, _, recording = rendered
    assert show.track.duration == pytest.approx(4.0)
    assert recording.times[0] == 0 and recording.times[-1] == pytest.approx(4.0)
    assert np.allclose(np.diff(recording.times), 0.01)
    assert recording.source == "planned" and recording.meta["audio"] == "talk.wav"


def test_the_jaw_follows_the_loudness(rendered):
    show, _, recording = rendered
    jaw = recording.column("jaw")
    envelope = loudness(show.track, 100.0)[: len(jaw)]
    assert np.corrcoef(jaw, envelope)[0, 1] > 0.8
    t = recording.times
    for a, b in BURSTS:
        assert jaw[(t > a + 0.15) & (t < b)].min() > 0.3  # open while loud
    assert jaw[(t > 1.25) & (t < 1.5)].max() < 0.05  # closed in the silence between
    assert jaw.min() >= 0.0 and jaw.max() <= 0.4 + 1e-9


@pytest.mark.parametrize("ease", ["ease-in-out", "linear", "ease-in", "ease-out", "step"])
def test_a_cue_too_soon_is_refused_with_the_earliest_time_it_could_be(marionette, tmp_path, ease):
    text = SHOW.replace('time = 1.0\nkeyframe = "wave_up"\nease = "ease-in-out"',
                        f'time = 0.1\nkeyframe = "wave_up"\nease = "{ease}"')  # fmt: skip
    with pytest.raises(ShowError) as refused:
        renderer(marionette, write_show(tmp_path, text)).render()
    message = str(refused.value)
    assert "cue at 0.1 s (keyframe wave_up) cannot be reached in time" in message
    earliest = float(message.rsplit("earliest is ", 1)[1].split(" s")[0])
    assert earliest > 0.1
    # The earliest is right: at it the show renders (the next cue kept clear), just
    # before it the same refusal comes.
    for at, fits in ((math.ceil(earliest * 100 + 1) / 100, True), (earliest - 0.02, False)):
        moved = text.replace("time = 0.1\n", f"time = {at}\n").replace("time = 1.7", "time = 3.0")
        moved = moved.replace("time = 2.6\ndrag", "time = 3.3\ndrag").replace(
            "time = 3.5", "time = 3.9"
        )
        show = renderer(marionette, write_show(tmp_path, moved))
        if fits:
            show.render()
        else:
            with pytest.raises(ShowError, match="cannot be reached in time"):
                show.render()


def test_an_ik_cue_out_of_reach_is_refused_naming_it(marionette, tmp_path):
    text = SHOW.replace("position = [0.07, -0.12, 0.2]", "position = [0.9, -0.12, 0.2]")
    with pytest.raises(ShowError, match=r"cue at 2.6 s \(drag r_hand\): r_hand comes only within"):
        renderer(marionette, write_show(tmp_path, text)).poses()


@pytest.mark.parametrize(
    "change, words",
    [
        (("version = 1", "version = 7"), "version 7"),
        (('start = "rest"', 'start = "rest"\ncolour = 3'), "unknown key 'colour'"),
        (("time = 1.7", "time = 9.0"), "cue 2 (at 9 s): outside the show (0 to 4 s)"),
        (("time = 1.7", "time = -1"), "outside the show"),
        (('keyframe = "wave_out"', 'keyframe = "wave_sideways"'), "no keyframe 'wave_sideways'"),
        (('link = "r_hand"', 'link = "r_hoof"'), "marionette has no link 'r_hoof'"),
        (('pins = ["l_foot", "r_foot"]', 'pins = ["l_foot", "tail"]'), "has no link 'tail'"),
        (('ease = "linear"', 'ease = "bouncy"'), "ease 'bouncy' is not one of"),
        (('audio = "talk.wav"', 'audio = "missing.wav"'), "no such audio file"),
        (('audio = "talk.wav"', 'audio = "talk.show.toml"'), "not a readable audio file"),
        (('joint = "jaw"', 'joint = "tongue"'), "[lipsync] joint 'tongue' is not a servo joint"),
        (("open = 0.4", "open = 3.0"), "open = 3.0 rad is outside jaw's range"),
        (('puppet = "marionette"', 'puppet = "arm7"'), "start: no keyframe 'rest' (known: none)"),
        (('puppet = "marionette"', 'puppet = "robot-dog"'), "puppet 'robot-dog' is neither"),
        (("[[cue]]\ntime = 1.0\n", "[[cue]]\ntime = 1.7\n"), "two cues at 1.7 s"),
        (('time = 1.0\nkeyframe = "wave_up"', "time = 1.0"), "give one of keyframe = NAME, pose"),
        (('start = "rest"', 'start = "rest"\n[[cue'), "invalid TOML"),
        (('start = "rest"', 'start = "sleeping"'), "start: no keyframe 'sleeping'"),
        (
            ("position = [0.07, -0.12, 0.2]", 'position = [0.07, "up", 0.2]'),
            "drag position must be",
        ),
    ],
)
def test_a_bad_show_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, change, words):
    path = write_show(tmp_path, SHOW.replace(*change))
    assert SHOW.replace(*change) != SHOW
    out = tmp_path / "out.csv"
    assert main(["show", "render", str(path), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert not out.exists()


def test_render_writes_a_recording_that_reads_back(tmp_path, capsys):
    path = write_show(tmp_path)
    out = tmp_path / "talk.csv"
    assert main(["show", "render", str(path), "-o", str(out)]) == 0
    assert "4 cues, 4.00 s at 100 Hz" in capsys.readouterr().out
    recording = read_recording(out)
    assert recording.source == "planned" and recording.times[-1] == pytest.approx(4.0)
    before = out.read_bytes()
    assert main(["show", "render", str(path), "-o", str(out)]) == 2  # kept, not overwritten
    assert out.read_bytes() == before


def test_the_bundled_show_renders(marionette, capsys, tmp_path):
    out = tmp_path / "hello.csv"
    assert main(["show", "render", "marionette-hello", "-o", str(out)]) == 0
    recording = read_recording(out)
    show = load_show(Path(puppet.__file__).parent / "models" / "marionette-hello.show.toml")
    assert recording.times[-1] == pytest.approx(show.track.duration, abs=0.01)
    assert np.ptp(recording.column("jaw")) > 0.3  # it talks


def test_new_makes_an_empty_show_that_loads(tmp_path, capsys):
    audio = clip(tmp_path / "voice.flac")
    path = tmp_path / "sub" / "mine.show.toml"
    path.parent.mkdir()
    assert main(["show", "new", str(path), "--audio", str(audio)]) == 0
    show = load_show(path)
    assert show.puppet == "marionette" and show.cues == () and show.length == pytest.approx(4.0)
    assert show.audio_path.resolve() == audio.resolve()
    assert main(["show", "new", str(path), "--audio", str(audio)]) == 2  # exists
    assert main(["show", "new", str(tmp_path / "x.show.toml"), "--audio", "nope.wav"]) == 2
    assert "nope.wav: no such audio file" in capsys.readouterr().err


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(sorted(EASES)), st.floats(0.05, 1.0))
def test_an_ease_keeps_its_bounds(name, fraction):
    ease = EASES[name].within(fraction) if name == "step" else EASES[name]
    tau = np.linspace(0.0, 1.0, 20001)
    s = ease(tau)
    assert s[0] == pytest.approx(0.0, abs=1e-12) and s[-1] == pytest.approx(1.0)
    d = np.diff(s) / np.diff(tau)
    dd = np.diff(d) / np.diff(tau)[1:]
    m = fraction if name == "step" else 1.0
    assert np.max(np.abs(d)) <= ease.peak_velocity / m * (1 + 1e-3)
    assert np.max(np.abs(dd)) <= ease.peak_acceleration / m**2 * (1 + 1e-2)
    assert abs(d[0]) < 0.05 * ease.peak_velocity / m and abs(d[-1]) < 0.05 * ease.peak_velocity / m


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(0.0, 0.5), min_size=5, max_size=60),
    st.floats(0.5, 8.0),
    st.floats(5.0, 80.0),
)
def test_the_lipsync_follower_keeps_speed_and_acceleration(levels, speed, acceleration):
    times = np.arange(len(levels) * 5) * 0.01
    target = np.repeat(levels, 5)
    q = follow(target, 0.0, speed, acceleration, times)
    v = np.diff(q) / 0.01
    assert np.all(np.abs(v) <= speed * (1 + 1e-9))
    assert np.all(
        np.abs(np.diff(np.concatenate([[0.0], v]))) <= acceleration * 0.01 * (1 + 1e-9) + 1e-12
    )
    assert q.min() >= min(0.0, target.min()) - 1e-12 and q.max() <= target.max() + 1e-12


def test_read_audio_refuses_what_is_not_audio(tmp_path):
    from puppet.performance.audio import AudioError

    (tmp_path / "empty.wav").write_bytes(b"")
    for name, words in (("empty.wav", "not a readable audio file"), ("none.ogg", "no such")):
        with pytest.raises(AudioError, match=words):
            read_audio(tmp_path / name)


@pytest.mark.parametrize(
    "argv, words",
    [
        (["teleop", "--show", "nowhere.show.toml", "--port", "sim"], "no such show file"),
        (["teleop", "arm7", "--show", "marionette-hello", "--port", "sim"],
         "the show is for 'marionette', not 'arm7'"),
    ],
)  # fmt: skip
def test_teleop_refuses_a_bad_show_before_anything_starts(capsys, argv, words):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and len(err.splitlines()) == 1, err


def test_a_pose_cue_reaches_its_own_angles_and_saves_as_it_loads(marionette, tmp_path):
    text = SHOW.replace(
        'time = 1.7\nkeyframe = "wave_out"',
        "time = 1.7\npose = { l_elbow = -0.9, head_pan = 0.3 }",
    )
    path = write_show(tmp_path, text)
    show = load_show(path)
    recording = renderer(marionette, path).render()
    k = int(round(1.7 * 100))
    assert recording.column("l_elbow")[k] == pytest.approx(-0.9, abs=1e-3)
    assert recording.column("head_pan")[k] == pytest.approx(0.3, abs=1e-3)
    from puppet.performance.show import save_show

    copy = save_show(show, tmp_path / "copy.show.toml")
    assert load_show(copy).cues == show.cues
    bad = text.replace("l_elbow = -0.9", "l_elbow = -9.0")
    with pytest.raises(ShowError, match="l_elbow = -9.0 rad is outside its range"):
        renderer(marionette, write_show(tmp_path, bad, "bad.show.toml"))
    bad = text.replace("l_elbow = -0.9", "l_knuckle = -0.9")
    with pytest.raises(ShowError, match="marionette has no servo joint 'l_knuckle'"):
        renderer(marionette, write_show(tmp_path, bad, "bad.show.toml"))
