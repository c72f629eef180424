"""Playing a recording on a puppet: which columns drive which servos, and the run.

A recording may hold a subset of the puppet's servo joints (the others hold);
a recording whose joints the puppet does not have is refused, and extra
columns are refused unless ignored. The controller does the rest (commands.Play):
ramp-in, guards, loop. `play` watches it, with a progress bar, until the end,
an interrupt, or a fault that stops the loop.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np

import hw

from ..control.controller import Controller
from ..control.joints import JointLayout
from ..control.state import Guarded, Playback
from ..control.trajectory import Trajectory
from .recording import Recording, RecordingError


class ExtraJoints(RecordingError):
    """A recording with joints the puppet has not, not asked to be ignored."""


def trajectory_of(
    recording: Recording, layout: JointLayout, puppet: str, ignore_extra: bool = False
) -> Trajectory:
    """The recording's rows as servo vectors (NaN where a servo has no column), its
    time starting at 0; RecordingError when the joints do not fit the puppet."""
    ours = [j for j in recording.joints if j in layout.joints]
    extra = [j for j in recording.joints if j not in layout.joints]
    if not ours:
        raise RecordingError(
            f"this is a recording of {recording.puppet!r} ({', '.join(recording.joints[:4])}"
            f"{', ...' if len(recording.joints) > 4 else ''}): none of its joints is a "
            f"servo of {puppet!r}"
        )
    if extra and not ignore_extra:
        raise ExtraJoints(
            f"the recording has joints that {puppet!r} has not: {', '.join(extra)} "
            "(they can be ignored, the others played)"
        )
    vectors = np.full((len(recording.times), len(layout.joints)), np.nan)
    for joint in ours:
        vectors[:, layout.slot(joint)] = recording.column(joint)
    return Trajectory(recording.times - recording.times[0], vectors)


def describe(episode: Guarded) -> str:
    """One line for a report: when, which joints, how much."""
    joints = ", ".join(episode.joints[:4]) + (" ..." if len(episode.joints) > 4 else "")
    when = f"{episode.start:.2f}-{episode.end:.2f} s"
    if episode.kind == "speed":
        return f"{when}: slowed to {100 * episode.worst:.0f} % of the asked speed for {joints}"
    return f"{when}: clamped into range by up to {episode.worst:.3f} rad: {joints}"


def play(
    controller: Controller,
    trajectory: Trajectory,
    *,
    speed: float = 1.0,
    loop: bool = False,
    stop: threading.Event,
    show: Callable[[Playback], None] = lambda playback: None,
    poll: float = 0.05,
) -> Playback | None:
    """Post the playback and watch it until it ends or `stop` is set (then the pose
    holds); `show` gets each status. The last status."""
    before = controller.state.playback  # a status object is never reused
    controller.play(trajectory, speed, loop)
    status: Playback | None = None
    while not stop.wait(poll):
        if controller.error is not None:
            raise hw.BusError(f"the control loop stopped: {controller.error}")
        status = controller.state.playback
        if status is None or status is before:
            continue  # the command has not been taken yet
        show(status)
        if not status.active:
            return status
    controller.hold()
    return status
