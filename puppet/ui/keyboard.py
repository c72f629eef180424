"""The terminal UI: drag the selected link with the keyboard; works over SSH.

The terminal is put in cbreak mode (termios: keys arrive one by one, Ctrl-C
still signals) and prompt_toolkit's VT100 parser decodes them, escape
sequences included. The settings are restored on q, on Ctrl-C and on a crash.
Like the web UI it only posts commands and reads states.

Key map (ROS teleop_twist_keyboard's grid; world axes, one step per press):

    u  i  o       i / ,   +x / -x        t / b   +z / -z
    j  k  l       j / l   +y / -y        u o m . the diagonals in x and y
    m  ,  .       k       release the drag (the pose holds)

    Tab / Shift-Tab, 1-9, 0   select a link       + / -   double / halve the step
    p   pin or unpin it       a   pin it on the next axes (pose, position, z, xy,
                                  orientation: world)
    x   switch priority       h   home
    space   EMERGENCY STOP    r   resume                 q   quit
    R   record on / off       f   save a keyframe        g   go to the next keyframe
    y   by hand on / off (the --by-hand joints, else the joint nearest the link)
    s   style on / off (teleop --style, or the description's)
"""

from __future__ import annotations

import os
import select
import termios
import threading
import time
import tty
from typing import TextIO

import numpy as np
from prompt_toolkit.input.vt100_parser import Vt100Parser
from prompt_toolkit.key_binding import KeyPress
from prompt_toolkit.keys import Keys

from ..control.controller import Controller
from ..control.faults import remedy
from ..control.state import State, contact_text
from ..performance.studio import Studio, pin_text

MOVES = {
    "i": (1, 0, 0),
    ",": (-1, 0, 0),
    "j": (0, 1, 0),
    "l": (0, -1, 0),
    "u": (1, 1, 0),
    "o": (1, -1, 0),
    "m": (-1, 1, 0),
    ".": (-1, -1, 0),
    "t": (0, 0, 1),
    "b": (0, 0, -1),
}
STEP_RANGE = (0.0005, 0.1)  # m
BLOCKED = "\x1b[1;35mBLOCKED by contact\x1b[0m"  # bold magenta: the selected link
REDRAW_S = 0.1
HELP = (
    "i/, +-x  j/l +-y  t/b +-z  uom. diagonals  k release  Tab/S-Tab/1-9 link  "
    "+/- step  p pin  a pin axes  x priority  h home  SPACE estop  r resume  q quit  "
    "R record  f keyframe  g go to next  y by hand  s style"
)
WIDTH = 100  # columns, where the terminal does not say


def help_lines(width: int) -> list[str]:
    """HELP in lines of at most `width` columns, broken between its key groups (two
    spaces apart), never inside one: a terminal would break a word."""
    lines, line = [], ""
    for group in HELP.split("  "):
        candidate = f"{line}  {group}" if line else group
        if line and len(candidate) > width:
            lines.append(line)
            candidate = group
        line = candidate
    return lines + [line]


def movable_links(controller: Controller) -> list[str]:
    """Links that some joint moves (the root and what is bolted to it cannot be dragged)."""
    model = controller.model
    q = controller.state.commanded
    kin = model.kinematics(q)
    return [
        link for i, link in enumerate(model.link_names) if np.any(np.abs(kin.jacobian(i)) > 1e-12)
    ]


