"""The web UI's show timeline (`puppet teleop --show SHOW`): a panel floating under the
3-D view with the audio's waveform, the cues as markers, a playhead, and the
show's editing (puppet.performance.show_edit.ShowEditor).

- The plot (uPlot) draws the waveform (its min and max over short spans), the
  cues as dots above it, the playhead as a dot below, and the loop region.
- "Playhead (s)" scrubs: the puppet goes to the show's pose there, as a move to
  one pose (ramp-in at the safe speed, never a lurch), and the browser plays a
  short snippet of the audio from there. "Play" plays from the playhead (the
  loop region again and again with "Loop"): the ramp-in to the pose there, then
  the motion clocked by the host and the audio in the browser from that time;
  "Pause" holds the pose.
- "Cues (s)" has one handle per cue: drag one to move that cue in time (it stays
  between its neighbours). "Add pose cue" adds a cue at the playhead with the
  commanded pose; "Add IK cue" one with the current drag (or the selected link
  where it is) and the pins; "Add keyframe cue" one with the keyframe chosen.
  "Delete cue" drops the cue chosen in "Cue", "Undo" undoes the last edit, and
  "Save show" writes the show file through a temporary one.
- The audio goes to the browser once, as an OGG data URI in an <audio> element
  (no script of ours runs there but the element's own start-and-stop handlers).
"""

from __future__ import annotations

import base64
import io
import threading
import time
from typing import TYPE_CHECKING

import numpy as np
from viser import uplot

from ..control import commands as cmd
from ..control.trajectory import Trajectory
from ..performance.audio import AudioClock, waveform
from ..performance.recorder import servo_vector
from ..performance.show import Cue, Drag
from ..performance.show_edit import ShowEditor

if TYPE_CHECKING:
    from .web import WebTeleop

BINS = 600  # waveform spans drawn
SNIPPET_S = 0.3  # s of audio a scrub plays
BROWSER_RATE = 22_050  # Hz of the audio sent to the browser (mono OGG)
FOLLOW_S = 0.1  # s between playhead updates while playing


