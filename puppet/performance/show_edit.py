"""ShowEditor: a show being edited (the web timeline's model, kept apart from its widgets).

Every edit (add, move, delete a cue) keeps the cues before it for undo, and
renders the show again: `recording` is the rendered show, or None while an edit
leaves it unplayable, with `problem` saying why (a cue out of reach or too soon,
in the renderer's words). The edits live in the session, so a browser reload
shows them as they are; `save` writes the show through a temporary file
(puppet.performance.show.save_show), and `dirty` tells whether there is anything to save.
Cue poses are cached by the cues before them, so that moving a cue in time does
not solve its IK again.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import replace
from time import monotonic

import numpy as np

from ..control.trajectory import Trajectory
from ..description import Puppet
from .keyframes import KeyframeStore
from .recording import Recording
from .show import Cue, Show, ShowError, check_show, save_show
from .show_render import ShowRenderer

MIN_GAP = 0.05  # s between two cues
UNDO_DEPTH = 100
DRAG_S = 1.0  # s: moves of one cue closer together than this are one drag


class ShowEditor:
    """Edits `show` of `puppet` (module docstring); `changed` is called after each edit."""

    def __init__(
        self,
        show: Show,
        puppet: Puppet,
        store: KeyframeStore,
        rate_hz: float = 100.0,
        changed: Callable[[], None] = lambda: None,
    ) -> None:
        check_show(show, puppet, set(store.load()))
        self.show, self.puppet, self.store, self.rate_hz = show, puppet, store, rate_hz
        self.changed = changed
        self.lock = threading.RLock()
        self._undo: list[tuple[Cue, ...]] = []
        self._saved = show.cues
        self.recording: Recording | None = None
        self.problem: str | None = None
        self._solved: dict = {}
        self._moving: tuple[int, float] | None = None  # the cue being dragged, and when
        self._render()

    @property
    def cues(self) -> tuple[Cue, ...]:
        return self.show.cues

    @property
    def dirty(self) -> bool:
        """Whether the cues differ from the file's."""
        return self.show.cues != self._saved

    @property
    def length(self) -> float:
        return self.show.length

    def trajectory(self) -> Trajectory | None:
        """The rendered show as a Trajectory (servo vectors), None while unplayable."""
        recording = self.recording
        return None if recording is None else Trajectory(recording.times, recording.angles)

    def pose_at(self, t: float) -> np.ndarray | None:
        """The servo vector (rad) of the rendered show at t (s)."""
        trajectory = self.trajectory()
        return None if trajectory is None else trajectory.sample(min(max(t, 0.0), self.length))

    # ---- edits ---------------------------------------------------------------------

    def add(self, cue: Cue) -> int:
        """Add `cue` (its time clamped into the show, at least MIN_GAP from the others);
        its index in time order."""
        with self.lock:
            time = self._free_time(min(max(cue.time, 0.0), self.length), None)
            cue = replace(cue, time=time)
            self._edit(self.cues + (cue,))
            return self.cues.index(cue)

    def move(self, index: int, time: float) -> None:
        """Move cue `index` to `time` (s), kept between its neighbours (MIN_GAP away).
        The moves of one cue less than DRAG_S apart (a handle dragged) are one edit."""
        with self.lock:
            cues = list(self.cues)
            low = cues[index - 1].time + MIN_GAP if index > 0 else 0.0
            high = cues[index + 1].time - MIN_GAP if index + 1 < len(cues) else self.length
            cues[index] = replace(cues[index], time=round(min(max(time, low), high), 3))
            if cues[index] == self.cues[index]:
                return
            now = monotonic()
            if (
                self._moving is not None
                and self._moving[0] == index
                and now - self._moving[1] < DRAG_S
            ):
                self.show = self.show.with_cues(tuple(cues))  # the same drag: one undo for all
                self._render()
                self.changed()
            else:
                self._edit(tuple(cues))
            self._moving = (index, now)

    def delete(self, index: int) -> None:
        with self.lock:
            cues = list(self.cues)
            del cues[index]
            self._edit(tuple(cues))

    def undo(self) -> bool:
        """Back to the cues before the last edit; False if there is none."""
        with self.lock:
            if not self._undo:
                return False
            self.show = self.show.with_cues(self._undo.pop())
            self._render()
        self.changed()
        return True

    def save(self) -> str:
        """Write the show to its file; what was done, in words (ShowError if it cannot)."""
        with self.lock:
            path = save_show(self.show)
            self._saved = self.show.cues
        self.changed()
        return f"saved {path.name} ({len(self.cues)} cues)"

    def _edit(self, cues: tuple[Cue, ...]) -> None:
        self._moving = None
        self._undo.append(self.cues)
        del self._undo[:-UNDO_DEPTH]
        self.show = self.show.with_cues(cues)
        self._render()
        self.changed()

    def _free_time(self, time: float, skip: int | None) -> float:
        """`time`, or the nearest time at least MIN_GAP from every other cue."""
        others = [c.time for k, c in enumerate(self.cues) if k != skip]
        candidates = [time] + [t + d for t in others for d in (-MIN_GAP, MIN_GAP)]
        free = [
            c for c in candidates
            if 0 <= c <= self.length and all(abs(c - t) >= MIN_GAP - 1e-9 for t in others)
        ]  # fmt: skip
        if not free:
            raise ShowError(f"no room for another cue near {time:.2f} s")
        return round(min(free, key=lambda c: abs(c - time)), 3)

    def _render(self) -> None:
        try:
            renderer = ShowRenderer(self.show, self.puppet, self.store, self.rate_hz, self._solved)
            self.recording, self.problem = renderer.render(), None
        except ShowError as error:
            self.recording, self.problem = None, str(error).removeprefix(f"{self.show.path}: ")
