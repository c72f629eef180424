"""Make docs/teleop.png: the web UI in headless Chromium, mid-drag, on the simulated bus.

    python scripts/screenshot.py [-o docs/teleop.png]
    python scripts/screenshot.py --show marionette-hello -o docs/show.png

Starts `puppet teleop` in-process (marionette, simulated bus), drags the left hand
up and out of reach with the mouse, pins the right hand, opens the servo table,
and saves the page as the README shows it. With --show: the show's timeline,
played to its middle, instead of the drag.
"""

from __future__ import annotations

import argparse
import io
import socket
import time
from pathlib import Path

import puppet
from puppet.app.show_cli import show_path
from puppet.app.teleop import Teleop, TeleopOptions
from puppet.ui.camera import VIEWPORT, Camera, launch_chromium
from puppet.ui.scene import load_geometry


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, default=Path("docs/teleop.png"))
    parser.add_argument("--show", help="a show (file or bundled name) on the timeline")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    description = puppet.load("marionette")
    show = show_path(args.show) if args.show else None
    options = TeleopOptions(http_port=port, show=show)
    with (
        Teleop(description, "sim", options, out=io.StringIO()) as session,
        sync_playwright() as pw,
    ):
        browser = launch_chromium(pw)
        page = browser.new_page(viewport=VIEWPORT)
        page.goto(session.web.url)
        server = session.web.server
        while not server.get_clients():
            time.sleep(0.1)
        client = next(iter(server.get_clients().values()))
        while client.camera.image_width == 0:
            time.sleep(0.1)
        time.sleep(2.0)
        if show is not None:
            _played_halfway(session, page)
        else:
            _dragged(session, page, client)
        args.output.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(args.output))
        browser.close()
    print(f"wrote {args.output}")


def _played_halfway(session, page) -> None:
    timeline = session.web.timeline
    page.get_by_role("button", name="Play", exact=True).click()
    while timeline.playhead.value < 0.45 * timeline.length:
        time.sleep(0.02)
    page.get_by_role("button", name="Pause", exact=True).click()
    time.sleep(1.5)


def _dragged(session, page, client) -> None:
    controller, model = session.controller, session.controller.model
    controller.pin("r_hand")
    geometry = load_geometry(model.source)
    palm = next(v for v in geometry.visuals if geometry.handle[v.link] == "l_hand")
    q = controller.state.commanded
    x, y = Camera(client).pixel((model.link_pose(q, palm.link) @ palm.origin)[:3, 3])
    page.mouse.move(x, y)
    page.mouse.down()
    for k in range(1, 31):
        page.mouse.move(x + 3 * k, y - 4 * k)
        time.sleep(0.04)
    page.mouse.up()
    page.get_by_text("Servos").click()
    time.sleep(2.5)


if __name__ == "__main__":
    main()
