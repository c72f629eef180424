"""The `puppet` command: drag, check, drive, record and play servo puppets.

Commands: teleop, check, scan, calibrate, sim, pose, home, record, play, resolve,
plot, keyframe.

Every command that touches servos takes --port: a device path, or "sim" (the
in-process simulated bus on its real-time clock; the default where a puppet's
description says so). Bad input is one line naming the problem and exit code 2;
--debug shows tracebacks.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import math
import select
import signal
import sys
import threading
import time
import tomllib
from pathlib import Path

from rich.console import Console
from rich.live import Live
from rich.progress import Progress
from rich.table import Table

import hw
import sim
from hw.scan import BAUDRATES
from sim.__main__ import parse_ids
from sim.port import serve_until_signalled

from ..control.controller import Controller
from ..control.wiring import open_chain, sim_bus
from ..description import Puppet, bundled, locate, style_path
from . import calibrate as calibration
from . import interrupts, perform_cli, plan_cli, setup_cli, show_cli, style_cli, table_cli
from .common import (
    INTERRUPTED,
    USER_ERRORS,
    UsageError,
    joint_list,
    load_checked,
    number,
    out,
    stop_on_signals,
    user_message,
)
from .teleop import UIS, Teleop, TeleopOptions


def _ids(text: str) -> list[int]:
    """Servo IDs 0-253 (253 exists in Protocol 1.0 only; scan checks per protocol)."""
    try:
        ids = parse_ids(text)
    except sim.SimError as error:
        raise argparse.ArgumentTypeError(str(error).removeprefix("--ids: ")) from None
    if ids and (ids[0] < 0 or ids[-1] > 253):
        raise argparse.ArgumentTypeError(f"IDs {text!r} are outside 0-252 (253 for Protocol 1.0)")
    return ids


_positive = number(lambda v: v > 0, "a number > 0")  # seconds, rad/s ...
_rate = number(
    lambda v: 0 < v <= perform_cli.MAX_RATE_HZ, f"a rate in (0, {perform_cli.MAX_RATE_HZ:g}] Hz"
)


class _Parser(argparse.ArgumentParser):
    """argparse, but a mistake is one line (and exit 2), not the usage block too."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="puppet", description=__doc__.splitlines()[0])
    parser.add_argument("--debug", action="store_true", help="show tracebacks and debug logs")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    puppets = f"a description TOML, or one of {', '.join(bundled())} (default marionette)"
    _add_teleop(commands, puppets)
    _add_tools(commands, puppets)
    perform_cli.add_commands(commands, puppets, number)
    style_cli.add_commands(commands, puppets)
    plan_cli.add_commands(commands, puppets, number)
    setup_cli.add_commands(commands, puppets, joint_list)
    table_cli.add_commands(commands)
    show_cli.add_commands(commands, puppets)
    return parser


def _add_teleop(commands, puppets: str) -> None:
    tele = commands.add_parser(
        "teleop",
        help="drag the puppet: a 3-D view in the browser, or the keyboard in a terminal",
        description="Drag the puppet's links with the mouse (web) or the keyboard; "
        "Ctrl-C (or q in the keyboard UI) stops it, torque off.",
    )
    tele.add_argument("puppet", nargs="?", default="marionette", help=puppets)
    tele.add_argument("--port", help='device path, or "sim" (default: the description\'s)')
    tele.add_argument("--ui", choices=UIS, default="web", help="web (default), keyboard or both")
    tele.add_argument(
        "--host", default="127.0.0.1", help="where the web UI listens (default 127.0.0.1)"
    )
    tele.add_argument(
        "--http-port", type=int, default=8080, help="the web UI's TCP port (default 8080)"
    )
    tele.add_argument(
        "--rate", type=_rate, default=100.0, help="control loop rate, Hz (default 100)"
    )
    tele.add_argument("--record", type=Path, metavar="FILE", help="record the session to CSV")
    tele.add_argument("--force", action="store_true", help="--record may overwrite FILE")
    tele.add_argument(
        "--by-hand",
        type=joint_list,
        default=(),
        metavar="JOINTS",
        help="joints to release (torque off) and move by hand, e.g. l_elbow,l_wrist",
    )
    tele.add_argument(
        "--style",
        help="a style file (puppet style learn), or a bundled one by name (marionette-wave)",
    )
    tele.add_argument(
        "--keyframes",
        type=Path,
        help="keyframe file (default: beside the puppet; a bundled one's in your data folder)",
    )
    tele.add_argument(
        "--auto-reboot", action="store_true",
        help="reboot a servo in a hardware error once it has cooled or been relieved",
    )  # fmt: skip
    tele.add_argument(
        "--show", metavar="SHOW",
        help="a show file (or a bundled show) to edit and play on the web UI's timeline",
    )  # fmt: skip


