"""The web timeline (`puppet teleop --show`) in a real headless Chromium: the waveform
drawn, cues added and moved with the mouse, undo, save and reload, scrubbing, and
playback judged by what the simulated servos received."""

from __future__ import annotations

import contextlib
import io
import shutil
import time

import numpy as np
import pytest

import ik
import puppet
from puppet.performance.keyframes import KeyframeStore
from puppet.performance.show import load_show

from .browser import VIEWPORT, free_port, launch_chromium, require_chromium, wait_for
from .test_show import write_show


@pytest.fixture(scope="module")
def marionette():
    assert ik.kernel_ready(timeout=None)
    return puppet.load("marionette")


@contextlib.contextmanager
def timeline_on(description, folder):
    """teleop --show on a copy of the test show, and Chromium on its page: (session,
    page, show path)."""
    from playwright.sync_api import sync_playwright

    from puppet.app.teleop import Teleop, TeleopOptions

    require_chromium()
    path = write_show(folder)
    shutil.copy(KeyframeStore(description).shipped, folder / "k.toml")  # rest, wave_up ...
    options = TeleopOptions(http_port=free_port(), keyframes=folder / "k.toml", show=path)
    bus = puppet.sim_bus(description)
    teleop = Teleop(description, "sim", options, bus=bus, out=io.StringIO())
    with teleop as session, sync_playwright() as pw:
        browser = launch_chromium(pw)
        page = browser.new_page(viewport=VIEWPORT)
        page.goto(session.web.url)
        page.get_by_text("Hz").first.wait_for(timeout=30_000)
        page.get_by_text("Add pose cue").wait_for(timeout=30_000)
        time.sleep(1.0)
        try:
            yield session, page, path, bus
        finally:
            browser.close()


def received(servo) -> list:
    """The goals a served servo received, copied while the bus thread appends more."""
    while True:
        try:
            return list(servo.received)
        except RuntimeError:  # the deque grew during the copy
            continue


def ink(page) -> int:
    """Pixels of the waveform's colour in the timeline's plot."""
    return page.evaluate(
        """() => {
        const plot = [...document.querySelectorAll('.uplot')].find(
            p => p.textContent.includes("audio, cues"));
        const c = plot.querySelector('canvas');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let n = 0;
        const near = (v, c) => Math.abs(v - c) < 30;
        for (let i = 0; i < d.length; i += 4)
            if (near(d[i], 0x5b) && near(d[i+1], 0x6b) && near(d[i+2], 0x8c)) n++;
        return n;
    }"""
    )


def thumbs(page) -> int:
    """Handles of the cue slider (the first multi-slider: the loop region's is next)."""
    return page.locator(".multi-slider").first.locator(".multi-slider-thumb").count()


