"""Recording a controller's states to CSV while it runs (format: puppet.performance.recording).

A StateRecorder subscribes to a Controller: each State becomes one row, the
commanded or the measured servo vector, time from the first row. The loop's
thread only queues the row; a writer thread writes it and flushes whenever it
has caught up (at least every recording.FLUSH_S), so a slow disk never delays
a tick, and a crash loses only the rows the writer had not reached (a tick or
two; the target is at most 100 ms).

A measured angle that is missing (a servo not answering, not read this tick)
keeps its last value; rows start once every servo has been read.
"""

from __future__ import annotations

import contextlib
import os
import queue
import threading
from collections.abc import Callable

import numpy as np

from ..control import commands as cmd
from ..control.joints import JointLayout
from ..control.state import State
from .recording import FLUSH_S, RecordingError, RecordingWriter

Unsubscribe = Callable[[], None]


def servo_vector(layout: JointLayout, state: State, source: str) -> np.ndarray:
    """The servo vector (rad, layout order) of a State: "commanded" or "measured"."""
    if source == "commanded":
        q, direct = state.commanded, state.direct_commanded
    else:
        q, direct = state.measured, state.direct_measured
    vector = layout.from_model(np.full(len(layout.joints), np.nan), q)
    for joint, angle in direct.items():
        vector[layout.slot(joint)] = angle
    return vector


def session_commands(controller) -> list[cmd.Command]:
    """What a re-solve must know of the session when a recording starts: the
    priority, every pin with the pose it holds (the description's default pins too:
    they were captured where the session began, not where the take does), and the
    drag."""
    state = controller.state
    held = controller.solver.pins
    defaults = set(controller.puppet.default_pins)
    out: list[cmd.Command] = [cmd.SetPriority(state.priority)]
    out += [cmd.Unpin(link) for link in sorted(defaults - set(state.pins))]
    for link in state.pins:
        view = held.get(link)
        target = None if view is None or view.target is None else view.target
        pose = None if target is None else tuple(map(tuple, target.tolist()))
        out.append(cmd.Pin(link, pose, "pose" if view is None else view.axes))
    if state.dragging is not None and state.drag_target is not None:
        out.append(cmd.Drag.of(state.dragging, state.drag_target))
    return out


class StateRecorder:
    """Writes `controller`'s states to a new CSV at `path` until stop().

    source: "commanded" (what the servos are told) or "measured" (what they read);
    force: overwrite an existing file; commands: keep the performer's commands too
    (recording.py). RecordingError at once if the file exists
    or cannot be written; `error` holds a write failure met later."""

    def __init__(
        self,
        controller,
        path: str | os.PathLike,
        *,
        source: str = "commanded",
        force: bool = False,
        commands: bool = True,
    ) -> None:
        self.layout: JointLayout = controller.layout
        self.source = source
        self.writer = RecordingWriter(
            path,
            controller.puppet.name,
            self.layout.joints,
            rate_hz=1.0 / controller.period,
            source=source,
            force=force,
        )
        self.path = self.writer.path
        self.error: RecordingError | None = None
        self._rows: queue.SimpleQueue[tuple[float, np.ndarray | cmd.Command] | None] = (
            queue.SimpleQueue()
        )
        self._last = np.full(len(self.layout.joints), np.nan)
        self._t0: float | None = None
        self._thread = threading.Thread(target=self._drain, name="puppet-recorder", daemon=True)
        self._thread.start()
        if commands:
            for command in session_commands(controller):
                self._rows.put((0.0, command))
        self._unsubscribe: Unsubscribe | None = controller.subscribe(self.record)
        self._unlisten: Unsubscribe | None = controller.on_command(self.keep) if commands else None

    @property
    def rows(self) -> int:
        return self.writer.rows

    @property
    def started(self) -> float:
        """Controller time (s) of the first row (its time 0); NaN before it."""
        return float("nan") if self._t0 is None else self._t0

    def record(self, state: State) -> None:
        """One state (the controller calls this after each tick)."""
        vector = servo_vector(self.layout, state, self.source)
        missing = ~np.isfinite(vector)
        if missing.any():
            vector = np.where(missing, self._last, vector)
        self._last = vector
        if not np.all(np.isfinite(vector)):
            return
        if self._t0 is None:
            self._t0 = state.time
        self._rows.put((state.time - self._t0, vector))

    def keep(self, now: float, command: cmd.Command) -> None:
        """One command as a tick takes it (the controller calls this)."""
        if isinstance(command, cmd.KEPT):
            if self._t0 is None:
                self._t0 = now  # the first row is this tick's
            self._rows.put((now - self._t0, command))

    def _drain(self) -> None:
        """Write queued rows; flush when FLUSH_S passes without one (a stalled loop)."""
        try:
            while True:
                try:
                    item = self._rows.get(timeout=FLUSH_S)
                except queue.Empty:
                    self.writer.flush()
                    continue
                if item is None:
                    return
                t, what = item
                if isinstance(what, np.ndarray):
                    self.writer.write(t, what)
                else:
                    self.writer.write_command(t, what)
                if self._rows.empty():  # caught up: to the OS now, one write per batch
                    self.writer.flush()
        except RecordingError as error:
            self.error = error
        except Exception as error:  # any other: said at once (UIs, stop), the rows kept
            self.error = RecordingError(
                f"{self.path}: writing stopped after {self.writer.rows} rows: "
                f"{type(error).__name__}: {error}"
            )
            with contextlib.suppress(RecordingError, OSError):
                self.writer.flush()

    def stop(self) -> None:
        """Stop recording; everything queued is written and the file closed."""
        if self._unsubscribe is not None:
            self._unsubscribe()
            self._unsubscribe = None
        if self._unlisten is not None:
            self._unlisten()
            self._unlisten = None
        self._rows.put(None)
        self._thread.join()
        self.writer.close()

    def __enter__(self) -> StateRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
