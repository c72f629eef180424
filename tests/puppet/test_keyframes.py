"""Keyframes: the store, motions built from them (through each, within limits), the CLI."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import puppet
from puppet.cli import main
from puppet.keyframes import KeyframeStore, build, default_path
from puppet.recording import read_recording

POSES = {
    "low": {"l_elbow": -0.3, "l_shoulder_roll": 0.2, "head_pan": -0.5, "jaw": 0.0},
    "high": {"l_elbow": -1.9, "l_shoulder_roll": 1.6, "head_pan": 0.9, "jaw": 0.45},
    "mid": {"l_elbow": -1.0, "l_shoulder_roll": 0.8, "head_pan": 0.0, "jaw": 0.2},
}


@pytest.fixture
def store(tmp_path):
    store = KeyframeStore(puppet.load("marionette"), tmp_path / "poses.toml")
    for name, pose in POSES.items():
        store.save(name, pose)
    return store


def test_a_motion_from_three_keyframes_passes_each_within_velocity_and_acceleration(store):
    recording = build(store, ["low", "high", "mid"], rate_hz=100)
    layout = store.layout
    columns = [recording.joints.index(j) for j in layout.joints]
    q, t = recording.angles[:, columns], recording.times
    for name in ("low", "high", "mid"):  # each keyframe is a sample, exactly
        target = store.vector(name)
        named = ~np.isnan(target)
        assert np.any(np.all(np.abs(q[:, named] - target[named]) < 1e-9, axis=1)), name
    dt = np.diff(t)
    assert np.allclose(dt, 0.01)
    velocity = np.diff(q, axis=0) / dt[:, None]
    acceleration = np.diff(velocity, axis=0) / dt[1:, None]
    assert np.all(np.abs(velocity) <= layout.speed * (1 + 1e-6))
    assert np.all(np.abs(acceleration) <= layout.acceleration * (1 + 1e-6))
    # smooth: the acceleration changes at most by the jerk bound per sample
    jerk = np.diff(acceleration, axis=0) / dt[2:, None]
    assert np.all(np.abs(jerk) <= layout.acceleration / 0.05 * 1.05 + 1e-6)
    # as fast as allowed: some joint comes near one of its limits
    assert (
        np.max(np.abs(velocity) / layout.speed) > 0.9
        or np.max(np.abs(acceleration) / layout.acceleration) > 0.9
    )


def test_duration_stretches_the_motion_and_a_too_short_one_is_refused(store):
    fastest = build(store, ["low", "high"]).duration
    slow = build(store, ["low", "high"], duration=3 * fastest)
    assert slow.duration == pytest.approx(3 * fastest, abs=0.02)
    with pytest.raises(puppet.DescriptionError, match="too short.*need"):
        build(store, ["low", "high"], duration=fastest / 2)


def test_the_acceleration_limit_comes_from_the_description(tmp_path):
    from .conftest import marionette_text, write_description

    text = marionette_text(
        **{'joint = "l_elbow"\nid = 12\n': 'joint = "l_elbow"\nid = 12\nacceleration_limit = 2.0\n'}
    )
    description = puppet.load(write_description(tmp_path, text))
    assert description.servo("l_elbow").acceleration == 2.0
    assert description.servo("l_wrist").acceleration == pytest.approx(10.786 / 0.25, rel=1e-3)
    store = KeyframeStore(description, tmp_path / "k.toml")
    store.save("a", {"l_elbow": -0.2})
    store.save("b", {"l_elbow": -2.0})
    recording = build(store, ["a", "b"])
    elbow = recording.column("l_elbow")
    acceleration = np.diff(elbow, 2) / 0.01**2
    assert np.abs(acceleration).max() <= 2.0 * (1 + 1e-6)
    bad = marionette_text(**{'joint = "jaw"\n': 'joint = "jaw"\nacceleration_limit = -1\n'})
    with pytest.raises(puppet.DescriptionError, match="acceleration_limit -1"):
        puppet.load(write_description(tmp_path, bad, "bad.toml"))


def test_the_store_refuses_bad_names_taken_names_and_bad_files_and_keeps_what_it_has(store):
    before = store.path.read_text()
    with pytest.raises(puppet.DescriptionError, match="'low' exists.*--force"):
        store.save("low", {"jaw": 0.1})
    with pytest.raises(puppet.DescriptionError, match="letters, digits"):
        store.save("a b", {"jaw": 0.1})
    with pytest.raises(puppet.DescriptionError, match="no servo joint 'tail'"):
        store.save("new", {"tail": 0.1})
    with pytest.raises(puppet.DescriptionError, match="outside the joint's range"):
        store.save("new", {"jaw": 3.0})
    assert store.path.read_text() == before
    store.path.write_text(before + "\n[broken]\njaw = 'wide'\n")
    with pytest.raises(puppet.DescriptionError, match=r"\[broken\] jaw: must be an angle"):
        store.load()
    with pytest.raises(puppet.DescriptionError, match="no keyframe 'nope'"):
        KeyframeStore(store.puppet, store.path.with_name("other.toml")).get("nope")


def test_the_default_file_sits_beside_the_description():
    description = puppet.load("marionette")
    assert default_path(description) == description.path.with_name("marionette.keyframes.toml")
    assert "marionette.keyframes" not in puppet.bundled()  # not a puppet


def test_cli_save_list_build(tmp_path, capsys):
    keyframes = tmp_path / "k.toml"
    assert main(["keyframe", "save", "start", "--port", "sim", "--keyframes", str(keyframes)]) == 0
    assert "saved keyframe 'start' (18 joints)" in capsys.readouterr().out
    assert main(["keyframe", "save", "start", "--port", "sim", "--keyframes", str(keyframes)]) == 2
    assert "'start' exists" in capsys.readouterr().err
    store = KeyframeStore(puppet.load("marionette"), keyframes)
    store.save("up", {"l_shoulder_roll": 1.5, "jaw": 0.4})
    assert main(["keyframe", "list", "--keyframes", str(keyframes)]) == 0
    listed = capsys.readouterr().out
    assert "start" in listed and "up" in listed and "+1.500" in listed
    output = tmp_path / "motion.csv"
    argv = ["keyframe", "build", "start", "up", "start", "-o", str(output)]
    assert main([*argv, "--keyframes", str(keyframes), "--duration", "4"]) == 0
    recording = read_recording(output)
    assert recording.source == "planned" and recording.duration == pytest.approx(4, abs=0.05)
    assert main([*argv, "--keyframes", str(keyframes)]) == 2  # exists: refused
    assert main(["keyframe", "build", "start", "nope", "-o", str(tmp_path / "x.csv"),
                 "--keyframes", str(keyframes)]) == 2  # fmt: skip
    assert "no keyframe 'nope'" in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_the_ui_studio_never_replaces_a_keyframe_and_names_new_ones(tmp_path):
    from puppet.studio import Studio

    from .conftest import virtual_controller

    controller, bus = virtual_controller()
    controller.tick()
    studio = Studio(controller, keyframes=tmp_path / "k.toml")
    assert "saved keyframe 'key1'" in studio.save_keyframe()
    assert "saved keyframe 'key2'" in studio.save_keyframe()
    before = studio.store.path.read_text()
    said = studio.save_keyframe("key1")
    assert said.startswith("cannot save keyframe:") and "'key1' exists" in said
    assert studio.store.path.read_text() == before
    assert "no keyframe 'nope'" in studio.go_to("nope")


@settings(
    max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    edits=st.lists(
        st.tuples(st.floats(0, 1), st.booleans(), st.sampled_from(list('[]=".-1e9 \n#x'))),
        min_size=1,
        max_size=3,
    )
)
def test_a_damaged_keyframe_file_is_refused_in_one_line_never_a_crash(store, edits):
    text = store.path.read_text()
    for where, insert, char in edits:
        at = int(where * len(text))
        text = text[:at] + char + text[at:] if insert else text[:at] + text[at + 1 :]
    damaged = store.path.with_name("damaged.toml")
    damaged.write_text(text)
    try:
        keyframes = KeyframeStore(store.puppet, damaged).load()
    except puppet.DescriptionError as error:
        assert "\n" not in str(error) and str(damaged) in str(error)
        return
    layout = store.layout
    for pose in keyframes.values():
        for joint, angle in pose.items():
            k = layout.slot(joint)
            assert layout.lower[k] - 1e-9 <= angle <= layout.upper[k] + 1e-9


def test_a_recording_on_a_full_disk_says_so_in_one_line_and_the_session_goes_on(tmp_path):
    from puppet.studio import Studio

    from .conftest import virtual_controller

    controller, bus = virtual_controller()
    controller.tick()
    studio = Studio(controller, record_to="/dev/full", force=True, keyframes=tmp_path / "k.toml")
    assert studio.recording_status() == "not recording"
    said = studio.record()  # /dev/full: every write fails with ENOSPC, as a full disk does
    assert said.startswith("cannot record: /dev/full: cannot write it: No space left")
    assert studio.recording is None and studio.recording_status() == "not recording"
    state = controller.tick()  # the session goes on
    assert state.error is None
