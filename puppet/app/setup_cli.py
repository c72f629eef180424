"""`puppet setup`: servos fresh from the box (ID 1, 57600 bps) given their puppet's IDs and
baud rate, one at a time (hw.assign).

For each servo of the description (or of --joints), in order: if it already
answers at its ID and the bus's baud rate as its model, it is left as it is.
Otherwise the user connects it alone (the servos set up so far may stay on the
bus, as may any servo already where one of the description's belongs) and presses
Enter; the one new servo is found at any ID, baud rate and protocol its model
supports, and moved to its ID, the bus's baud rate and
protocol, each write verified before the next, torque off throughout:

    l_knee: ID 1 @ 57600 -> ID 2 @ 1000000, ok

None answering, two answering, or the wrong model: one line, and the same step is
asked again. Ctrl-C (or the end of input) stops between servos, listing what was
done; a Ctrl-C during a servo's writes takes effect once they are done.
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import threading

import hw
from hw.assign import AssignError, Place, assign, find_lone

from ..description import DescriptionError, Puppet
from .common import load_checked


def add_commands(commands, puppets: str, joint_list) -> None:
    """The `setup` command's parser; `joint_list` parses a,b,c (common.joint_list)."""
    setup = commands.add_parser(
        "setup",
        help="give new servos (ID 1, 57600 bps) their IDs and baud rate, one at a time",
        description="Walk the puppet's servos: connect each alone when asked; it gets "
        "the description's ID and the bus's baud rate and protocol. Torque stays off.",
    )
    setup.add_argument("puppet", nargs="?", default="marionette", help=puppets)
    setup.add_argument("--port", required=True, help="the servos' serial port, e.g. /dev/ttyUSB0")
    setup.add_argument(
        "--joints", type=joint_list, default=(), metavar="JOINTS",
        help="only these servos, in this order (e.g. l_knee,l_hip)",
    )  # fmt: skip


def cmd_setup(args: argparse.Namespace) -> int:

    puppet = load_checked(args.puppet)
    specs = _chosen(puppet, args.joints)
    if args.port == "sim":
        raise DescriptionError("setup needs the servos' serial port (a device path), not sim")
    probe = hw.Bus(args.port)  # a port that cannot open is said before any question
    probe.open()
    probe.close()
    done: list[tuple[str, Place]] = []
    bus = puppet.bus  # a servo answering where one of the description's belongs is set up
    targets = [Place(spec.id, bus.baudrate, bus.protocol) for spec in puppet.servos]
    try:
        for spec in specs:
            place = _set_up(args.port, puppet, spec, targets + [p for _, p in done])
            done.append((spec.joint, place))
    except (KeyboardInterrupt, EOFError):
        _report(done, specs, stopped=True)
        return 130
    _report(done, specs, stopped=False)
    return 0


def _chosen(puppet: Puppet, joints) -> list[hw.ServoSpec]:
    if not joints:
        return list(puppet.servos)
    return [puppet.servo(joint) for joint in joints]


def _set_up(port: str, puppet: Puppet, spec: hw.ServoSpec, known: list[Place]) -> Place:
    """One servo, asked for until it is set up (module docstring)."""
    bus = puppet.bus
    target = Place(spec.id, bus.baudrate, bus.protocol)
    model = spec.servo
    if _answers_at(port, model, target):
        print(f"{spec.joint}: {model.name} already at {target}, left as it is", flush=True)
        return target
    while True:
        print(
            f"{spec.joint}: connect its {model.name} alone (the servos set up so far may "
            "stay), then press Enter",
            flush=True,
        )
        input()
        try:
            found = find_lone(port, model, known, first=(bus.baudrate,))
        except AssignError as error:
            print(f"{spec.joint}: {error}; try again", flush=True)
            continue
        with _interrupt_after():
            try:
                now = assign(port, model, found, target)
            except AssignError as error:
                print(f"{spec.joint}: {error}; try again", flush=True)
                continue
        print(f"{spec.joint}: {found} -> {now}, ok", flush=True)
        return now


def _answers_at(port: str, model, place: Place) -> bool:
    bus = hw.Bus(port, baudrate=place.baudrate, protocol=place.protocol)
    bus.open()
    try:
        bus.set_baudrate(place.baudrate)
        return bus.ping(place.id) == model.number and not bus.garbled
    finally:
        bus.close()


def _report(done: list[tuple[str, Place]], specs, stopped: bool) -> None:
    names = [joint for joint, _ in done]
    left = [spec.joint for spec in specs if spec.joint not in names]
    if stopped:
        print(f"\nstopped: set up {', '.join(names) or 'none'}", file=sys.stderr)
        print(f"not yet: {', '.join(left)}", file=sys.stderr)
        return
    print(f"all {len(done)} servos set up: {', '.join(f'{j} {p}' for j, p in done)}")


@contextlib.contextmanager
def _interrupt_after():
    """A Ctrl-C within is held until the block has run: a servo's writes are not cut
    between an ID and a baud rate."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    came: list[bool] = []
    previous = signal.signal(signal.SIGINT, lambda *_: came.append(True))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if came:
        raise KeyboardInterrupt
