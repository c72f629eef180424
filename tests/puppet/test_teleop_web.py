"""`puppet teleop`'s web UI in a real headless Chromium, on the simulated bus.

The mouse drags the marionette's hand by its mesh (pixels projected from the
camera the browser reports); the controller's drag target must move, the
servos (read back through dynamixel-sdk, as state.measured is) must follow,
and the pinned feet hold within 2 mm. Then a link pinned with the panel's
button must hold while another is dragged.
"""

from __future__ import annotations

import io
import re
import time

import numpy as np
import pytest

import puppet
from puppet.app.teleop import Teleop, TeleopOptions
from puppet.control import commands as cmd
from puppet.performance.recording import read_recording
from puppet.ui.scene import load_geometry

from .browser import (
    VIEWPORT,
    Camera,
    free_port,
    launch_chromium,
    mouse_drag,
    require_chromium,
    wait_for,
)

HELD = 0.002  # m


@pytest.fixture(scope="module")
def web(tmp_path_factory):
    require_chromium()
    from playwright.sync_api import sync_playwright

    description = puppet.load("marionette")
    bus = puppet.sim_bus(description)  # the real-time clock, as `puppet teleop` runs it
    files = tmp_path_factory.mktemp("studio")
    options = TeleopOptions(
        http_port=free_port(), keyframes=files / "k.toml", record=None, by_hand=()
    )
    out = io.StringIO()
    chdir = pytest.MonkeyPatch.context()  # a take without a path is named in the cwd
    with chdir as patch, Teleop(description, "sim", options, bus=bus, out=out) as session:
        patch.chdir(files)
        assert f"on http://127.0.0.1:{options.http_port}" in out.getvalue()
        with sync_playwright() as pw:
            browser = launch_chromium(pw)
            page = browser.new_page(viewport=VIEWPORT)
            page.goto(session.web.url)
            server = session.web.server
            client = wait_for(
                lambda: next(iter(server.get_clients().values()), None), what="a client"
            )
            wait_for(lambda: client.camera.image_width > 0, what="the client's camera")
            page.get_by_text("Hz").first.wait_for(timeout=30_000)  # the panel is live
            time.sleep(1.0)  # the first frames under software rendering
            try:
                yield session, page, client, browser
            finally:
                browser.close()


def visual_centre(session, q, link: str) -> np.ndarray:
    """World position of the centre of the first visual primitive that a press on
    drags `link` by (m): the palm's, for a hand."""
    model = session.controller.model
    geometry = load_geometry(model.source)
    part = next(v for v in geometry.visuals if geometry.handle[v.link] == link)
    return (model.link_pose(q, part.link) @ part.origin)[:3, 3]


def links_at(session, q, *links: str) -> dict[str, np.ndarray]:
    model = session.controller.model
    return {link: model.link_pose(q, link)[:3, 3] for link in links}


def settle(session, seconds: float = 2.0):
    time.sleep(seconds)
    state = session.controller.state
    assert np.all(np.isfinite(state.measured[session.controller.layout.ik_coords]))
    return state


def drag_link(session, page, client, link: str, dx: float, dy: float) -> np.ndarray:
    """Drag `link` by its mesh dx, dy pixels; returns where its origin should go (m)."""
    state = session.controller.state
    centre = visual_centre(session, state.commanded, link)
    camera = Camera(client)
    start = camera.pixel(centre)
    origin = links_at(session, state.commanded, link)[link]
    expected = origin + camera.world_offset(centre, dx, dy) - centre
    mouse_drag(page, start, (start[0] + dx, start[1] + dy))
    return expected


def test_dragging_the_hand_with_the_mouse_moves_the_servos_and_the_feet_hold(web):
    session, page, client, _ = web
    controller = session.controller
    model = controller.model
    before = settle(session, 0.5)
    start = links_at(session, before.measured, "l_hand", "l_foot", "r_foot")
    expected = drag_link(session, page, client, "l_hand", 0, -70)
    state = wait_for(
        lambda: controller.state.dragging == "l_hand" and controller.state, what="the drag"
    )
    target = np.asarray(state.drag_target)
    assert np.linalg.norm(target - start["l_hand"]) > 0.01  # the target moved
    assert np.linalg.norm(target - expected) < 0.006  # to where the pointer went
    after = settle(session)
    now = links_at(session, after.measured, "l_hand", "l_foot", "r_foot")
    moved = now["l_hand"] - start["l_hand"]
    assert np.linalg.norm(moved) > 0.01
    assert moved @ (target - start["l_hand"]) > 0  # toward the target
    for foot in ("l_foot", "r_foot"):
        assert np.linalg.norm(now[foot] - start[foot]) < HELD, foot
    assert session.web.selected == "l_hand"  # the press selected it: no click first
    assert not after.faults and after.error is None
    assert model.link_names  # the model is the puppet's