def _add_tools(commands, puppets: str) -> None:
    """check, scan, calibrate, sim, home, pose."""
    check = commands.add_parser("check", help="validate a description; table of joints and servos")
    check.add_argument("puppet", nargs="?", default="marionette", help=puppets)

    scan = commands.add_parser(
        "scan",
        help="list the servos on a port, over baud rates and protocols",
        description="Ping every ID at each baud rate and protocol and list the servos that "
        "answer (model, firmware); with --puppet, map them to its joints. A line per baud "
        "rate shows the progress.",
    )
    scan.add_argument("--port", required=True, help='device path, or "sim" (with --puppet)')
    scan.add_argument(
        "--baud",
        type=int,
        nargs="+",
        default=list(BAUDRATES),
        metavar="BPS",
        help=f"baud rates to try (default: {' '.join(map(str, BAUDRATES))})",
    )
    scan.add_argument(
        "--protocol",
        type=float,
        nargs="+",
        choices=(1.0, 2.0),
        default=[2.0, 1.0],
        help="protocols to try, in order (default: 2.0 1.0)",
    )
    scan.add_argument("--ids", type=_ids, default=list(range(253)), help="e.g. 0-252 or 1,3,5-7")
    scan.add_argument(
        "--puppet",
        help="a description to check the servos found against (joints, missing, strangers); "
        "with --port sim, also whose servos are simulated (default marionette)",
    )

    cal = commands.add_parser("calibrate", help="guided calibration: offsets and ranges by hand")
    cal.add_argument("puppet", nargs="?", default="marionette", help=puppets)
    cal.add_argument("--port", help="default: the description's")
    cal.add_argument("-o", "--output", type=Path, help="new TOML (default NAME-calibrated.toml)")
    cal.add_argument("--margin", type=float, default=0.05, help="rad taken off each end of a sweep")
    cal.add_argument("--force", action="store_true", help="replace --output if it exists")
    cal.add_argument(
        "--no-sweep",
        action="store_true",
        help="no questions: take the present pose as zero, keep the ranges (for scripts)",
    )

    serve = commands.add_parser("sim", help="serve a simulated bus for the puppet on a pty")
    serve.add_argument("puppet", nargs="?", default="marionette", help=puppets)
    serve.add_argument(
        "--pose",
        choices=("home", "neutral"),
        default="home",
        help="where the simulated servos stand at first",
    )

    home = commands.add_parser("home", help="move to the home pose at a safe speed, then stop")
    home.add_argument("puppet", nargs="?", default="marionette", help=puppets)
    home.add_argument("--port", help="default: the description's")
    home.add_argument("--speed", type=_positive, default=0.5, help="rad/s (default 0.5)")
    home.add_argument("--timeout", type=_positive, default=60.0, help="s to give up after")

    pose = commands.add_parser("pose", help="print measured joint angles and telemetry")
    pose.add_argument("puppet", nargs="?", default="marionette", help=puppets)
    pose.add_argument("--port", help="default: the description's")
    pose.add_argument("--watch", action="store_true", help="repeat until Ctrl-C")
    pose.add_argument("--interval", type=_positive, default=0.5, help="s between --watch readings")

    commands.add_parser("list", help="the bundled puppets, a line each")
    commands.add_parser(
        "warmup", help="compile ik's kernel now, with a progress line (a first run does it "
        "in the background otherwise)",
    )  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    """The CLI; exit 0, 1 (a bug or a failure), 2 (bad input), 130 (interrupted)."""
    INTERRUPTED.clear()
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGINT, interrupts.on_sigint)
        try:
            return _main(argv)
        finally:
            signal.signal(signal.SIGINT, previous)
    return _main(argv)


