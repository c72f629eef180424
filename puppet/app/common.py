"""What every command of the CLI shares: the errors that are the user's (one line, exit
2), checked argument types, the console, loading a puppet and signals that stop.

UsageError is the one error that names a command-line flag; it is raised here, in
puppet.app, only: the layers below say what is wrong in their own terms.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import shutil
import signal
import threading
from collections.abc import Iterator

from rich.console import Console

import hw
import ik
import sim

from ..description import DescriptionError, Puppet, load
from ..performance.audio import AudioError
from ..performance.keyframes import KeyframeExists
from ..performance.playback import ExtraJoints
from ..performance.recording import FileExists, RecordingError
from ..ui.ports import HttpPortError
from . import interrupts


class UsageError(DescriptionError):
    """A command line that cannot work: the message names the flag."""


# The flag that gets past a library's refusal, added where the CLI reports it.
HINTS = (
    (FileExists, "give --force to overwrite it"),
    (KeyframeExists, "give --force to replace it"),
    (ExtraJoints, "give --ignore-extra to play the others"),
    (HttpPortError, "choose another port with --http-port"),
)


def user_message(error: BaseException) -> str:
    """The one line a user sees for `error`: its message, and the flag that helps."""
    for kind, hint in HINTS:
        if isinstance(error, kind):
            return f"{error} ({hint})"
    return str(error)


INTERRUPTED = interrupts.INTERRUPTED
USER_ERRORS = (
    DescriptionError,
    hw.BusError,
    hw.SpecError,
    sim.SimError,
    ik.ModelError,
    ik.SolverError,
    RecordingError,
    AudioError,
)
out = Console(highlight=False, width=shutil.get_terminal_size((120, 24)).columns)


def number(check, wanted: str):
    """An argparse type: a finite number for which `check(value)` holds; else the
    error says it must be `wanted` (e.g. "a number > 0")."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not (math.isfinite(value) and check(value)):
            raise argparse.ArgumentTypeError(f"{text} must be {wanted}")
        return value

    return parse


def joint_list(text: str) -> tuple[str, ...]:
    joints = tuple(j.strip() for j in text.split(",") if j.strip())
    if not joints:
        raise argparse.ArgumentTypeError(f"{text!r} names no joint (e.g. l_elbow,l_wrist)")
    return joints


def load_checked(name: str) -> Puppet:
    """load(), then honour a Ctrl-C that came while it ran: loading imports trimesh and
    rtree, and rtree catches BaseException, so the KeyboardInterrupt may not surface."""
    puppet = load(name)
    if INTERRUPTED.is_set():
        raise KeyboardInterrupt
    return puppet


@contextlib.contextmanager
def stop_on_signals() -> Iterator[threading.Event]:
    """SIGINT / SIGTERM set the event instead of raising (the main thread owns signals)."""
    stop = threading.Event()

    def on_signal(signum, frame) -> None:
        INTERRUPTED.set()
        stop.set()

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    if INTERRUPTED.is_set():  # one came before, and a library swallowed its KeyboardInterrupt
        stop.set()
    try:
        yield stop
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
