"""Servo health in a real headless Chromium: the temperatures plotted in the panel, and
a hardware error shown with what to do about it."""

from __future__ import annotations

import puppet
from puppet.control.wiring import sim_bus

from .browser import browser_on, wait_for


def test_the_panel_plots_temperatures_and_says_what_to_do_about_a_fault(tmp_path):
    marionette = puppet.load("marionette")
    bus = sim_bus(marionette)
    with browser_on(marionette, tmp_path, bus=bus) as (session, page, _):
        panel = session.web.panel
        page.get_by_text("Servos", exact=True).first.click()  # the folder opens
        wait_for(lambda: len(panel.temperatures.handle.data[0]) > 3, what="temperature samples")
        page.locator(".uplot").first.wait_for(timeout=30_000)  # the chart is drawn
        data = panel.temperatures.handle.data
        assert len(data) == len(marionette.servos) + 1 and data[0][-1] <= 0.0
        bus.servo(marionette.servo("head_pan").id).inject("overload")
        shown = page.get_by_text("relieve it, then reboot")
        shown.first.wait_for(timeout=30_000)
        assert "head_pan: overload" in panel.telemetry_text
