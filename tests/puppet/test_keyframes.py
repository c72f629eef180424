"""Keyframes: the store, motions built from them (through each, within limits), the CLI."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import puppet
from puppet.app.cli import main
from puppet.performance.keyframes import KeyframeStore, build, default_path
from puppet.performance.recording import read_recording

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
    with pytest.raises(puppet.DescriptionError, match="'low' exists"):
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
    from puppet.performance.studio import Studio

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
    from puppet.performance.studio import Studio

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


# ---- where keyframes are kept ---------------------------------------------------------


def shipped_file():
    return default_path(puppet.load("marionette"))


def test_a_bundled_puppets_keyframes_are_saved_in_the_users_folder_not_the_package(
    tmp_path, user_data_in_a_temporary_folder, monkeypatch
):
    """`puppet keyframe save` on the bundled marionette: the package's file is left as
    it ships (comments and all), the keyframe lands in the user's data folder, and
    both are listed together."""
    monkeypatch.chdir(tmp_path)
    shipped = shipped_file()
    before = shipped.read_bytes()
    assert main(["keyframe", "save", "mine", "--port", "sim"]) == 0
    assert shipped.read_bytes() == before
    saved = user_data_in_a_temporary_folder / "puppet" / "keyframes" / shipped.name
    assert "[mine]" in saved.read_text()
    store = KeyframeStore(puppet.load("marionette"))
    assert store.path == saved
    names = list(store.load())
    assert "rest" in names and "mine" in names  # the package's and the user's together
    assert main(["keyframe", "save", "rest", "--port", "sim"]) == 2  # taken by the package
    assert shipped.read_bytes() == before


def test_a_description_in_a_users_folder_keeps_its_keyframes_beside_it(tmp_path):
    description = tmp_path / "mine.toml"
    source = puppet.load("marionette").path
    urdf = f'urdf = "{source.parent}/marionette.urdf"'
    text = source.read_text().replace('urdf = "marionette.urdf"', urdf)
    description.write_text(text)
    store = KeyframeStore(puppet.load(description))
    store.save("here", {"jaw": 0.1})
    assert store.path == tmp_path / "mine.keyframes.toml"
    assert "[here]" in store.path.read_text()


def test_comments_and_layout_survive_a_save(tmp_path):
    path = tmp_path / "poses.toml"
    path.write_text(
        "# my puppet's poses\n\n[mid]  # the one I like\njaw = 0.1  # barely open\n\n"
        "[low]\njaw = 0.0\n",
        encoding="utf-8",
    )
    store = KeyframeStore(puppet.load("marionette"), path)
    store.save("high", {"jaw": 0.4})
    store.save("low", {"jaw": 0.2}, force=True)
    text = path.read_text()
    assert text.startswith("# my puppet's poses\n")
    assert "[mid]  # the one I like\njaw = 0.1  # barely open\n" in text
    assert store.load() == {"mid": {"jaw": 0.1}, "low": {"jaw": 0.2}, "high": {"jaw": 0.4}}


@pytest.mark.parametrize("umask", [0o022, 0o002])
def test_written_files_get_the_users_umask(tmp_path, umask):
    """Keyframes and plots are written through a temporary file (0600) and a rename:
    they must end with the permissions any new file gets, and a file they replace
    keeps its own."""
    import os
    import stat

    old = os.umask(umask)
    try:
        store = KeyframeStore(puppet.load("marionette"), tmp_path / "poses.toml")
        store.save("one", {"jaw": 0.1})
        assert stat.S_IMODE(store.path.stat().st_mode) == 0o666 & ~umask
        os.chmod(store.path, 0o640)
        store.save("two", {"jaw": 0.2})
        assert stat.S_IMODE(store.path.stat().st_mode) == 0o640
        take = tmp_path / "take.csv"
        assert main(["keyframe", "build", "rest", "wave_up", "-o", str(take)]) == 0
        plot = tmp_path / "take.png"
        assert main(["plot", str(take), "-o", str(plot)]) == 0
        assert stat.S_IMODE(plot.stat().st_mode) == 0o666 & ~umask
    finally:
        os.umask(old)


def test_every_bundled_keyframe_names_every_servo_joint():
    """Going to a bundled keyframe after a drag brings every joint there (the legs
    stayed folded when "rest" named only the arms, head, torso and jaw)."""
    for name in puppet.bundled():
        description = puppet.load(name)
        store = KeyframeStore(description)
        if store.shipped is None or not store.shipped.exists():
            continue
        joints = {spec.joint for spec in description.servos}
        for keyframe, pose in store.load().items():
            assert set(pose) == joints, f"{name} {keyframe}: {sorted(joints - set(pose))}"
            assert not np.isnan(store.vector(keyframe)).any()
