"""Plots: a valid PNG, one panel per limb, ranges shaded, violations marked."""

from __future__ import annotations

import matplotlib.image
import numpy as np
import pytest

import puppet
from puppet.app.cli import main
from puppet.performance.plot import limbs, plot, speed_violations
from puppet.performance.recording import Recording, write_recording


def test_limbs_are_the_chains_between_branchings():
    chains = dict(limbs(puppet.load("marionette")))
    assert chains == {
        "l_ankle \u2192 pelvis": ["l_ankle", "l_knee", "l_hip"],
        "r_hip \u2192 r_foot": ["r_hip", "r_knee", "r_ankle"],
        "torso_yaw \u2192 torso": ["torso_yaw"],
        "head_pan \u2192 head": ["head_pan", "head_tilt"],
        "l_shoulder_pitch \u2192 l_palm": [
            "l_shoulder_pitch",
            "l_shoulder_roll",
            "l_elbow",
            "l_wrist",
        ],
        "r_shoulder_pitch \u2192 r_palm": [
            "r_shoulder_pitch",
            "r_shoulder_roll",
            "r_elbow",
            "r_wrist",
        ],
        "outside the IK": ["jaw"],
    }
    arm = dict(limbs(puppet.load("arm7")))
    assert len(arm) == 1 and len(next(iter(arm.values()))) == 7


def test_the_png_has_one_panel_per_limb_and_marks_too_fast_samples(tmp_path):
    description = puppet.load("marionette")
    times = np.arange(0, 2, 0.01)
    joints = tuple(spec.joint for spec in description.servos)
    angles = np.zeros((len(times), len(joints)))
    elbow = joints.index("l_elbow")
    angles[:, elbow] = -0.5 - 0.4 * np.sin(3 * times)
    angles[100:, elbow] -= 0.3  # a jump: far faster than the joint may move
    recording = Recording("marionette", joints, times, angles)
    fast = speed_violations(recording, puppet.JointLayout.of(description))
    assert list(fast) == ["l_elbow"] and fast["l_elbow"] == pytest.approx([1.0])
    output = tmp_path / "take.png"
    assert plot(recording, description, output) == 7
    assert output.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    image = matplotlib.image.imread(output)
    assert image.shape[:2] == (750, 1300)  # a laptop screen's worth, at 100 dpi


def test_cli_plot_writes_the_file_and_refuses_to_overwrite(tmp_path, capsys):
    times = np.arange(0, 1, 0.01)
    path = tmp_path / "take.csv"
    write_recording(path, Recording("marionette", ("jaw",), times, (times / 4)[:, None]))
    output = tmp_path / "take.png"
    assert main(["plot", str(path), "-o", str(output)]) == 0
    assert "1 panels" in capsys.readouterr().out
    first = output.read_bytes()
    assert main(["plot", str(path), "-o", str(output)]) == 2
    assert output.read_bytes() == first
    assert main(["plot", str(path), "-o", str(output), "--force"]) == 0
    assert main(["plot", str(path), "-o", str(tmp_path / "no" / "x.png")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_no_legend_covers_a_panel():
    """Each legend stands beside its panel (inside, it hid the lines it names), and
    clear of every other panel too."""
    import matplotlib.pyplot as plt

    from puppet.performance.plot import figure_of
    from puppet.performance.recording import read_recording

    description = puppet.load("marionette")
    recording = read_recording(description.path.with_name("marionette-wave.csv"))
    figure, panels = figure_of(recording, description)
    try:
        figure.canvas.draw()
        renderer = figure.canvas.get_renderer()
        shown = [ax for ax in figure.axes if ax.get_visible()]
        assert len(shown) == panels
        for ax in shown:
            legend = ax.get_legend().get_window_extent(renderer)
            for other in shown:
                box = other.get_window_extent(renderer)
                assert not legend.overlaps(box), (ax.get_title(), other.get_title())
    finally:
        plt.close(figure)