class TimelineView:
    """The timeline panel for `editor`'s show in `ui` (module docstring)."""

    def __init__(self, ui: WebTeleop, editor: ShowEditor) -> None:
        self.ui, self.editor = ui, editor
        self.length = editor.length
        self._playing: threading.Event | None = None
        self._nonce = 0
        self._audio_uri = _audio_uri(editor.show.track) if editor.show.track else None
        gui = ui.server.gui
        self._gui = gui
        self.panel = gui.add_panel()
        self.tab = self.panel.add_tab(f"Show: {editor.show.path.name}")
        with self.tab:
            self._build(gui)
        self.panel.float(x=15, y=-15, width=720, height=520)
        editor.changed = self.refresh
        self.refresh()

    def _build(self, gui) -> None:
        times, low, high = (
            waveform(self.editor.show.track, BINS)
            if self.editor.show.track is not None
            else (np.linspace(0, self.length, BINS), np.zeros(BINS), np.zeros(BINS))
        )
        self._x, self._low, self._high = times, low, high
        dots = {"show": True, "size": 9}
        series = (
            uplot.Series(label="s"),
            uplot.Series(label="audio", stroke="#5b6b8c", width=1),
            uplot.Series(label="", stroke="#5b6b8c", width=1),
            uplot.Series(label="cues", stroke="#e8590c", width=0, points=dots),
            uplot.Series(label="playhead", stroke="#2f9e44", width=0, points=dots),
            uplot.Series(label="loop", stroke="#ae3ec9", width=3),
        )
        scales = {"x": uplot.Scale(time=False), "y": uplot.Scale(auto=False, range=(-1.3, 1.3))}
        self.plot = gui.add_uplot(
            self._data(0.0), series, scales=scales, aspect=4.5, title="audio, cues, playhead",
            legend=uplot.Legend(show=False),
        )  # fmt: skip
        length = self.length
        self.playhead = gui.add_slider("Playhead (s)", 0.0, length, 0.01, 0.0)
        self.playhead.on_update(lambda e: e.client and self.scrub(self.playhead.value))
        self.cue_slider = None  # made in refresh(), one handle per cue
        self.region = gui.add_multi_slider(
            "Loop region (s)", 0.0, length, 0.01, (0.0, length), min_range=0.2
        )
        self.region.on_update(lambda e: self._draw())
        self.loop = gui.add_checkbox("Loop", False)
        self._buttons(gui, "Playback", {"Play": self.play, "Pause": self.pause})
        self.cue_choice = gui.add_dropdown("Cue", ("none",), initial_value="none")
        self.cue_choice.on_update(lambda e: e.client and self._chosen())
        names = tuple(sorted(self.editor.store.load())) or ("none",)
        self.keyframe = gui.add_dropdown("Keyframe for a cue", names, initial_value=names[0])
        self.ease = gui.add_dropdown(
            "Ease", ("ease-in-out", "linear", "ease-in", "ease-out", "step"),
            initial_value="ease-in-out",
        )  # fmt: skip
        self._buttons(gui, "Add", {"Add pose cue": self.add_pose_cue,
                                   "Add IK cue": self.add_ik_cue,
                                   "Add keyframe cue": self.add_keyframe_cue})  # fmt: skip
        self._buttons(gui, "Edit", {"Delete cue": self.delete_cue, "Undo": self.undo,
                                    "Save show": self.save})  # fmt: skip
        self.status = gui.add_markdown("")
        self.audio = gui.add_html("")

    @staticmethod
    def _buttons(gui, label: str, actions: dict) -> None:
        """A row of buttons, each calling its action."""
        group = gui.add_button_group(label, tuple(actions))
        group.on_click(lambda event: actions[event.target.value]())

    def undo(self) -> None:
        if not self.editor.undo():
            self.say("nothing to undo")

    # ---- drawing --------------------------------------------------------------------

    def _data(self, playhead: float) -> tuple[np.ndarray, ...]:
        x = self._x
        cues = np.full(len(x), np.nan)
        for cue in self.editor.cues:
            cues[int(np.argmin(np.abs(x - cue.time)))] = 1.15
        head = np.full(len(x), np.nan)
        head[int(np.argmin(np.abs(x - playhead)))] = -1.15
        loop = np.full(len(x), np.nan)
        if hasattr(self, "region"):
            a, b = self.region.value
            loop[(x >= a) & (x <= b)] = -1.25
        return (x, self._high, self._low, cues, head, loop)

    def _draw(self) -> None:
        self.plot.data = self._data(float(self.playhead.value))

    def refresh(self) -> None:
        """Redraw after an edit: markers, the cue handles and list, the status."""
        editor = self.editor
        times = tuple(round(c.time, 2) for c in editor.cues)
        if self.cue_slider is None or len(self.cue_slider.value) != len(times):
            if self.cue_slider is not None:
                self.cue_slider.remove()
            self.cue_slider = None
            if times:
                with self.tab:  # in the timeline's tab, right under the playhead
                    self.cue_slider = self._gui.add_multi_slider(
                        "Cues (s)", 0.0, self.length, 0.01, times, order=self.playhead.order + 0.5
                    )
                self.cue_slider.on_update(lambda e: e.client and self._cue_moved())
        elif tuple(self.cue_slider.value) != times:
            self.cue_slider.value = times
        labels = tuple(_label(k, c) for k, c in enumerate(editor.cues)) or ("none",)
        self.cue_choice.options = labels
        if self.cue_choice.value not in labels:
            self.cue_choice.value = labels[0]
        state = "unsaved changes" if editor.dirty else "saved"
        problem = f"  \n**cannot play:** {editor.problem}" if editor.problem else ""
        self.status.content = f"{len(editor.cues)} cues, {state}{problem}"
        self._draw()

    def say(self, message: str) -> None:
        self.ui.panel.say(message)

    # ---- edits ----------------------------------------------------------------------

    def _cue_moved(self) -> None:
        values = tuple(self.cue_slider.value)
        cues = self.editor.cues
        if len(values) != len(cues):
            return
        moved = [
            k for k, (v, c) in enumerate(zip(values, cues, strict=True)) if abs(v - c.time) > 1e-6
        ]
        for k in moved[:1]:
            self.editor.move(k, float(values[k]))

    def _chosen(self) -> None:
        """A cue chosen in the list: the playhead goes to it."""
        index = self._choice()
        if index is not None:
            self.playhead.value = self.editor.cues[index].time
            self.scrub(self.editor.cues[index].time)

    def _choice(self) -> int | None:
        labels = self.cue_choice.options
        value = self.cue_choice.value
        if value == "none" or value not in labels:
            return None
        return labels.index(value)

    def _new_cue(self, **what) -> None:
        cue = Cue(float(self.playhead.value), ease=str(self.ease.value), **what)
        index = self.editor.add(cue)
        self.cue_choice.value = self.cue_choice.options[index]
        self.say(f"added {self.editor.cues[index].describe()}")

    def add_pose_cue(self) -> None:
        controller = self.ui.controller
        vector = servo_vector(controller.layout, controller.state, "commanded")
        pose = tuple(
            (j, round(float(a), 5)) for j, a in zip(controller.layout.joints, vector, strict=True)
        )
        self._new_cue(pose=pose)

    def add_ik_cue(self) -> None:
        state = self.ui.controller.state
        link = state.dragging or self.ui.selected
        if state.drag_target is not None and state.dragging:  # (3,) m, world: where it goes
            position = np.asarray(state.drag_target, float)
        else:
            position = self.ui.model.link_pose(state.commanded, link)[:3, 3]
        drag = Drag(link, tuple(round(float(v), 5) for v in position))
        self._new_cue(drag=drag, pins=tuple(p for p in state.pins if p != link))

    def add_keyframe_cue(self) -> None:
        name = str(self.keyframe.value)
        if name == "none":
            self.say("no keyframes yet: save one first")
            return
        self._new_cue(keyframe=name)

    def delete_cue(self) -> None:
        index = self._choice()
        if index is None:
            self.say("choose a cue to delete first")
            return
        described = self.editor.cues[index].describe()
        self.editor.delete(index)
        self.say(f"deleted {described}")

    def save(self) -> None:
        try:
            self.say(self.editor.save())
        except Exception as error:  # ShowError: the disk refused; the old file stays
            self.say(f"not saved: {error}")

    # ---- playback -------------------------------------------------------------------

    def scrub(self, t: float) -> None:
        """Go to the show's pose at t at the safe speed, and play a snippet from there."""
        self.pause(quiet=True)
        vector = self.editor.pose_at(t)
        if vector is None:
            self.say(f"cannot play: {self.editor.problem}")
        else:
            self.ui.post(cmd.Play(Trajectory.single(vector)))
        self._audio(t, min(t + SNIPPET_S, self.length))
        self._draw()

    def play(self) -> None:
        """Play from the playhead (module docstring)."""
        self.pause(quiet=True)
        trajectory = self.editor.trajectory()
        if trajectory is None:
            self.say(f"cannot play: {self.editor.problem}")
            return
        stop = threading.Event()
        self._playing = stop
        threading.Thread(target=self._run, args=(trajectory, stop), daemon=True).start()

    def pause(self, quiet: bool = False) -> None:
        if self._playing is not None:
            self._playing.set()
            self._playing = None
            self.ui.post(cmd.Hold())
            self.audio.content = ""
            if not quiet:
                self.say("paused")

    def _run(self, trajectory: Trajectory, stop: threading.Event) -> None:
        """Passes from the playhead (or over the loop region) until the end or a pause."""
        start = float(self.playhead.value)
        while not stop.is_set():
            end = self.length
            if self.loop.value:
                a, b = self.region.value
                start, end = (start, b) if a <= start < b else (a, b)
            self._pass(trajectory, start, end, stop)
            if not self.loop.value:
                break
            start = self.region.value[0]
        if not stop.is_set():
            self.audio.content = ""

    def _pass(self, trajectory: Trajectory, start: float, end: float, stop) -> None:
        """One pass from start to end (s of the show): ramp-in, then motion and audio."""
        times = trajectory.times
        inside = (times >= start - 1e-9) & (times <= end + 1e-9)
        part = Trajectory(times[inside] - times[inside][0], trajectory.vectors[inside])
        clock = AudioClock(None)
        controller = self.ui.controller
        before = controller.state.playback
        self.ui.post(cmd.Play(part, clock=clock.position))
        begun, shown = False, 0.0
        while not stop.wait(0.02):
            status = controller.state.playback
            if status is None or status is before:
                continue
            if status.phase == "playing" and not begun:
                clock.start(0.0)
                self._audio(start, end)
                begun = True
            if begun and time.monotonic() - shown >= FOLLOW_S:
                shown = time.monotonic()
                self.playhead.value = round(min(start + status.time, self.length), 2)
                self._draw()
            if not status.active:
                self.playhead.value = round(end, 2)
                return

    def _audio(self, start: float, end: float) -> None:
        """The browser plays the track from start to end (s)."""
        if self._audio_uri is None:
            return
        self._nonce += 1
        begin = f"this.dataset.go=1;this.currentTime={start:.3f};this.play()"
        self.audio.content = (
            f'<audio data-n="{self._nonce}" preload="auto" src="{self._audio_uri}" '
            f'oncanplay="if(!this.dataset.go){{{begin}}}" '
            f'ontimeupdate="if(this.currentTime>={end:.3f}){{this.pause()}}"></audio>'
        )


def _label(k: int, cue: Cue) -> str:
    return f"{k + 1}: {cue.describe().removeprefix('cue ')}"


def _audio_uri(track) -> str:
    """The track as a mono OGG Vorbis data URI for the browser."""
    import soundfile

    from ..performance.audio import Audio, resampled

    mono = Audio(track.path, track.mono()[:, None], track.rate)
    rate = min(track.rate, BROWSER_RATE)
    samples = mono.samples if rate == track.rate else resampled(mono, rate)
    buffer = io.BytesIO()
    soundfile.write(buffer, samples, rate, format="OGG", subtype="VORBIS")
    return "data:audio/ogg;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")
