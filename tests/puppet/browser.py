"""A real headless Chromium (Debian's, driven by Playwright) against a teleop session.

CHROMIUM is /usr/bin/chromium, installed by .ci/run; Playwright downloads no
browser. Without it the browser tests skip, except in CI (CI=true), where they
fail: CI must run them.
"""

from __future__ import annotations

import contextlib
import io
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


@contextlib.contextmanager
def browser_on(description, folder, bus=None):
    """`puppet teleop` (web) on `description` over its simulated bus (or `bus`), real
    clock, and a headless Chromium on its page once the panel is live: (session,
    page, client)."""
    from playwright.sync_api import sync_playwright

    from puppet import sim_bus
    from puppet.app.teleop import Teleop, TeleopOptions

    require_chromium()
    options = TeleopOptions(http_port=free_port(), keyframes=folder / "k.toml", record=None)
    bus = sim_bus(description) if bus is None else bus
    teleop = Teleop(description, "sim", options, bus=bus, out=io.StringIO())
    with teleop as session, sync_playwright() as pw:
        browser = launch_chromium(pw)
        page = browser.new_page(viewport=VIEWPORT)
        page.goto(session.web.url)
        server = session.web.server
        client = wait_for(lambda: next(iter(server.get_clients().values()), None), what="a client")
        wait_for(lambda: client.camera.image_width > 0, what="the client's camera")
        page.get_by_text("Hz").first.wait_for(timeout=30_000)
        time.sleep(1.0)  # the first frames under software rendering
        try:
            yield session, page, client
        finally:
            browser.close()
