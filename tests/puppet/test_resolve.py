"""A teleop recording keeps its commands; they solve again on an edited puppet."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import puppet
from puppet.app.cli import main
from puppet.control import commands as cmd
from puppet.performance.re_solve import resolve
from puppet.performance.recording import RecordingError, read_recording, write_recording

from .conftest import marionette_text, virtual_controller, write_description
from .test_playback import scripted_drag


@pytest.fixture
def performance(tmp_path):
    controller, bus = virtual_controller()
    controller.pin("r_hand")
    return scripted_drag(controller, bus, tmp_path / "drag.csv"), tmp_path / "drag.csv"


def test_the_drag_and_pin_commands_are_kept_beside_the_angles(performance):
    recording, path = performance
    kinds = [type(c).__name__ for _, c in recording.commands]
    assert kinds.count("Drag") == 150 and kinds[-1] == "Release"
    times = [t for t, _ in recording.commands]
    assert times == sorted(times) and times[0] == recording.times[0]
    session = [c for t, c in recording.commands if t == 0.0][:4]
    assert session[0] == cmd.SetPriority("drag_first")  # as it started: every pin, held where
    assert [c.link for c in session[1:]] == ["l_foot", "r_foot", "r_hand"]
    assert all(isinstance(c, cmd.Pin) and np.shape(c.target) == (4, 4) for c in session[1:])
    first = next(c for _, c in recording.commands if isinstance(c, cmd.Drag))
    assert first.link == "l_hand"
    frame = pd.read_csv(path, comment="#")  # pandas skips them
    assert len(frame) == len(recording.times)


def test_solved_again_on_the_same_puppet_it_gives_the_same_angles(performance):
    recording, _ = performance
    again = resolve(recording, puppet.load("marionette"))
    columns = [again.joints.index(j) for j in recording.joints]
    error = np.abs(again.angles[:, columns] - recording.angles).max(axis=1)
    # The drag's feed-forward has no past at the first row, so the first steps differ
    # a little; from then on it is the same motion.
    assert error.max() < 0.02 and error[20:].max() < 1e-3


def test_on_an_edited_puppet_the_new_limits_hold_and_the_hand_still_follows(performance, tmp_path):
    recording, _ = performance
    original = recording.column("l_elbow")
    tight = float(np.median(original))  # half of the elbow's travel is now out of range
    old = 'joint = "l_elbow"\nid = 12\nmodel = "XL330-M288"\n'
    text = marionette_text(**{old: old + f"min = {tight}\n"})
    edited = puppet.load(write_description(tmp_path, text, "edited.toml"))
    again = resolve(recording, edited)
    assert again.column("l_elbow").min() >= tight - 1e-9
    assert np.abs(again.column("l_elbow") - original).max() > 0.01  # it had to change
    model = edited.model
    drags = [(t, c) for t, c in recording.commands if isinstance(c, cmd.Drag)]
    t, last = drags[-1]
    k = int(np.searchsorted(again.times, t - recording.times[0]))
    q = model.neutral()
    for column, joint in enumerate(again.joints):
        if joint in model.joint_names:
            q[model.joint_index(joint)] = again.angles[min(k + 30, len(again.times) - 1), column]
    assert np.linalg.norm(model.link_pose(q, "l_hand")[:3, 3] - last.position) < 0.01


def test_a_command_the_edited_puppet_cannot_take_is_named_with_its_time(
    performance, tmp_path, capsys
):
    recording, path = performance
    renamed = [(t, cmd.Drag.of("l_paw", c.position)) if isinstance(c, cmd.Drag) else (t, c)
               for t, c in recording.commands]  # fmt: skip
    broken = tmp_path / "renamed.csv"
    from dataclasses import replace

    write_recording(broken, replace(recording, commands=tuple(renamed)))
    with pytest.raises(RecordingError, match=r"command at [\d.]+ s \(Drag\): unknown link 'l_paw'"):
        resolve(read_recording(broken), puppet.load("marionette"))
    output = tmp_path / "again.csv"
    assert main(["resolve", str(broken), "-o", str(output)]) == 2
    assert not output.exists()
    assert main(["resolve", str(path), "-o", str(output)]) == 0
    said = capsys.readouterr().out
    assert f"{len(recording.commands)} commands solved again on marionette" in said
    assert read_recording(output).source == "planned"
    no_commands = tmp_path / "bare.csv"
    write_recording(no_commands, replace(recording, commands=()))
    assert main(["resolve", str(no_commands), "-o", str(tmp_path / "x.csv")]) == 2
    assert "keeps no commands" in capsys.readouterr().err


def test_a_garbled_command_line_is_refused(performance, tmp_path):
    _, path = performance
    bad = tmp_path / "bad.csv"
    bad.write_text(path.read_text().replace('{"command":"Drag"', '{"command":"Drug"', 1))
    with pytest.raises(RecordingError, match="not a kept command"):
        read_recording(bad)
    stray = tmp_path / "stray.csv"
    lines = path.read_text().splitlines(keepends=True)
    lines.insert(20, "# a note\n")
    stray.write_text("".join(lines))
    with pytest.raises(RecordingError, match="line 21: among the rows"):
        read_recording(stray)


def test_a_take_keeps_the_default_pins_where_the_session_holds_them(tmp_path):
    """The description's foot pins were captured where the session began; a far drag
    before the take pulled r_foot 4 mm off that. The take releases the drag and the
    foot goes back; solved again, it must go back to the same place, not stay where
    the take began (the recording kept only the pins set in the UI)."""
    from puppet.performance.recorder import StateRecorder

    from .test_playback import on_time

    controller, bus = virtual_controller()
    model = controller.model
    on_time(controller, bus, 3)
    hand = model.link_pose(controller.state.commanded, "r_hand")[:3, 3]
    for _ in range(150):
        controller.drag("r_hand", hand + np.array([0.0, 0.0, -0.3]))
        on_time(controller, bus, 1)
    assert controller.state.pin_errors["r_foot"] > 0.002  # it gave way
    path = tmp_path / "take.csv"
    recorder = StateRecorder(controller, path)
    controller.release()
    on_time(controller, bus, 100)
    recorder.stop()
    recording = read_recording(path)
    again = resolve(recording, puppet.load("marionette"))
    columns = [again.joints.index(j) for j in recording.joints]
    layout = controller.layout
    for row in (50, -1):
        feet = []
        for angles in (recording.angles[row], again.angles[row, columns]):
            q = puppet.load("marionette").reference.copy()
            vector = layout.from_model(np.zeros(len(layout.joints)), q)
            for joint, angle in zip(recording.joints, angles, strict=True):
                vector[layout.slot(joint)] = angle
            feet.append(model.link_pose(layout.to_model(vector), "r_foot")[:3, 3])
        assert np.linalg.norm(feet[0] - feet[1]) < 5e-4, row