def click_link(session, page, client, link: str) -> None:
    """Select `link` by a click on its mesh."""
    state = settle(session, 0.5)
    page.mouse.click(*Camera(client).pixel(visual_centre(session, state.commanded, link)))
    wait_for(lambda: session.web.selected == link, what=f"{link} selected by a click")


def test_a_link_pinned_with_the_button_holds_while_another_is_dragged(web):
    session, page, client, _ = web
    controller = session.controller
    click_link(session, page, client, "r_hand")
    page.get_by_role("button", name="Pin / unpin (P)").click()
    wait_for(lambda: "r_hand" in controller.state.pins, what="r_hand pinned")
    held = links_at(session, settle(session, 0.5).measured, "r_hand")["r_hand"]
    drag_link(session, page, client, "l_hand", 60, 40)
    wait_for(lambda: controller.state.dragging == "l_hand", what="the drag")
    after = settle(session)
    now = links_at(session, after.measured, "r_hand")["r_hand"]
    assert np.linalg.norm(now - held) < HELD
    assert session.web.selected == "l_hand"


def choose(page, label: str, option: str) -> None:
    """Pick `option` in the panel's dropdown `label`, as a hand with a mouse would."""
    page.get_by_label(label, exact=True).click()
    page.get_by_role("option", name=option, exact=True).click()


def test_the_pin_axes_dropdown_pins_on_z_and_repins_a_pinned_link(web):
    session, page, client, _ = web
    controller = session.controller
    click_link(session, page, client, "r_hand")
    if "r_hand" in controller.state.pins:  # an earlier test's pin
        page.get_by_role("button", name="Pin / unpin (P)").click()
        wait_for(lambda: "r_hand" not in controller.state.pins, what="r_hand unpinned")
    choose(page, "Pin axes", "z")
    page.get_by_role("button", name="Pin / unpin (P)").click()
    wait_for(lambda: controller.state.pin_axes.get("r_hand") == "z", what="r_hand pinned on z")
    page.get_by_text("r_hand (z)").first.wait_for(timeout=10_000)  # the panel lists it so
    choose(page, "Pin axes", "xy")  # a pinned link takes the new axes at once
    wait_for(lambda: controller.state.pin_axes.get("r_hand") == "xy", what="re-pinned on xy")
    page.get_by_role("button", name="Pin / unpin (P)").click()
    wait_for(lambda: "r_hand" not in controller.state.pins, what="unpinned")
    choose(page, "Pin axes", "pose")


def test_e_stop_button_cuts_torque_and_resume_brings_it_back(web):
    session, page, _, _ = web
    controller = session.controller
    page.get_by_role("button", name="E-STOP").click()
    wait_for(lambda: controller.state.estopped, what="the e-stop")
    bus = session.bus
    wait_for(
        lambda: all(s.control_table["torque_enable"].value == 0 for s in bus.servos),
        what="torque off",
    )
    page.get_by_role("button", name="Resume").click()
    wait_for(lambda: controller.state.torque and not controller.state.estopped, what="resume")


def test_a_second_tab_sees_the_same_puppet_and_drags_it_too(web):
    session, page, client, browser = web
    controller = session.controller
    second = browser.new_page(viewport=VIEWPORT)
    second.goto(session.web.url)
    server = session.web.server
    wait_for(lambda: len(server.get_clients()) == 2, what="two clients")
    other = next(c for c in server.get_clients().values() if c.client_id != client.client_id)
    wait_for(lambda: other.camera.image_width > 0, what="the second tab's camera")
    second.get_by_text("Hz").first.wait_for(timeout=30_000)
    time.sleep(1.0)
    before = links_at(session, controller.state.commanded, "l_hand")["l_hand"]
    expected = drag_link(session, second, other, "l_hand", -50, 0)
    state = wait_for(
        lambda: controller.state.dragging == "l_hand" and controller.state,
        what="the drag from the second tab",
    )
    target = np.asarray(state.drag_target)
    assert np.linalg.norm(target - before) > 0.005
    assert np.linalg.norm(target - expected) < 0.006
    second.close()


