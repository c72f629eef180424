"""Solving a performance again: a recording's kept commands through the IK of a
(possibly edited) puppet, offline.

The recording's first row is the start; the commands are applied at their
times and the motion step (puppet.control.motion.Motion, the controller's own) is run
once per row, with the rows' time steps. Joints that were moved by hand follow
their recorded angles, as the hand did. The result is a "planned" recording of
the new puppet's servo joints, which `puppet play` then plays through its guards.
On the puppet it was recorded on, it gives the recorded angles back, except in
the first few rows: the drag's feed-forward (the target's speed) has no past
there, so they differ by a few mrad.
"""

from __future__ import annotations

import numpy as np

from ..control.motion import Motion
from ..description import Puppet
from .recording import Recording, RecordingError


def resolve(recording: Recording, puppet: Puppet, name: str = "the recording") -> Recording:
    """The performance in `recording` (with commands) solved for `puppet`;
    RecordingError naming the command (and its time) that the puppet cannot take."""
    if not recording.commands:
        raise RecordingError(
            f"{name} keeps no commands (only teleop recordings do): nothing to solve again"
        )
    motion = Motion(puppet)
    layout = motion.layout
    start = layout.from_model(np.zeros(len(layout.joints)), puppet.reference)
    for joint, angle in puppet.direct_home.items():
        start[layout.slot(joint)] = angle
    recorded = np.tile(start, (len(recording.times), 1))
    for column, joint in enumerate(recording.joints):
        if joint in layout.joints:
            recorded[:, layout.slot(joint)] = recording.angles[:, column]
    commands = list(recording.commands)
    first = recording.times[0]
    _apply(motion, commands, first, name)
    vector = np.clip(recorded[0], layout.lower, layout.upper)
    rows = [vector]
    for k in range(1, len(recording.times)):
        _apply(motion, commands, recording.times[k], name)
        dt = float(recording.times[k] - recording.times[k - 1])
        vector = motion.step(vector, dt, recorded[k])
        rows.append(vector)
    meta = {"resolved_from": recording.meta.get("puppet", recording.puppet)}
    return Recording(
        puppet.name,
        layout.joints,
        recording.times - first,
        np.array(rows),
        "planned",
        recording.rate_hz,
        meta,
        tuple((t - first, c) for t, c in recording.commands),
    )


def _apply(motion: Motion, commands: list, until: float, name: str) -> None:
    """Take the commands due by `until` (s), checked as the controller checks them."""
    while commands and commands[0][0] <= until:
        t, command = commands.pop(0)
        try:
            motion.check(command)
        except ValueError as error:
            raise RecordingError(
                f"{name}: the command at {t:.2f} s ({type(command).__name__}): {error}"
            ) from None
        motion.apply(command)
