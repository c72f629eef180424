"""`puppet teleop`: the controller with the web UI, the keyboard UI, or both.

Starts the control loop, then the UIs on the same controller; prints the web
UI's address and, unless the keyboard UI owns the terminal, each fault as it
appears. Ctrl-C (or q in the keyboard UI) stops the loop with every servo
torque-off.
"""

from __future__ import annotations

import sys
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from ..control.controller import Controller
from ..control.state import State
from ..control.wiring import open_chain
from ..description import Puppet
from ..performance.recording import check_new
from ..performance.studio import Studio
from .common import UsageError

UIS = ("web", "keyboard", "both")


@dataclass(frozen=True)
class TeleopOptions:
    """ui: "web", "keyboard" or "both"; host and http_port: where the web UI listens;
    rate: control loop rate (Hz); record: a file to record to from the start (force:
    it may be overwritten); keyframes: the keyframe file (default beside the
    description); by_hand: joints released to be moved by hand from the start
    (and what the UIs' by-hand toggle releases); auto_reboot: puppet.control.auto_reboot;
    show: a show file to edit and play on the web UI's timeline."""

    ui: str = "web"
    host: str = "127.0.0.1"
    http_port: int = 8080
    rate: float = 100.0
    record: Path | None = None
    force: bool = False
    keyframes: Path | None = None
    by_hand: tuple[str, ...] = ()
    auto_reboot: bool = False
    show: Path | None = None

    def __post_init__(self) -> None:
        if self.ui not in UIS:
            raise UsageError(f"--ui must be one of {', '.join(UIS)}, not {self.ui!r}")
        if not (0 < self.rate <= 1000):
            raise UsageError(f"--rate {self.rate} is not within 0-1000 Hz")


class FaultPrinter:
    """Prints each fault once, when it appears, and when it clears."""

    def __init__(self, out: TextIO) -> None:
        self.out = out
        self.seen: set[tuple[str, str]] = set()

    def __call__(self, state: State) -> None:
        now = {(f.joint, f.what) for f in state.faults}
        for joint, what in sorted(now - self.seen):
            print(f"fault: {joint}: {what}", file=self.out, flush=True)
        for joint, what in sorted(self.seen - now):
            print(f"cleared: {joint}: {what}", file=self.out, flush=True)
        self.seen = now


class Teleop:
    """A teleop session: the controller on its chain, and the UIs the options ask for.

    bus: a sim.SimBus to use for port "sim" (tests read its servos back).
    Use as a context manager: leaving it stops the loop, torque off, and closes all.
    """

    def __init__(
        self,
        puppet: Puppet,
        port: str | None,
        options: TeleopOptions,
        *,
        out: TextIO = sys.stdout,
        bus=None,
    ) -> None:
        from ..ui.ports import check_http_port

        self.puppet, self.options, self.out = puppet, options, out
        self.web_wanted = options.ui in ("web", "both")
        if self.web_wanted:
            check_http_port(options.host, options.http_port)  # before any servo moves
        if options.record is not None:
            check_new(options.record, options.force)  # refused before any servo moves
        self.chain, self.bus = open_chain(puppet, port, rate_hz=options.rate, bus=bus)
        self.controller = Controller(
            puppet, self.chain, rate_hz=options.rate, realtime=True,
            auto_reboot=options.auto_reboot,
        )  # fmt: skip
        try:
            self.studio = Studio(
                self.controller,
                record_to=options.record,
                force=options.force,
                keyframes=options.keyframes,
                by_hand=options.by_hand,
            )
            self.show = None
            if options.show is not None:
                self.show = self._show_editor(options.show)
        except BaseException:  # a wrong --by-hand, keyframe or show file: the port is let go
            self.chain.close()
            raise
        self.web = None

    def _show_editor(self, path: Path):
        from ..performance.show import ShowError, load_show
        from ..performance.show_edit import ShowEditor

        show = load_show(path)
        if show.puppet not in (self.puppet.name, str(self.puppet.path)):
            raise ShowError(f"{path}: the show is for {show.puppet!r}, not {self.puppet.name!r}")
        return ShowEditor(show, self.puppet, self.studio.store, self.options.rate)

    def __enter__(self) -> Teleop:
        # The UIs share the interpreter with the loop: hand the GIL over every 0.2 ms
        # rather than every 5, so that a UI thread delays a tick by a fraction of one.
        sys.setswitchinterval(0.0002)
        try:
            self.controller.start()
            if self.options.record is not None:
                print(f"puppet teleop: {self.studio.record()}", file=self.out)
            if self.options.by_hand:
                print(f"puppet teleop: {self.studio.toggle_by_hand()}", file=self.out)
            if self.web_wanted:
                from ..ui.web import WebTeleop

                self.web = WebTeleop(
                    self.controller,
                    host=self.options.host,
                    port=self.options.http_port,
                    studio=self.studio,
                    show=self.show,
                )
                self.web.start()
                print(f"puppet teleop: {self.puppet.name} on {self.web.url}", file=self.out)
                self.out.flush()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        try:
            if self.studio.recording is not None:
                print(f"puppet teleop: {self.studio.record()}", file=self.out)
        finally:
            self._close_loop()

    def _close_loop(self) -> None:
        self.controller.stop()
        self.chain.close()
        if self.web is not None:
            self.web.stop()
            self.web = None

    def run(self, stop: threading.Event, keyboard_fd: int | None = None) -> None:
        """Until `stop` is set, or q in the keyboard UI. Faults are printed as they
        appear, unless the keyboard UI owns the terminal (it shows them itself)."""
        if self.options.ui == "web":
            printer = FaultPrinter(self.out)
            while not stop.wait(0.2):
                printer(self.controller.state)
                if self.controller.error is not None:
                    return
            return
        from ..ui.keyboard import KeyboardTeleop

        fd = sys.stdin.fileno() if keyboard_fd is None else keyboard_fd
        KeyboardTeleop(self.controller, fd, self.out, stop=stop, studio=self.studio).run()