def test_record_button_and_hotkey_keyframes_and_by_hand_from_the_panel(web):
    session, page, _, _ = web
    controller, studio = session.controller, session.studio
    page.get_by_role("button", name="Record (R)").click()
    path = wait_for(lambda: studio.recording, what="recording from the button")
    wait_for(lambda: studio.recorder.rows > 30, what="rows")
    page.keyboard.press("r")  # the hotkey (R, no modifier) stops it
    wait_for(lambda: studio.recording is None, what="recording stopped by the hotkey")
    assert len(read_recording(path).times) > 30
    label = page.get_by_text("Keyframe name", exact=True).first  # viser's label has no input id
    name = label.locator("xpath=ancestor::div[.//input][1]").locator("input").first
    name.fill("from_web")
    name.press("Enter")
    page.get_by_role("button", name="Save keyframe").click()
    wait_for(lambda: "from_web" in studio.keyframe_names(), what="the keyframe saved")
    controller.set_joint("head_pan", 0.5)
    wait_for(lambda: controller.state.jog is None, what="the jog")
    page.get_by_role("button", name="Go to keyframe").click()
    i = controller.model.joint_index("head_pan")
    saved = studio.store.get("from_web")["head_pan"]
    wait_for(lambda: abs(controller.state.commanded[i] - saved) < 1e-4, what="back at it")
    # The panel says the move is on only while it is.
    page.get_by_text("at keyframe 'from_web'").first.wait_for(timeout=10_000)
    assert not page.get_by_text("going to keyframe").count()
    page.get_by_text("By hand", exact=True).click()
    wait_for(lambda: controller.state.by_hand, what="by hand from the checkbox")
    joint = controller.state.by_hand[0]
    assert controller.model.moves(joint, session.web.selected)
    servo = session.bus.servo(controller.puppet.servo(joint).id)
    wait_for(lambda: servo.control_table["torque_enable"].value == 0, what="its torque off")
    page.get_by_text("By hand", exact=True).click()
    wait_for(lambda: not controller.state.by_hand, what="by hand off")


def violet_pixels(page) -> np.ndarray:
    """(n, 2) pixel coordinates (x, y) drawn in the contact colour's hue: blue above
    red, red above green (the gizmo's pink has red above blue, its blue no red)."""
    from PIL import Image

    image = np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB"), float)
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    ys, xs = np.nonzero((b > r + 15) & (r > g + 25))  # lit, it draws as (133, 77, 171)
    return np.column_stack((xs, ys))


def largest_box_centre(session, q, link: str) -> np.ndarray:
    """World centre (m) of the largest box `link` draws."""
    model = session.controller.model
    boxes = [v for v in load_geometry(model.source).visuals if v.link == link and v.kind == "box"]
    box = max(boxes, key=lambda v: np.prod(v.size))
    return (model.link_pose(q, link) @ box.origin)[:3, 3]


def test_a_hand_held_off_its_shin_turns_violet_and_the_panel_lists_the_pair(web):
    """The hand is sent into the middle of its shin (the mouse drag is tested above);
    the guard holds it off, and in the browser both links of the pair turn the
    contact colour (the shin is in view; the gizmo on the selected hand hides the
    palm) and the panel lists the pair with its distance. Home ends it."""
    session, page, client, _ = web
    controller = session.controller
    model = controller.model
    for link in set(controller.state.pins) - {"l_foot", "r_foot"}:
        controller.post(cmd.Unpin(link))  # as a fresh session: the feet pinned, at home
    controller.post(cmd.Home())
    home = controller.puppet.home
    wait_for(lambda: np.max(np.abs(controller.state.commanded - home)) < 1e-3, what="home")
    state = settle(session, 0.5)
    assert len(violet_pixels(page)) < 20
    kin = model.kinematics(state.commanded)
    shin = next(s for s in model.shapes if s.link == "l_shin" and s.kind == "box")
    controller.post(cmd.Drag.of("l_hand", (kin.pose("l_shin") @ shin.origin)[:3, 3]))
    # On its way the hand is held off the thigh and pelvis first (about 0.1 s, then
    # 0.5 s to the shin on the virtual clock): wait for the shin itself, not any pair.
    seen: set = set()

    def on_the_shin() -> bool:
        pairs = {(c.link_a, c.link_b) for c in controller.state.contacts}
        seen.update(pairs)
        return ("l_palm", "l_shin") in pairs

    try:
        wait_for(on_the_shin, what="l_palm–l_shin among the pairs held")
    except AssertionError as error:
        raise AssertionError(f"{error}; the pairs held meanwhile: {sorted(seen)}") from None
    text = page.get_by_text(re.compile(r"l_palm–l_shin \d+\.\d mm"))
    text.first.wait_for(timeout=10_000)
    time.sleep(0.3)  # the scene's next frame
    violet = violet_pixels(page)
    assert len(violet) > 400  # the shin and palm: about 1,700 pixels here
    # Where the shin is drawn: the nearest violet pixel to its box's centre is close
    # (the hand pressing on it, or the gizmo on the hand, may hide the centre).
    shin_box = largest_box_centre(session, controller.state.commanded, "l_shin")
    centre = np.array(Camera(client).pixel(shin_box))
    assert np.min(np.linalg.norm(violet - centre, axis=1)) < 15
    controller.post(cmd.Home())
    wait_for(lambda: not controller.state.contacts, what="the contact to end")
    wait_for(lambda: not controller.state.homing, what="home")


