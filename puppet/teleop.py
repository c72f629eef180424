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
from typing import TextIO

from .controller import Controller
from .description import DescriptionError, Puppet
from .state import State
from .wiring import open_chain

UIS = ("web", "keyboard", "both")


@dataclass(frozen=True)
class TeleopOptions:
    """ui: "web", "keyboard" or "both"; host and http_port: where the web UI listens;
    rate: control loop rate (Hz)."""

    ui: str = "web"
    host: str = "127.0.0.1"
    http_port: int = 8080
    rate: float = 100.0

    def __post_init__(self) -> None:
        if self.ui not in UIS:
            raise DescriptionError(f"--ui must be one of {', '.join(UIS)}, not {self.ui!r}")
        if not (0 < self.rate <= 1000):
            raise DescriptionError(f"--rate {self.rate} is not within 0-1000 Hz")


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


def teleop(
    puppet: Puppet,
    port: str | None,
    options: TeleopOptions,
    stop: threading.Event,
    *,
    out: TextIO = sys.stdout,
    keyboard_fd: int | None = None,
) -> Controller:
    """Run until `stop` is set (or q in the keyboard UI); returns the stopped controller."""
    from .ui.web import check_http_port

    web_wanted = options.ui in ("web", "both")
    if web_wanted:
        check_http_port(options.host, options.http_port)  # before any servo moves
    chain, _ = open_chain(puppet, port, rate_hz=options.rate)
    controller = Controller(puppet, chain, rate_hz=options.rate)
    web = None
    try:
        controller.start()
        if web_wanted:
            from .ui.web import WebTeleop

            web = WebTeleop(controller, host=options.host, port=options.http_port)
            web.start()
            print(f"puppet teleop: {puppet.name} on {web.url}", file=out, flush=True)
        if options.ui == "web":
            _watch(controller, stop, FaultPrinter(out))
        else:
            from .ui.keyboard import KeyboardTeleop

            fd = sys.stdin.fileno() if keyboard_fd is None else keyboard_fd
            KeyboardTeleop(controller, fd, out, stop=stop).run()
    finally:
        controller.stop()
        chain.close()
        if web is not None:
            web.stop()
    return controller


def _watch(controller: Controller, stop: threading.Event, faults: FaultPrinter) -> None:
    while not stop.wait(0.2):
        faults(controller.state)
        if controller.error is not None:
            raise controller.error