class KeyboardTeleop:
    """Reads keys from `fd` (a terminal), draws the status area on `out`."""

    def __init__(
        self,
        controller: Controller,
        fd: int,
        out: TextIO,
        *,
        stop: threading.Event | None = None,
        step: float = 0.005,
        studio: Studio | None = None,
    ) -> None:
        self.controller, self.fd, self.out = controller, fd, out
        self.studio = studio if studio is not None else Studio(controller)
        self._next_keyframe = 0
        self.stop = stop or threading.Event()
        self.links = movable_links(controller)
        self.index = next((k for k, n in enumerate(self.links) if n.endswith("hand")), 0)
        self.step = step
        self.target: np.ndarray | None = None
        self._posted_at = -2  # the state's tick when the last drag was posted
        self.message = ""
        self.style_on = controller.motion.style is not None  # the puppet's style, from the start
        self._keys: list[KeyPress] = []
        self._parser = Vt100Parser(self._keys.append)

    @property
    def selected(self) -> str:
        return self.links[self.index]

    def run(self) -> None:
        """Until q, or until `stop` is set (a signal): terminal restored either way."""
        saved = termios.tcgetattr(self.fd)
        try:
            tty.setcbreak(self.fd, termios.TCSANOW)
            self.out.write("\x1b[?25l")  # no cursor while the status is redrawn
            next_draw = 0.0
            while not self.stop.is_set():
                ready, _, _ = select.select([self.fd], [], [], REDRAW_S)
                if ready:
                    data = os.read(self.fd, 1024)
                    if not data:
                        break  # the terminal went away
                    self._parser.feed(data.decode("utf-8", "replace"))
                else:
                    self._parser.flush()  # a lone Esc, once nothing follows it
                while self._keys:
                    if not self.press(self._keys.pop(0)):
                        return
                if time.monotonic() >= next_draw:
                    next_draw = time.monotonic() + REDRAW_S
                    self.draw(self.controller.state)
        finally:
            termios.tcsetattr(self.fd, termios.TCSADRAIN, saved)
            self.out.write("\x1b[?25h\r\n")
            self.out.flush()

    # ---- keys -------------------------------------------------------------------------

    def press(self, key: KeyPress) -> bool:
        """Act on one key; False to quit."""
        name = key.key if isinstance(key.key, str) else key.key.value
        if name == "q":
            return False
        if key.key in (Keys.Tab, Keys.BackTab):
            self._select(self.index + (1 if key.key == Keys.Tab else -1))
        elif name.isdigit() and len(name) == 1:
            self._select((int(name) - 1) % 10)
        elif name in MOVES:
            self._move(np.array(MOVES[name], float))
        else:
            self._command(name)
        return True

    def _command(self, name: str) -> None:
        controller = self.controller
        if name in ("+", "="):
            self.step = min(self.step * 2, STEP_RANGE[1])
        elif name in ("-", "_"):
            self.step = max(self.step / 2, STEP_RANGE[0])
        elif name == " ":
            controller.estop()
            self.message = "EMERGENCY STOP: torque off (r resumes)"
        elif name == "r":
            controller.resume()
            self.message = "resume"
        elif name == "k":
            controller.release()
            self.target = None
        elif name == "p":
            link = self.selected
            pinned = link in controller.state.pins
            (controller.unpin if pinned else controller.pin)(link)
            self.message = f"{'unpinned' if pinned else 'pinned'} {link}"
        elif name == "a":
            self.message = self.studio.next_pin_axes(self.selected)
        elif name == "x":
            modes = ("drag_first", "pins_first")
            now = controller.state.priority
            controller.set_priority(modes[(modes.index(now) + 1) % 2])
        elif name == "h":
            controller.home()
            self.target = None
            self.message = "home"
        elif name == "s":
            self._toggle_style()
        else:
            self._studio_key(name)

    def _toggle_style(self) -> None:
        motion = self.controller.motion
        if motion.style is None:
            self.message = "no style: give puppet teleop --style FILE"
            return
        self.style_on = not self.style_on
        self.controller.set_style(self.style_on)
        self.message = f"style {'on' if self.style_on else 'off'}"

    def _studio_key(self, name: str) -> None:
        studio = self.studio
        if name == "R":
            self.message = studio.record()
        elif name == "f":
            self.message = studio.save_keyframe()
        elif name == "g":
            names = studio.keyframe_names()
            if not names:
                self.message = "no keyframes yet (f saves one)"
                return
            self._next_keyframe %= len(names)
            self.message = studio.go_to(names[self._next_keyframe])
            self._next_keyframe += 1
            self.target = None
        elif name == "y":
            self.message = studio.toggle_by_hand(self.selected)
            self.target = None

    def _select(self, index: int) -> None:
        if 0 <= index < len(self.links) or index in (-1, len(self.links)):
            self.index = index % len(self.links)
            self.target = None

    def _move(self, direction: np.ndarray) -> None:
        state = self.controller.state
        # Keys come faster than ticks (a burst, key repeat over SSH): until the loop has
        # taken our last drag, its state does not show it yet, and is no reason to start over.
        taken = state.tick >= self._posted_at + 2
        if self.target is None or (state.dragging != self.selected and taken):
            self.target = self.controller.model.link_pose(state.commanded, self.selected)[:3, 3]
        unit = direction / np.linalg.norm(direction)
        self.target = self.target + self.step * unit
        try:
            self.controller.drag(self.selected, self.target)
            self._posted_at = state.tick
        except ValueError as error:
            self.message = f"refused: {error}"

    # ---- the status area --------------------------------------------------------------

    def lines(self, state: State) -> list[str]:
        model = self.controller.model
        timing = state.timing
        rate = 1.0 / timing.period if timing.period > 0 else float("nan")
        link = self.selected
        here = model.link_pose(state.commanded, link)[:3, 3]
        target = self.target if state.dragging == link and self.target is not None else None
        error = "" if target is None else f"  error {1000 * np.linalg.norm(target - here):.1f} mm"
        pins = ", ".join(pin_text(state, p) for p in state.pins)
        faults = "; ".join(f"{f.joint}: {f.what}" for f in state.faults) or "none"
        if state.faults and remedy(state.faults[0].what):  # the first one's remedy, in brief
            faults += f" ({remedy(state.faults[0].what)})"
        touching = {name for c in state.contacts for name in (c.link_a, c.link_b)}
        torque = "on" if state.torque else "OFF"
        return [
            f"puppet teleop: {self.controller.puppet.name}   {rate:6.1f} Hz  "
            f"jitter {1000 * timing.jitter:.2f} ms  overruns {timing.overruns}",
            f"link [{self.index + 1}/{len(self.links)}] {link}  at {_xyz(here)}"
            + ("" if target is None else f"  target {_xyz(target)}")
            + error
            + (f"  {BLOCKED}" if any(model.same_body(link, t) for t in touching) else ""),
            f"step {1000 * self.step:.1f} mm   priority {state.priority}   torque {torque}"
            + ("   E-STOP" if state.estopped else "")
            + ("   homing" if state.homing else ""),
            f"pins: {pins or 'none'}"
            + (
                ""
                if state.balance is None
                else f"   CoM margin {1000 * state.balance.margin:.1f} mm"
            ),
            f"contacts: {contact_text(state.contacts) if state.contacts else 'none'}",
            self._style_line(state),
            f"faults: {faults}" + (f"   auto-reboot: {state.notes[-1]}" if state.notes else ""),
            _studio_line(self.studio, state),
            f"{self.message}",
            *help_lines(self._columns()),
        ]

    def _style_line(self, state: State) -> str:
        if self.controller.motion.style is None:
            return "style: none"
        if not self.style_on or state.style is None:
            return "style: off" if not self.style_on else "style: on"
        latent = ", ".join(f"{v:+.2f}" for v in state.style.latent)
        return f"style: on   latent ({latent})   log likelihood {state.style.likelihood:.1f}"

    def _columns(self) -> int:
        try:
            return os.get_terminal_size(self.fd).columns or WIDTH
        except OSError:  # not a terminal after all
            return WIDTH

    def draw(self, state: State) -> None:
        """Redraw the status area in place (home, each line cleared to its end)."""
        text = "".join(f"\x1b[K{line}\r\n" for line in self.lines(state))
        self.out.write("\x1b[H" + text + "\x1b[J")
        self.out.flush()


def _studio_line(studio: Studio, state: State) -> str:
    parts = [studio.recording_status()]
    if state.by_hand:
        parts.append(f"by hand: {', '.join(state.by_hand)}")
    if state.playback is not None and state.playback.active:
        parts.append(f"{state.playback.phase} {state.playback.time:.2f} s")
    return "   ".join(parts)


def _xyz(p) -> str:
    return "(" + ", ".join(f"{float(v):+.3f}" for v in p) + ")"
