"""Achieved control-loop rate and jitter with the marionette's servos on the simulated bus.

    python bench/loop_rate.py [--seconds 5] [--baud 4000000] [--realtime] [--explain]
    python bench/loop_rate.py --ui [--seconds 10] [--rounds 2]

Runs puppet.Controller in its own thread at 100 Hz and at 200 Hz against the
in-process simulated bus on the real-time clock (17 IK servos + the jaw, drag of
l_hand with both feet pinned, a target circling at 0.5 Hz), and prints the
achieved rate, the median and 99th-percentile deviation of the tick period from
nominal, the overruns, and the median CPU time and wire time of one tick (the
reference: what the loop must fit into one period; on the real clock the loop
waits out the wire). --baud runs the bus at another speed (the XL330 takes up
to 4 Mbps).
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import math
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import puppet

STATE_EVERY = 20  # ticks over which every servo's telemetry is read once


def marionette(baudrate: int | None = None) -> puppet.Puppet:
    """The bundled marionette, on another bus speed if `baudrate` (bps) is given."""
    description = puppet.load("marionette")
    if baudrate is None:
        return description
    bus = dataclasses.replace(description.bus, baudrate=baudrate)
    return dataclasses.replace(description, bus=bus)


def run(
    rate_hz: float,
    seconds: float,
    baudrate: int | None = None,
    port: str = "sim",
    realtime: bool = False,
) -> dict[str, float]:
    """The loop on `port`: "sim" (the servos simulated in this process, their CPU
    time taken from the loop's) or a device path (`serve_sim` in another process).
    realtime: the loop thread on SCHED_FIFO, as `puppet teleop` asks for it."""
    description = marionette(baudrate)
    chain, _ = puppet.open_chain(description, port, rate_hz=rate_hz)
    controller = puppet.Controller(
        description, chain, rate_hz=rate_hz, state_every=STATE_EVERY, realtime=realtime
    )
    starts: list[float] = []
    cpu: list[float] = []  # the loop thread's CPU clock at each tick (subscribers run there)
    controller.subscribe(lambda state: (starts.append(state.time), cpu.append(time.thread_time())))
    ticks = _watch_ticks(controller)
    stolen = _steal_s()
    controller.start()
    centre = description.model.link_pose(controller.state.commanded, "l_hand")[:3, 3]
    _circle(controller, centre, seconds)
    overruns = controller.state.timing.overruns
    controller.stop()
    chain.close()
    loop_cpu = {"loop_cpu": statistics.median(np.diff(cpu[len(cpu) // 10 :]))}
    late = {"late": _overrun_ticks(ticks, 1.0 / rate_hz), "steal": _steal_s() - stolen}
    return _timing(starts, rate_hz, overruns) | loop_cpu | late | tick_cost(rate_hz, baudrate)


def _steal_s() -> float:
    """CPU time (s, all cores) the hypervisor has given other guests since boot: the
    steal column of /proc/stat (Linux; 0 elsewhere)."""
    try:
        with open("/proc/stat") as stat:
            fields = stat.readline().split()
    except OSError:
        return 0.0
    return int(fields[8]) / os.sysconf("SC_CLK_TCK") if len(fields) > 8 else 0.0


def _watch_ticks(controller: puppet.Controller) -> list[tuple[float, float, float, int]]:
    """Each tick's start (s, the controller's clock), wall and thread CPU time (s), and
    the overruns counted before it, from a wrapper around Controller.tick (it reads
    the loop's private overrun count: a state snapshot per tick would cost more)."""
    ticks: list[tuple[float, float, float, int]] = []
    tick, clock = controller.tick, controller.clock

    def watched():
        before, start, cpu = controller._clock.overruns, clock(), time.thread_time()
        try:
            return tick()
        finally:
            ticks.append((start, clock() - start, time.thread_time() - cpu, before))

    controller.tick = watched
    return ticks


def _overrun_ticks(ticks: list[tuple[float, float, float, int]], period: float) -> list[dict]:
    """The ticks that overran: how late each started (s past when the schedule had
    it due), its wall and CPU time (s). Wall well above CPU: the thread lost its
    core during the tick; a late start: it got the core back late after its
    sleep. The schedule is the controller's: it starts when the first tick ends,
    and after an overrun it starts again from the overrunning tick's end."""
    late = []
    due = ticks[0][0] + ticks[0][1] + period if ticks else 0.0
    for k in range(1, len(ticks) - 1):
        start, wall, cpu, before = ticks[k]
        overran = ticks[k + 1][3] > before
        if overran:
            late.append({"tick": k, "late_start": start - due, "wall": wall, "cpu": cpu})
        due = start + wall if overran else due + period
    return late


def serve_sim(baudrate: int | None) -> None:
    """The marionette's simulated servos on a pty until Ctrl-C or SIGTERM; the device
    path is the first line of stdout (as `puppet sim`, at any bus speed)."""
    from sim.port import serve_until_signalled

    bus = puppet.sim_bus(marionette(baudrate))
    serve_until_signalled(bus, "the marionette's servos on {path}")


@contextlib.contextmanager
def sim_process(baudrate: int | None):
    """`serve_sim` in a child process, on the other core; yields its device path."""
    command = [sys.executable, __file__, "--serve-sim"]
    if baudrate is not None:
        command += ["--baud", str(baudrate)]
    child = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    try:
        yield child.stdout.readline().strip()
    finally:
        child.terminate()
        child.wait(10)


def _timing(starts: list[float], rate_hz: float, overruns: int) -> dict[str, float]:
    periods = np.diff(np.array(starts))
    deviation = np.abs(periods - 1.0 / rate_hz)
    return {
        "rate": (len(starts) - 1) / (starts[-1] - starts[0]),
        "median_dev": float(np.median(deviation)),
        "p99_dev": float(np.percentile(deviation, 99)),
        "overruns": overruns,
    }


def run_teleop(seconds: float, with_ui: bool) -> dict[str, float]:
    """The 100 Hz teleop loop for `seconds`, with a browser dragging the hand (with_ui)
    or with the same drag posted directly (the reference)."""
    import io

    from puppet.app.teleop import Teleop, TeleopOptions

    description = puppet.load("marionette")
    # Without the UI: the same session with no web server (the keyboard UI is never run).
    options = TeleopOptions(ui="web" if with_ui else "keyboard", http_port=_free_port())
    with Teleop(description, "sim", options, out=io.StringIO()) as session:
        controller = session.controller
        starts: list[float] = []
        controller.subscribe(lambda state: starts.append(state.time))
        if with_ui:
            _browser_drags(session, seconds)
        else:
            centre = description.model.link_pose(controller.state.commanded, "l_hand")[:3, 3]
            _circle(controller, centre, seconds)
        overruns = controller.state.timing.overruns
    return _timing(starts[len(starts) // 10 :], 100.0, overruns)  # past the start-up


def _circle(controller, centre, seconds) -> None:
    begin = time.monotonic()
    while time.monotonic() - begin < seconds:
        phase = 2 * math.pi * 0.5 * (time.monotonic() - begin)
        controller.drag("l_hand", centre + 0.02 * np.array([0, math.cos(phase), math.sin(phase)]))
        time.sleep(0.05)  # about the browser's rate of drag events


def _browser_drags(session, seconds: float) -> None:
    from playwright.sync_api import sync_playwright

    from puppet.ui.camera import VIEWPORT, Camera, launch_chromium
    from puppet.ui.scene import load_geometry

    with sync_playwright() as pw:
        browser = launch_chromium(pw)
        page = browser.new_page(viewport=VIEWPORT)
        page.goto(session.web.url)
        server = session.web.server
        while not server.get_clients() or not _camera_ready(server):
            time.sleep(0.1)
        time.sleep(1.0)
        client = next(iter(server.get_clients().values()))
        model = session.controller.model
        geometry = load_geometry(model.source)
        palm = next(v for v in geometry.visuals if geometry.handle[v.link] == "l_hand")
        q = session.controller.state.commanded
        x, y = Camera(client).pixel((model.link_pose(q, palm.link) @ palm.origin)[:3, 3])
        page.mouse.move(x, y)
        page.mouse.down()
        begin = time.monotonic()
        while time.monotonic() - begin < seconds:
            phase = 2 * math.pi * 0.5 * (time.monotonic() - begin)
            page.mouse.move(x + 40 * math.cos(phase) - 40, y + 40 * math.sin(phase))
            time.sleep(0.02)
        page.mouse.up()
        browser.close()


def _camera_ready(server) -> bool:
    return all(c.camera.image_width > 0 for c in server.get_clients().values())


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def tick_cost(rate_hz: float, baudrate: int | None = None, ticks: int = 300) -> dict[str, float]:
    """Median wall time of one synchronous tick on the virtual clock (no sleeping:
    the CPU's share), and the tick's wire time on that clock (the bus's share,
    which the real clock makes the loop wait for)."""
    description = marionette(baudrate)
    bus = puppet.sim_bus(description, clock="virtual")
    chain, _ = puppet.open_chain(description, "sim", rate_hz=rate_hz, bus=bus, clock=bus.now)
    controller = puppet.Controller(
        description, chain, rate_hz=rate_hz, clock=bus.now, state_every=STATE_EVERY
    )
    target = description.model.link_pose(controller.tick().commanded, "l_hand")[:3, 3]
    samples, wire = [], []
    for k in range(ticks):
        controller.drag("l_hand", target + 0.02 * np.array([0, math.cos(k / 50), math.sin(k / 50)]))
        start, sim_start = time.perf_counter(), bus.now()
        controller.tick()
        samples.append(time.perf_counter() - start)
        wire.append(bus.now() - sim_start)
        bus.advance(1.0 / rate_hz)
    return {"tick_cpu": statistics.median(samples), "tick_wire": statistics.median(wire)}


def main_ui(seconds: float, rounds: int) -> None:
    print("| run (100 Hz) | achieved Hz | median dT ms | p99 dT ms | overruns |")
    print("|---|---|---|---|---|")
    p99 = {True: [], False: []}
    for _ in range(rounds):
        for with_ui in (False, True):
            m = run_teleop(seconds, with_ui)
            p99[with_ui].append(m["p99_dev"])
            name = "web UI + Chromium dragging" if with_ui else "no UI (reference)"
            print(
                f"| {name} | {m['rate']:.1f} | {m['median_dev'] * 1e3:.3f} | "
                f"{m['p99_dev'] * 1e3:.3f} | {m['overruns']} |"
            )
    gap = (statistics.median(p99[True]) - statistics.median(p99[False])) * 1e3
    verdict = "within" if gap <= 1.0 else "NOT within"
    print(f"\np99 jitter with the UI minus without: {gap:+.3f} ms ({verdict} the 1 ms target)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=None)
    parser.add_argument("--ui", action="store_true", help="with and without the web UI")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument(
        "--baud", type=int, default=None, help="bus speed (bps); default the marionette's 1 Mbps"
    )
    parser.add_argument(
        "--pty",
        action="store_true",
        help="the servos simulated in a child process on a pty, as `puppet sim` serves them",
    )
    parser.add_argument(
        "--rate", type=float, action="append", help="a loop rate (Hz), repeatable; default 100, 200"
    )
    parser.add_argument(
        "--realtime",
        action="store_true",
        help="the loop thread on SCHED_FIFO, as puppet teleop runs it (root or CAP_SYS_NICE)",
    )
    parser.add_argument(
        "--explain",
        action="store_true",
        help="for each overrun, how late its tick started and its wall and CPU time",
    )
    parser.add_argument("--serve-sim", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.serve_sim:
        serve_sim(args.baud)
        return
    if args.ui:
        main_ui(args.seconds or 10.0, args.rounds)
        return
    args.seconds = args.seconds or 5.0
    print(
        "target Hz  achieved Hz  median |dT-T| ms  p99 |dT-T| ms  overruns"
        "  loop CPU ms  tick CPU ms  tick wire ms (period ms)"
    )
    reports = []
    for rate in args.rate or (100.0, 200.0):
        with sim_process(args.baud) if args.pty else contextlib.nullcontext("sim") as port:
            m = run(rate, args.seconds, args.baud, port, args.realtime)
        print(
            f"{rate:9.0f}  {m['rate']:11.1f}  {m['median_dev'] * 1e3:16.3f}  "
            f"{m['p99_dev'] * 1e3:13.3f}  {m['overruns']:8d}  {m['loop_cpu'] * 1e3:11.2f}"
            f"  {m['tick_cpu'] * 1e3:11.2f}  {m['tick_wire'] * 1e3:12.2f} ({1e3 / rate:.1f})"
        )
        reports.append((rate, m["late"], m["steal"]))
    for rate, late, steal in reports if args.explain else ():
        _explain(rate, late, steal)


def _explain(rate: float, late: list[dict], steal: float) -> None:
    print(f"\n{rate:.0f} Hz, the ticks that overran (ms):")
    for t in late:
        print(
            f"  tick {t['tick']:6d}: started {t['late_start'] * 1e3:6.2f} late, "
            f"wall {t['wall'] * 1e3:6.2f}, CPU {t['cpu'] * 1e3:6.2f}"
        )
    lost = sum(t["wall"] > 2 * t["cpu"] or t["late_start"] > 1e-3 for t in late)
    print(f"  {lost} of {len(late)}: the thread lost its core (wall > 2 x CPU, or a late start)")
    print(f"  the hypervisor took {steal * 1e3:.0f} ms of CPU meanwhile (steal, /proc/stat)")


if __name__ == "__main__":
    main()
