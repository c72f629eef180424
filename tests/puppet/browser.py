"""A real headless Chromium (Debian's, driven by Playwright) against a teleop session.

CHROMIUM is /usr/bin/chromium, installed by .ci/run; Playwright downloads no
browser. Without it the browser tests skip, except in CI (CI=true), where they
fail: CI must run them.
"""

from __future__ import annotations

import os
import socket
import time

import pytest

from puppet.ui.camera import CHROMIUM, VIEWPORT, Camera, launch_chromium  # noqa: F401


def require_chromium() -> None:
    if not os.path.exists(CHROMIUM):
        if os.environ.get("CI"):
            pytest.fail(f"CI needs Debian's chromium at {CHROMIUM} (.ci/run installs it)")
        pytest.skip(f"no chromium at {CHROMIUM}: apt-get install -y chromium")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(condition, timeout: float = 30.0, what: str = "condition"):
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def mouse_drag(page, start, end, steps: int = 25) -> None:
    """Press at `start` (pixels), move to `end` in `steps`, release; at a human pace,
    so that viser's throttled drag events see the motion."""
    page.mouse.move(*start)
    page.mouse.down()
    for k in range(1, steps + 1):
        t = k / steps
        page.mouse.move(start[0] + t * (end[0] - start[0]), start[1] + t * (end[1] - start[1]))
        time.sleep(0.04)
    time.sleep(0.2)
    page.mouse.up()
