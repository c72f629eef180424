"""What both teleop UIs offer beside dragging: record, keyframes, by hand.

A Studio holds a teleop session's recorder, keyframe store and by-hand joints,
so that the web panel's buttons and the keyboard UI's keys do the same thing:
- record(): start or stop recording the commanded angles; the first take goes
  to --record FILE, later ones beside it as FILE-2.csv, FILE-3.csv ... (or
  <puppet>-<time>.csv in the current folder), never over an existing file;
- save_keyframe(name): the commanded pose, kept in the keyframe file (a name
  already there is refused, not replaced);
- go_to(name): a planned move (ruckig, within the speed and acceleration limits)
  to a keyframe, around the obstacles and the puppet itself where the straight
  move would collide (puppet.performance.planning, which plan_to also offers: a link to a
  place);
- toggle_by_hand(): release the by-hand joints to be moved by hand, or take
  them back.
Every action returns a one-line message for the UI to show; a failure is a
message too (the session goes on).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

import ik

from ..control.trajectory import Trajectory
from ..description import DescriptionError
from .keyframes import KeyframeStore
from .planning import MovePlanner
from .recorder import StateRecorder, servo_vector
from .recording import RecordingError

PIN_AXES = ("pose", "position", "z", "xy", "orientation")  # what the UIs offer, in turn


def pin_text(state, link: str) -> str:
    """A pin as the UIs list it: the link, its axes unless "pose", its error (mm)."""
    axes = state.pin_axes.get(link, "pose")
    on = "" if axes == "pose" else f" ({axes})"
    return f"{link}{on} {1000 * state.pin_errors.get(link, 0.0):.1f} mm"


class Studio:
    """controller: a running Controller. record_to: the first recording's file (None:
    auto-named); force: that file may be overwritten; keyframes: the keyframe file
    (None: beside the description); by_hand: the joints toggle_by_hand releases."""

    def __init__(
        self,
        controller,
        *,
        record_to: str | Path | None = None,
        force: bool = False,
        keyframes: str | Path | None = None,
        by_hand: Sequence[str] = (),
    ) -> None:
        self.controller = controller
        self.store = KeyframeStore(controller.puppet, keyframes)
        self.by_hand_joints = tuple(by_hand)
        for joint in self.by_hand_joints:
            controller.layout.slot(joint)  # DescriptionError naming an unknown joint
        self.store.load()  # a broken keyframe file is found now, not at the first key
        self.recorder: StateRecorder | None = None
        self._first, self._force = (Path(record_to) if record_to else None), force
        self._takes = 0
        self._planner: MovePlanner | None = None

    # ---- pins -------------------------------------------------------------------------

    @property
    def record_to(self) -> Path | None:
        """The file the first take records to, if one was named."""
        return self._first

    def pin_on(self, link: str, axes: str) -> str:
        """Pin `link` where it is on `axes` (a pinned link takes the new axes)."""
        self.controller.pin(link, axes)
        return f"pinned {link} on {axes}"

    def next_pin_axes(self, link: str) -> str:
        """Pin `link` on the axes after those it holds in PIN_AXES (unpinned: pose)."""
        state = self.controller.state
        now = state.pin_axes.get(link) if link in state.pins else None
        turn = (PIN_AXES.index(now) + 1) % len(PIN_AXES) if now in PIN_AXES else 0
        return self.pin_on(link, PIN_AXES[turn])

    # ---- recording --------------------------------------------------------------------

    @property
    def recording(self) -> Path | None:
        return None if self.recorder is None else self.recorder.path

    def recording_status(self) -> str:
        """One line for the UIs: where the recording goes and how far it is, or why
        it stopped writing (a full disk, a removed folder)."""
        recorder = self.recorder
        if recorder is None:
            return "not recording"
        if recorder.error is not None:
            return f"RECORDING FAILED: {recorder.error}"
        return f"recording to {recorder.path} ({recorder.rows} rows)"

    def record(self) -> str:
        """Start a recording, or stop the one running."""
        if self.recorder is not None:
            recorder, self.recorder = self.recorder, None
            try:
                recorder.stop()
            except RecordingError as error:
                return f"recording stopped, its end not written: {error}"
            if recorder.error is not None:
                return f"recording stopped after {recorder.rows} rows: {recorder.error}"
            return f"recorded {recorder.rows} rows to {recorder.path}"
        path, force = self._next_path()
        try:
            self.recorder = StateRecorder(self.controller, path, force=force)
        except RecordingError as error:
            return f"cannot record: {error}"
        return f"recording to {path}"

    def _next_path(self) -> tuple[Path, bool]:
        self._takes += 1
        if self._first is not None and self._takes == 1:
            return self._first, self._force
        if self._first is not None:
            stem, suffix, folder = self._first.stem, self._first.suffix, self._first.parent
        else:
            stamp = time.strftime("%Y%m%d-%H%M%S")
            stem, suffix, folder = f"{self.controller.puppet.name}-{stamp}", ".csv", Path()
        n = self._takes
        while (path := folder / f"{stem}-{n}{suffix}").exists():
            n += 1
        return path, False

    # ---- keyframes --------------------------------------------------------------------

    def keyframe_names(self) -> list[str]:
        try:
            return list(self.store.load())
        except DescriptionError:
            return []

    def save_keyframe(self, name: str | None = None) -> str:
        """Keep the commanded pose as `name` (default: the next free "key<N>")."""
        names = self.keyframe_names()
        if not name:
            n = len(names) + 1
            while f"key{n}" in names:
                n += 1
            name = f"key{n}"
        layout = self.controller.layout
        vector = servo_vector(layout, self.controller.state, "commanded")
        pose = {joint: float(vector[k]) for k, joint in enumerate(layout.joints)}
        try:
            self.store.save(name, pose)  # a name taken is refused: nothing is lost
        except DescriptionError as error:
            return f"cannot save keyframe: {error}"
        return f"saved keyframe {name!r} to {self.store.path}"

    def go_to(self, name: str) -> str:
        """Move to keyframe `name`: a ruckig move at the safe speed, planned around what
        a straight move would hit (a message that says so, or why it cannot)."""
        try:
            vector = self.store.vector(name)
        except DescriptionError as error:
            return f"cannot go there: {error}"
        start = servo_vector(self.controller.layout, self.controller.state, "commanded")
        goal = np.where(np.isfinite(vector), vector, start)
        planner = self.move_planner()
        hit = planner.collision_on_the_way(start, goal)
        if hit is None:
            self.controller.play(Trajectory.single(vector))
            return f"going to keyframe {name!r}"
        around = f"{hit[1]} would hit {hit[0]} on the way"
        try:
            move = planner.to_pose(start, goal)
        except ik.PlanError as error:
            return f"cannot go to {name!r}: {around}, and no plan goes around: {error}"
        self.controller.play(move.trajectory)
        return f"going to keyframe {name!r} by a planned move ({around})"

    def move_planner(self) -> MovePlanner:
        """The session's MovePlanner (its own solver, set up as the puppet's), made at
        the first ask."""
        if self._planner is None:
            self._planner = MovePlanner(self.controller.puppet, 1.0 / self.controller.period)
        return self._planner

    # ---- by hand ----------------------------------------------------------------------

    @property
    def by_hand(self) -> bool:
        return bool(self.controller.state.by_hand)

    def joint_of(self, link: str) -> tuple[str, ...]:
        """The servo joint nearest upstream of `link` (the one a hand on it would turn
        first), as a by-hand choice; () if no servo joint moves it."""
        model = self.controller.model
        layout = self.controller.layout
        moving = [j for j in model.joint_names if j in layout.joints and model.moves(j, link)]
        depth = {j: sum(model.moves(k, model.child_link(j)) for k in moving) for j in moving}
        return (max(moving, key=depth.get),) if moving else ()

    def toggle_by_hand(self, link: str | None = None) -> str:
        """Release the by-hand joints (without any: the joint nearest `link`) to be moved
        by hand, or, when some are released, take them all back."""
        if self.controller.state.by_hand:
            self.controller.by_hand(())
            return "by hand: off, the joints are driven again"
        chosen = self.by_hand_joints or (self.joint_of(link) if link else ())
        if not chosen:
            return "by hand: no joints (select a link, or name joints as the session starts)"
        self.controller.by_hand(chosen)
        return f"by hand: {', '.join(chosen)} torque off; move them by hand"
