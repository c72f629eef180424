"""Ctrl-C for the `puppet` command: never lost, and never inside an import.

Python raises KeyboardInterrupt wherever the main thread is when SIGINT comes.
Inside an import that breaks things that are not ours: an extension module's
initialisation fails with ImportError ("initialization failed"), a package is
left half made for the next import (numba's "failed to import"), once a
segfault. A library that catches BaseException (rtree does) swallows it, and a
finaliser prints it as "Exception ignored" and goes on.

on_sigint() therefore raises only where that is safe: while an import or a
finaliser (__del__) is running it records the interrupt and delivers it again
RETRY_S later (_thread.interrupt_main), until the main thread is out of it.
INTERRUPTED stays set once a Ctrl-C came, for the places that must not miss one
that a library swallowed. This module imports nothing heavy: the console script
installs it before the CLI's imports.
"""

from __future__ import annotations

import _thread
import signal
import threading
from types import FrameType

INTERRUPTED = threading.Event()  # a Ctrl-C came, even if a library swallowed it
RETRY_S = 0.05
_UNSAFE_FILES = ("<frozen importlib._bootstrap>", "<frozen importlib._bootstrap_external>")


def unsafe(frame: FrameType | None) -> bool:
    """Whether the main thread, at `frame`, is inside an import or a finaliser."""
    while frame is not None:
        code = frame.f_code
        if code.co_filename in _UNSAFE_FILES or code.co_name == "__del__":
            return True
        frame = frame.f_back
    return False


def on_sigint(signum: int, frame: FrameType | None) -> None:
    """The SIGINT handler: KeyboardInterrupt now, or as soon as it is safe."""
    INTERRUPTED.set()
    if unsafe(frame):
        later = threading.Timer(RETRY_S, _thread.interrupt_main)
        later.daemon = True
        later.start()
        return
    raise KeyboardInterrupt


def install() -> None:
    """Make on_sigint the SIGINT handler (from the main thread only)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, on_sigint)