def test_a_box_just_clicked_is_not_put_back_by_a_state_from_before_the_click(web):
    """The panel mirrors the state onto its boxes, and a click's command reaches the
    state a tick later: a refresh in between, from the state before the click,
    must not put the old value back (a second click would then land on a box
    showing the opposite of the state, and undo nothing)."""
    session, page, _, _ = web
    controller, panel = session.controller, session.web.panel
    assert not controller.state.by_hand
    before = controller.state
    page.get_by_text("By hand", exact=True).click()
    wait_for(lambda: panel._by_hand.value, what="the click on the server")
    panel.show(before)  # a refresh that raced the click
    assert panel._by_hand.value
    wait_for(lambda: controller.state.by_hand, what="by hand on")
    page.get_by_text("By hand", exact=True).click()
    wait_for(lambda: not controller.state.by_hand, what="by hand off")
    box = page.get_by_role("checkbox", name="By hand")
    wait_for(lambda: not box.is_checked(), what="the box unchecked in the browser")


def test_the_gizmo_follows_the_link_a_mouse_drag_moves(web):
    """Selected r_hand, then l_hand pressed and moved: mid-drag the gizmo is on l_hand
    (it used to wait at r_hand until the button was let go, then jump)."""
    session, page, client, _ = web
    controller, model = session.controller, session.controller.model
    state = settle(session, 0.5)
    camera = Camera(client)
    page.mouse.click(*camera.pixel(visual_centre(session, state.commanded, "r_hand")))
    wait_for(lambda: session.web.selected == "r_hand", what="r_hand selected by a click")
    start = camera.pixel(visual_centre(session, state.commanded, "l_hand"))
    page.mouse.move(*start)
    page.mouse.down()
    try:
        for k in range(1, 16):
            page.mouse.move(start[0], start[1] - 3 * k)
            time.sleep(0.04)
        wait_for(lambda: controller.state.dragging == "l_hand", what="the drag")
        time.sleep(0.3)  # the scene's redraws
        hand = model.link_pose(controller.state.commanded, "l_hand")[:3, 3]
        gizmo = np.asarray(session.web.gizmo.position)
    finally:
        page.mouse.up()
    assert np.linalg.norm(gizmo - hand) < 0.01


def test_while_e_stopped_a_drag_is_refused_and_the_panel_says_so(web):
    session, page, client, _ = web
    controller = session.controller
    controller.post(cmd.Release())
    wait_for(lambda: controller.state.dragging is None, what="no drag")
    page.get_by_role("button", name="E-STOP").click()
    wait_for(lambda: controller.state.estopped, what="the e-stop")
    drag_link(session, page, client, "l_hand", 0, -60)
    page.get_by_text("drag refused").first.wait_for(timeout=10_000)
    time.sleep(0.3)
    assert controller.state.dragging is None  # nothing waits to be dropped at resume
    page.get_by_role("button", name="Resume").click()
    wait_for(lambda: controller.state.torque and not controller.state.estopped, what="resume")


def drawn(page) -> np.ndarray:
    """The page as an RGB array (float)."""
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB"), float)


def test_background_drags_turn_the_camera_and_nothing_on_empty_space_raises(web, capfd):
    """A left-drag on empty space orbits (as in any viser app), measured on the camera
    the browser reports and on a screenshot; presses and clicks on empty space log
    no traceback (they did: a TypeError from a batch hit with no instance under it,
    and the camera stayed put). Last in this file: it turns the view."""
    session, page, client, _ = web
    controller = session.controller
    settle(session, 0.5)
    capfd.readouterr()
    selected, before = session.web.selected, np.asarray(client.camera.position)
    image = drawn(page)
    width = VIEWPORT["width"] - 400  # left of the panel
    empty = [(60, 60), (60, VIEWPORT["height"] - 60), (width, 60), (width, VIEWPORT["height"] - 60)]
    for x, y in empty:
        page.mouse.click(x, y)
        time.sleep(0.15)
    for x, y in empty[:2]:
        mouse_drag(page, (x, y), (x + 160, y + 30))
        time.sleep(0.5)
    after = np.asarray(client.camera.position)
    assert np.linalg.norm(after - before) > 0.05  # m: the camera turned
    changed = np.mean(np.abs(drawn(page) - image).max(axis=2) > 30)
    assert changed > 0.01  # the puppet is drawn elsewhere on the page
    assert session.web.selected == selected  # a click on nothing selects nothing
    assert controller.state.dragging is None
    out = capfd.readouterr()
    assert "Traceback" not in out.out + out.err
    assert "Error" not in out.out + out.err