def _main(argv: list[str] | None) -> int:
    args = _parser().parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.debug else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    run = {
        "teleop": cmd_teleop,
        "check": cmd_check,
        "scan": cmd_scan,
        "calibrate": cmd_calibrate,
        "sim": cmd_sim,
        "pose": cmd_pose,
        "list": cmd_list,
        "warmup": cmd_warmup,
        "home": cmd_home,
        "record": perform_cli.cmd_record,
        "play": perform_cli.cmd_play,
        "resolve": perform_cli.cmd_resolve,
        "plot": perform_cli.cmd_plot,
        "keyframe": perform_cli.cmd_keyframe,
        "style": style_cli.cmd_style,
        "plan": plan_cli.cmd_plan,
        "setup": setup_cli.cmd_setup,
        "table": table_cli.cmd_table,
        "reboot": table_cli.cmd_reboot,
        "factory-reset": table_cli.cmd_factory_reset,
        "show": show_cli.cmd_show,
    }[args.command]
    try:
        return run(args)
    except USER_ERRORS as error:
        if args.debug:
            raise
        print(f"puppet {args.command}: error: {user_message(error)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        interrupts.honoured()
        print(f"puppet {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as error:  # a bug: one line, unless --debug asks for the traceback
        if args.debug:
            raise
        print(
            f"puppet {args.command}: internal error: {type(error).__name__}: {error} "
            "(run with --debug for the traceback)",
            file=sys.stderr,
        )
        return 1


# ---- teleop -----------------------------------------------------------------------------


def cmd_teleop(args: argparse.Namespace) -> int:
    """The main job: the controller with the web UI, the keyboard UI or both."""
    options = TeleopOptions(
        args.ui,
        args.host,
        args.http_port,
        args.rate,
        args.record,
        args.force,
        args.keyframes,
        args.by_hand,
        args.auto_reboot,
        show_cli.show_path(args.show) if args.show else None,
    )
    if options.ui != "web" and not sys.stdin.isatty():
        raise UsageError(f"--ui {options.ui} needs a terminal on standard input")
    puppet = load_checked(args.puppet)
    if args.style:
        path = style_path(args.style)
        style_cli.load_style(path, puppet)  # a bad file: one line, before anything starts
        puppet = dataclasses.replace(puppet, style=path)
    with stop_on_signals() as stop, Teleop(puppet, args.port, options) as session:
        session.run(stop)
    controller = session.controller
    if controller.error is not None:
        raise hw.BusError(f"the control loop stopped: {controller.error}")
    print("puppet teleop: stopped, torque off", file=sys.stderr)
    return 0


# ---- check ------------------------------------------------------------------------------


def cmd_warmup(args: argparse.Namespace) -> int:
    """ik's kernel compiled into numba's cache now (ik.warmup), in the foreground."""
    from ik.warmup import compile_now

    try:
        compile_now()
    except RuntimeError as error:
        print(f"puppet warmup: {error}", file=sys.stderr)
        return 1
    return 0


def cmd_list(args: argparse.Namespace) -> int:
    """The bundled puppets: name, servos (models) and what the description says it is."""
    for name in bundled():
        path = locate(name)
        text = path.read_text(encoding="utf-8")
        data = tomllib.loads(text)
        lines = [line.lstrip("# ") for line in text.splitlines()]
        head = " ".join(
            lines[: next(k for k, line in enumerate(text.splitlines()) if not line.startswith("#"))]
        )
        what = (head.partition(": ")[2] or head).split(". ")[0].rstrip(".")
        servos = data.get("servo", [])
        base = f" (on {data['base']})" if "base" in data else ""
        models = sorted({s["model"] for s in servos})
        count = f"{len(servos)} servos ({', '.join(models)})" if servos else "its base's servos"
        print(f"{name:<20} {count}{base}: {what}")
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    puppet = load_checked(args.puppet)
    table = Table(title=f"{puppet.name} ({puppet.path})")
    columns = ("joint", "ID", "model", "min rad", "max rad", "rad/s", "rad/s²", "offset", "dir")
    for column in (*columns, "notes"):
        table.add_column(column, justify="right" if column in ("ID", "offset", "dir") else "left")
    model = puppet.model
    for spec in puppet.servos:
        if spec.joint in puppet.direct:
            (low, high), speed, note = spec.angle_range, spec.speed_limit, "outside the IK chain"
        else:
            i = model.joint_index(spec.joint)
            low, high, speed, note = model.lower[i], model.upper[i], model.velocity_limit[i], ""
        if spec.settings:
            note = ", ".join(filter(None, [note, *(f"{k}={v}" for k, v in spec.settings.items())]))
        table.add_row(
            spec.joint,
            str(spec.id),
            spec.model,
            f"{low:+.3f}",
            f"{high:+.3f}",
            f"{speed:.2f}",
            f"{spec.acceleration:.1f}",
            str(spec.ticks_offset),
            f"{spec.direction:+d}",
            note,
        )
    for joint in puppet.passive:
        table.add_row(joint, "-", "-", "", "", "", "", "", "", "passive: held at its reference")
    out.print(table)
    out.print(
        f"bus: {puppet.bus.port} at {puppet.bus.baudrate} bps, Protocol "
        f"{puppet.bus.protocol}; pins: {', '.join(puppet.default_pins) or 'none'}"
    )
    collision = puppet.self_collision()
    touching = ", ".join(
        sorted(
            {
                f"{a}-{b} ({round(d * 1e3, 1) + 0.0:.1f} mm)"
                for a, b, d in collision.overlapping_at_home
            }
        )
    )
    out.print(
        f"self-collision {'on' if puppet.collision.enabled else 'off'}: "
        f"{len(collision.shapes)} shapes, {len(collision.pairs)} shape pairs watched; "
        f"left out, touching at home: {touching or 'none'}"
    )
    balance = puppet.balance
    out.print(
        f"balance {'on' if balance.enabled else 'off'}"
        + (f": the CoM {1000 * balance.margin:.0f} mm inside {', '.join(balance.support)}"
           if balance.enabled else "")
        + f"; mass {model.mass:.3f} kg"
    )  # fmt: skip
    for c in puppet.couplings:
        out.print(f"coupling: {c.joint} = {c.ratio:g} x {c.master} {c.offset:+g} rad")
    for o in puppet.obstacles:
        x, y, z = o.pose[:3, 3]
        out.print(f"obstacle: {o.name}, a {o.shape.kind} at ({x:g}, {y:g}, {z:g}) m")
    out.print(
        f"ok: {len(puppet.servos)} servos, {model.nq} IK joints, {len(model.link_names)} links"
    )
    return 0


# ---- scan -------------------------------------------------------------------------------


def cmd_scan(args: argparse.Namespace) -> int:
    if args.ids and args.ids[-1] == 253 and 2.0 in args.protocol:
        raise UsageError("--ids: ID 253 exists in Protocol 1.0 only (add --protocol 1.0)")
    port: object = args.port
    expected = None if args.puppet is None else load_checked(args.puppet)
    if args.port == "sim":  # the virtual clock: silent IDs cost no waiting
        simulated = expected or load_checked("marionette")
        port = sim_bus(simulated, clock="virtual").port_handler()
    else:  # a port that cannot open is said before the progress bar takes the terminal
        probe = hw.Bus(args.port)
        probe.open()
        probe.close()
    errors = Console(stderr=True)
    with Progress(console=errors, transient=True, disable=not errors.is_terminal) as progress:
        task = progress.add_task(f"scanning {args.port}", total=None)
        found = hw.scan(
            port,
            baudrates=args.baud,
            protocols=args.protocol,
            ids=args.ids,
            progress=lambda done, total: progress.update(task, completed=done, total=total),
            # no bar to draw (a log, a pipe): a line for each baud rate and protocol
            announce=None if errors.is_terminal else _announce(args.port),
        )
    if not found:
        print(
            f"puppet scan: no servo answered on {args.port} at {args.baud} bps, Protocol "
            f"{args.protocol}",
            file=sys.stderr,
        )
        return 1
    out.print(scan_table(args.port, found, expected))
    return 0 if expected is None or _matches(expected, found) else 1


def _announce(port: str):
    def say(baudrate: int, protocol: float) -> None:
        print(
            f"scanning {port} at {baudrate} bps, Protocol {protocol}", file=sys.stderr, flush=True
        )

    return say


def _expected_by_id(puppet: Puppet) -> dict[int, hw.ServoSpec]:
    return {spec.id: spec for spec in puppet.servos}


def _matches(puppet: Puppet, found) -> bool:
    specs = _expected_by_id(puppet)
    seen = {servo.id: servo for servo in found}
    return set(seen) == set(specs) and all(
        seen[i].model == specs[i].model and seen[i].baudrate == puppet.bus.baudrate for i in specs
    )


def scan_table(port: str, found, expected: Puppet | None) -> Table:
    """The servos found; with a description, each mapped to its joint, and the missing
    ones and the strangers (IDs the description does not have) flagged."""
    table = Table(title=f"servos on {port}" + (f" for {expected.name}" if expected else ""))
    columns = ["ID", "model", "model number", "firmware", "baud rate", "protocol"]
    for column in columns + (["joint", "check"] if expected else []):
        table.add_column(column)
    specs = {} if expected is None else _expected_by_id(expected)
    for servo in found:
        row = [str(servo.id), servo.model, str(servo.model_number), str(servo.firmware)]
        row += [str(servo.baudrate), str(servo.protocol)]
        if expected is not None:
            spec = specs.get(servo.id)
            row += [spec.joint if spec else "-", _check(expected, servo, spec)]
        table.add_row(*row)
    if expected is not None:
        ids = {servo.id for servo in found}
        for spec in expected.servos:
            if spec.id not in ids:
                table.add_row(str(spec.id), spec.model, "", "", "", "", spec.joint, "MISSING")
    return table


def _check(puppet: Puppet, servo, spec: hw.ServoSpec | None) -> str:
    if spec is None:
        return "stranger"
    if servo.model != spec.model:
        return f"wrong model: {spec.model} expected"
    if servo.baudrate != puppet.bus.baudrate or servo.protocol != puppet.bus.protocol:
        return f"set to {puppet.bus.baudrate} bps, Protocol {puppet.bus.protocol}"
    return "ok"


# ---- sim ----------------------------------------------------------------------------------


def cmd_sim(args: argparse.Namespace) -> int:
    puppet = load_checked(args.puppet)
    bus = sim_bus(puppet, pose=args.pose)
    serve_until_signalled(
        bus,
        f"{puppet.name}: {len(puppet.servos)} simulated servos at "
        f"{puppet.bus.baudrate} bps, Protocol {puppet.bus.protocol}; "
        "use --port {path}; Ctrl-C stops",
    )
    return 0


# ---- pose ---------------------------------------------------------------------------------


def _looking_chain(puppet: Puppet, port: str | None, allow_missing: bool = False) -> hw.ServoChain:
    chain, _ = open_chain(puppet, port)
    chain.connect(configure=False, allow_missing=allow_missing)
    return chain


WATCHDOG_NOTE = (
    "watchdog: the servo's Bus Watchdog stopped it, because the program that drove it "
    "stopped sending goals with torque on (it holds where it is; the next program's "
    "first goal lets it move again)"
)


def pose_table(puppet: Puppet, chain: hw.ServoChain) -> Table:
    angles = dict(zip(chain.joints, chain.read_angles(), strict=True))
    states = chain.read_state()
    tripped = any(state.watchdog_tripped for state in states.values())
    table = Table(
        title=f"{puppet.name} on {chain.bus}",
        caption=WATCHDOG_NOTE if tripped else None,
        caption_justify="left",
    )
    for column in ("joint", "deg", "rad", "rad/s", "load", "°C", "V", "errors"):
        table.add_column(column, justify="left" if column in ("joint", "errors") else "right")
    for joint in chain.joints:
        angle, state = angles[joint], states.get(joint)
        if state is None or not math.isfinite(angle):
            table.add_row(joint, "-", "-", "-", "-", "-", "-", "not answering")
            continue
        errors = ", ".join(sorted(state.errors)) + (" watchdog" if state.watchdog_tripped else "")
        table.add_row(
            joint,
            f"{math.degrees(angle):+7.1f}",
            f"{angle:+.3f}",
            f"{state.velocity:+.2f}",
            f"{state.load:+.2f}",
            f"{state.temperature:.0f}",
            f"{state.voltage:.1f}",
            errors.strip() or "ok",
        )
    return table


def cmd_pose(args: argparse.Namespace) -> int:
    """Measured angles and telemetry; exit 1 when a servo does not answer (the others
    are shown all the same)."""
    puppet = load_checked(args.puppet)
    with _looking_chain(puppet, args.port, allow_missing=True) as chain, stop_on_signals() as stop:
        if not (args.watch and out.is_terminal):
            out.print(pose_table(puppet, chain))
            while args.watch and not stop.wait(args.interval):  # a pipe gets every reading
                out.print(pose_table(puppet, chain))
        else:
            with Live(pose_table(puppet, chain), console=out, auto_refresh=False) as live:
                while not stop.wait(args.interval):  # a terminal sees one table, in place
                    live.update(pose_table(puppet, chain), refresh=True)
        missing = list(chain.missing)
    if missing:
        print(f"puppet pose: not answering: {', '.join(missing)}", file=sys.stderr)
        return 1
    return 0


# ---- home ---------------------------------------------------------------------------------


def cmd_home(args: argparse.Namespace) -> int:
    """Run the controller until the home pose is reached; Ctrl-C stops it torque-off."""
    puppet = load_checked(args.puppet)
    slowest, limit = _slowest_joint(puppet)
    if args.speed > limit:
        raise UsageError(
            f"--speed {args.speed} rad/s is faster than {slowest}'s limit of {limit:.3f} rad/s"
        )
    chain, _ = open_chain(puppet, args.port)
    controller = Controller(puppet, chain, home_speed=args.speed)
    with chain, stop_on_signals() as stop:
        controller.start()
        controller.home()
        print(
            f"homing {puppet.name} at {args.speed} rad/s; Ctrl-C stops", file=sys.stderr, flush=True
        )
        began = time.monotonic()
        deadline = began + args.timeout
        while not stop.wait(0.05):
            state = controller.state
            if controller.error is not None:
                raise hw.BusError(f"the control loop stopped: {controller.error}")
            if state.tick > 2 and not state.homing:
                break
            if time.monotonic() > deadline:
                controller.stop()
                print(f"puppet home: not home after {args.timeout} s", file=sys.stderr)
                return 1
        took = time.monotonic() - began
        controller.stop()
    for fault in controller.state.faults:
        print(f"  {fault.joint}: {fault.what}")
    joint, off = _furthest_from_home(puppet, controller.state)
    if stop.is_set():
        print(
            f"puppet home: stopped after {took:.1f} s, {joint} {off:.3f} rad from home "
            "(torque off)",
            file=sys.stderr,
        )
        return 130
    print(f"home: {puppet.name} reached home in {took:.1f} s ({joint} {1000 * off:.1f} mrad off)")
    return 0


def _furthest_from_home(puppet: Puppet, state) -> tuple[str, float]:
    """The servo joint whose measured angle is furthest from home, and how far (rad)."""
    model = puppet.model
    off = {
        joint: abs(state.measured[i] - puppet.home[i])
        for i, joint in enumerate(model.joint_names)
        if math.isfinite(state.measured[i]) and joint not in puppet.passive
    }
    off |= {
        joint: abs(angle - puppet.direct_home.get(joint, 0.0))
        for joint, angle in state.direct_measured.items()
        if math.isfinite(angle)
    }
    if not off:
        return "every joint", math.nan
    joint = max(off, key=off.get)
    return joint, off[joint]


def _slowest_joint(puppet: Puppet) -> tuple[str, float]:
    """The servo joint with the lowest speed limit, and that limit (rad/s)."""
    model = puppet.model
    speeds = {
        spec.joint: (
            spec.speed_limit
            if spec.joint in puppet.direct
            else float(model.velocity_limit[model.joint_index(spec.joint)])
        )
        for spec in puppet.servos
    }
    joint = min(speeds, key=speeds.get)
    return joint, speeds[joint]


# ---- calibrate ----------------------------------------------------------------------------


def _enter_pressed(timeout: float = 0.02) -> bool:
    """True once a line arrives on stdin (Enter), or at end of input."""
    ready, _, _ = select.select([sys.stdin], [], [], timeout)
    if ready:
        sys.stdin.readline()
    return bool(ready)


def _ask_for_pose_and_sweeps(chain: hw.ServoChain):
    """The zero pose on Enter, then each joint swept by hand, its live angle shown."""
    print("Torque is off. Move the puppet to its zero pose, then press Enter.", flush=True)
    while not _enter_pressed(0.2):
        pass
    zero = calibration.raw_ticks(chain)
    sweeps = {}
    for joint in chain.joints:
        print(f"Sweep {joint} through its whole range, then press Enter.", flush=True)

        def show(angle: float, low: float, high: float, joint: str = joint) -> None:
            print(
                f"\r  {joint}: {angle:+.3f} rad, seen [{low:+.3f}, {high:+.3f}]   ",
                end="",
                flush=True,
            )

        sweeps[joint] = calibration.sweep(chain, joint, _enter_pressed, show)
        print()
    return zero, sweeps


def cmd_calibrate(args: argparse.Namespace) -> int:
    puppet = load_checked(args.puppet)
    output = args.output or Path(f"{puppet.name}-calibrated.toml")
    calibration.check_output(output, force=args.force)  # before the first question
    if not args.no_sweep and not sys.stdin.isatty():
        raise UsageError(
            "calibrate asks questions: run it in a terminal, or give --no-sweep to take "
            "the present pose as zero and keep the ranges"
        )
    if (args.port or puppet.bus.port) == "sim":
        print("note: --port sim: these readings are simulated; nothing real is calibrated")
    with _looking_chain(puppet, args.port) as chain:
        chain.torque(False)
        sweeps: dict[str, tuple[float, float]] = {}
        if args.no_sweep:
            zero = calibration.raw_ticks(chain)
        else:
            zero, sweeps = _ask_for_pose_and_sweeps(chain)
    data, notes = calibration.calibrated(puppet, zero, sweeps, args.margin)
    written = calibration.write(data, puppet, output, force=args.force)
    for note in notes:
        print(f"  {note}")
    print(
        f"wrote {output} ({written.name}, {len(written.servos)} servos); the original's "
        "comments are not carried over"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
