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
_RETRY: list[threading.Timer] = []  # the one delivery put off, if any
_RETRY_LOCK = threading.Lock()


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
        with _RETRY_LOCK:
            if not _RETRY:  # one Ctrl-C is one KeyboardInterrupt, however often put off
                later = threading.Timer(RETRY_S, _deliver)
                later.daemon = True
                _RETRY.append(later)
                later.start()
        return
    honoured()
    raise KeyboardInterrupt


def _deliver() -> None:
    with _RETRY_LOCK:
        if not _RETRY:
            return  # honoured meanwhile
        _RETRY.clear()
    _thread.interrupt_main()


def honoured() -> None:
    """The interrupt is being acted on: no delivery put off is to come after it."""
    with _RETRY_LOCK:
        for later in _RETRY:
            later.cancel()
        _RETRY.clear()


def leaving() -> None:
    """The program is ending because of it: a further Ctrl-C would only cut that short."""
    honoured()
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def install() -> None:
    """Make on_sigint the SIGINT handler (from the main thread only)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, on_sigint)