def test_the_timeline_edits_saves_and_survives_a_reload(marionette, tmp_path):
    with timeline_on(marionette, tmp_path) as (session, page, path, _):
        editor = session.web.timeline.editor
        wait_for(lambda: ink(page) > 500, what="the waveform drawn")
        assert thumbs(page) == 4
        # a cue at the playhead, from the pose
        session.web.timeline.playhead.value = 0.3
        page.get_by_role("button", name="Add pose cue").click()
        wait_for(lambda: len(editor.cues) == 5, what="the cue added")
        wait_for(lambda: thumbs(page) == 5, what="its handle")
        assert editor.cues[0].pose is not None and editor.cues[0].time == pytest.approx(0.3)
        assert editor.dirty and "unsaved changes" in page.content()
        # drag the handle of the cue at 1.7 s to the right with the mouse
        slider = page.locator(".multi-slider").first
        handle = slider.locator(".multi-slider-thumb").nth(2)
        box, track = handle.bounding_box(), slider.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        page.mouse.move(x, y)
        page.mouse.down()
        for k in range(1, 11):
            page.mouse.move(x + k * 0.01 * track["width"], y)
            time.sleep(0.03)
        page.mouse.up()
        wait_for(lambda: editor.cues[2].time > 1.75, what="the cue moved")
        moved = editor.cues[2].time
        assert 1.75 < moved < 2.6 - 0.05 + 1e-9  # kept before the next cue
        # undo takes the move back; the cue added stays
        page.get_by_role("button", name="Undo", exact=True).click()
        wait_for(lambda: editor.cues[2].time == pytest.approx(1.7), what="the undo")
        assert len(editor.cues) == 5
        # a reload shows the unsaved edits as they are
        page.reload()
        page.get_by_text("Add pose cue").wait_for(timeout=30_000)
        wait_for(lambda: thumbs(page) == 5, what="the handles after the reload")
        assert "unsaved changes" in page.content()
        page.get_by_role("button", name="Save show").click()
        wait_for(lambda: not editor.dirty, what="the save")
        saved = load_show(path)
        assert len(saved.cues) == 5 and saved.cues[0].pose is not None
        assert saved.cues[3].drag is not None and saved.cues[3].pins == ("l_foot", "r_foot")
        page.reload()
        page.get_by_text("Add pose cue").wait_for(timeout=30_000)
        wait_for(lambda: "5 cues, saved" in page.content(), what="the saved state shown")


def test_deleting_a_cue_and_an_impossible_edit_say_so(marionette, tmp_path):
    with timeline_on(marionette, tmp_path) as (session, page, path, _):
        timeline = session.web.timeline
        editor = timeline.editor
        timeline.cue_choice.value = timeline.cue_choice.options[1]
        page.get_by_role("button", name="Delete cue").click()
        wait_for(lambda: len(editor.cues) == 3, what="the delete")
        assert [c.keyframe for c in editor.cues if c.keyframe] == ["wave_up", "rest"]
        # the first cue moved too soon to be reached: shown, and not playable
        editor.move(0, 0.1)
        wait_for(lambda: "cannot play" in page.content(), what="the refusal shown")
        assert editor.recording is None and "earliest is" in editor.problem
        page.get_by_role("button", name="Undo", exact=True).click()
        wait_for(lambda: editor.recording is not None, what="playable again")
        assert path.read_text().count("[[cue]]") == 4  # nothing saved meanwhile


def test_play_moves_the_simulated_servos_with_the_show_and_audio_in_the_browser(
    marionette, tmp_path
):
    with timeline_on(marionette, tmp_path) as (session, page, _, bus):
        timeline = session.web.timeline
        jaw = bus.servo(next(s.id for s in marionette.servos if s.joint == "jaw"))
        shoulder = next(s for s in marionette.servos if s.joint == "l_shoulder_roll")
        arm = bus.servo(shoulder.id)
        for servo in (jaw, arm):
            servo.received.clear()
        page.get_by_role("button", name="Play", exact=True).click()
        audio = (
            "() => { const a = document.querySelector('audio');"
            " return a && !a.paused ? a.currentTime : 0; }"
        )
        wait_for(lambda: page.evaluate(audio) > 0.5, what="the browser playing the track")
        wait_for(lambda: timeline.playhead.value > 3.9, timeout=30, what="the show played")
        sent = np.array([shoulder.to_angle(g) for _, g in received(arm)])
        assert sent.max() > 1.4  # wave_up's 1.5 rad reached
        jaw_goals = np.array([g for _, g in received(jaw)], float)
        assert np.ptp(jaw_goals) > 100  # the jaw talked (ticks)
        # scrubbing: the puppet goes to the pose there at the safe speed, no lurch
        arm.received.clear()
        page.locator(".mantine-Slider-root:visible").first.click()  # the playhead: its middle
        wait_for(lambda: len(received(arm)) > 50, what="the scrub's move")
        steps = np.abs(np.diff([shoulder.to_angle(g) for _, g in received(arm)]))
        assert (
            steps.max() <= session.controller.layout.speed.max() * session.controller.period * 1.01
        )
