"""The CLI's performance commands: record, play, resolve, plot, keyframe save / list /
build.

Each checks its files before any servo moves: an output that exists is
refused without --force (exit 2, the file untouched), and a recording that does
not fit the puppet is refused with one line. `play` is the one command that
ends with torque on (so that a puppet does not slump): --release ends it
torque-off.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
import warnings
from importlib import resources
from pathlib import Path

import numpy as np
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from .. import files
from ..control.controller import Controller
from ..control.state import Playback
from ..control.wiring import open_chain
from ..description import DescriptionError, Puppet
from ..performance import plot as plotting
from ..performance.keyframes import KeyframeStore, build
from ..performance.playback import describe, play, trajectory_of
from ..performance.re_solve import resolve
from ..performance.recording import (
    Recording,
    RecordingError,
    RecordingWriter,
    TruncatedRowWarning,
    check_new,
    read_recording,
    write_recording,
)
from .common import load_checked, out, stop_on_signals

SPEEDS = (0.25, 4.0)
MAX_RATE_HZ = 1000.0  # rows per second: the control loop's own top rate
MAX_MOTION_S = 3600.0  # a motion built from keyframes (the samples are held in memory)


def add_commands(commands, puppets: str, number) -> None:
    """The parsers of record, play, resolve, plot and keyframe; `number` makes the
    argparse type of a checked number (common.number)."""
    rate = number(lambda v: 0 < v <= MAX_RATE_HZ, f"a rate in (0, {MAX_RATE_HZ:g}] Hz")
    _add_record(commands, puppets, number(lambda v: v > 0, "a number > 0"), rate)
    _add_play(commands, number)
    _add_resolve_and_plot(commands)
    length = number(lambda v: 0 < v <= MAX_MOTION_S, f"a duration in (0, {MAX_MOTION_S:g}] s")
    _add_keyframe(commands, puppets, length, rate)


def _add_record(commands, puppets: str, positive, rate) -> None:
    rec = commands.add_parser(
        "record",
        help="record the measured pose to CSV (e.g. while you move the puppet by hand)",
        description="Read the servos' angles at --rate and write them to a new CSV "
        "until Ctrl-C or --duration. Sends no goals; torque is left as it is "
        "unless --release.",
    )
    rec.add_argument("puppet", nargs="?", default="marionette", help=puppets)
    rec.add_argument("--port", help="default: the description's")
    rec.add_argument("-o", "--output", type=Path, required=True, help="the new CSV file")
    rec.add_argument("--force", action="store_true", help="overwrite --output if it exists")
    rec.add_argument("--rate", type=rate, default=50.0, help="rows per second (default 50)")
    rec.add_argument("--duration", type=positive, help="s to record (default: until Ctrl-C)")
    rec.add_argument("--release", action="store_true", help="torque off first, to move by hand")


def _add_play(commands, number) -> None:
    speed = number(lambda v: SPEEDS[0] <= v <= SPEEDS[1], f"within {SPEEDS[0]}-{SPEEDS[1]}")
    seconds = number(lambda v: v >= 0, "a number of seconds >= 0")
    pl = commands.add_parser(
        "play",
        help="play a recording back on the puppet (ends with torque ON)",
        description="Ramp in to the first frame at a safe speed, then play the frames "
        "through the same limit and speed guards as teleop. Ctrl-C stops with the "
        "servos holding their last pose, TORQUE ON (the one command that ends so); "
        "--release makes it torque-off.",
    )
    pl.add_argument("file", type=Path, help="a recording (CSV), or a bundled one's name")
    pl.add_argument("puppet", nargs="?", help="default: the recording's puppet")
    pl.add_argument("--port", help="default: the description's")
    pl.add_argument("--speed", type=speed, default=1.0, help="0.25-4 (default 1)")
    pl.add_argument("--loop", action="store_true", help="again and again, until Ctrl-C")
    pl.add_argument("--from", dest="start", type=seconds, help="s into the recording")
    pl.add_argument("--to", dest="stop", type=seconds, help="s into the recording")
    pl.add_argument("--home", action="store_true", help="go home at the end")
    pl.add_argument("--release", action="store_true", help="end torque-off")
    pl.add_argument("--ignore-extra", action="store_true", help="skip joints the puppet lacks")


def _add_resolve_and_plot(commands) -> None:
    rs = commands.add_parser(
        "resolve",
        help="solve a teleop recording's drags and pins again, on an edited puppet",
        description="Run the commands a teleop recording kept (drags, pins, jogs ...) "
        "through the IK of PUPPET (default: the recording's), and write the new angles "
        "as a recording that `puppet play` can play.",
    )
    rs.add_argument("file", type=Path, help="a teleop recording (CSV, with commands)")
    rs.add_argument("puppet", nargs="?", help="default: the recording's puppet")
    rs.add_argument("-o", "--output", type=Path, required=True, help="the new CSV file")
    rs.add_argument("--force", action="store_true", help="overwrite --output if it exists")

    pt = commands.add_parser("plot", help="plot a recording: joint angles, one panel per limb")
    pt.add_argument("file", type=Path, help="a recording (CSV), or a bundled one's name")
    pt.add_argument("-o", "--output", type=Path, required=True, help="the PNG to write")
    pt.add_argument("--puppet", help="default: the recording's puppet")
    pt.add_argument("--force", action="store_true", help="overwrite --output if it exists")


def _add_keyframe(commands, puppets: str, length, rate) -> None:
    key = commands.add_parser("keyframe", help="named poses: save, list, build a motion")
    which = key.add_subparsers(dest="action", required=True, metavar="ACTION")
    save = which.add_parser("save", help="keep the measured pose by name")
    save.add_argument("name")
    save.add_argument("puppet", nargs="?", default="marionette", help=puppets)
    save.add_argument("--port", help="default: the description's")
    save.add_argument("--keyframes", type=Path, help="default: beside the description")
    save.add_argument("--force", action="store_true", help="replace a keyframe of that name")
    show = which.add_parser("list", help="the keyframes and their angles")
    show.add_argument("puppet", nargs="?", default="marionette", help=puppets)
    show.add_argument("--keyframes", type=Path, help="default: beside the description")
    make = which.add_parser("build", help="a smooth motion through keyframes, as a recording")
    make.add_argument("names", nargs="+", metavar="NAME")
    make.add_argument("-o", "--output", type=Path, required=True, help="the new CSV file")
    make.add_argument("--puppet", default="marionette", help=puppets)
    make.add_argument("--keyframes", type=Path, help="default: beside the description")
    make.add_argument("--duration", type=length, help="total s (default: as fast as allowed)")
    make.add_argument("--rate", type=rate, default=100.0, help="rows per second")
    make.add_argument("--force", action="store_true", help="overwrite --output if it exists")


def bundled_recording(path: Path) -> Path:
    """`path`, or the bundled recording of that name (e.g. marionette-wave)."""
    if path.exists() or path.parent != Path():
        return path
    bundled = Path(str(resources.files("puppet") / "models" / f"{path.name}.csv"))
    return bundled if bundled.is_file() else path


def read_checked(path: Path, command: str) -> Recording:
    """read_recording (of a file, or a bundled recording by name), a cut last row
    reported in one line."""
    path = bundled_recording(path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TruncatedRowWarning)
        recording = read_recording(path)
    for warning in caught:
        print(f"puppet {command}: warning: {warning.message}", file=sys.stderr)
    return recording


def _recording_puppet(recording: Recording, given: str | None, path: Path) -> Puppet:

    try:
        return load_checked(given or recording.puppet)
    except DescriptionError:
        if given:
            raise
        raise DescriptionError(
            f"{path} was recorded on {recording.puppet!r}, which is not bundled: name its "
            "description after the file"
        ) from None


# ---- record ---------------------------------------------------------------------------


def cmd_record(args: argparse.Namespace) -> int:
    """Measured angles to a new CSV until Ctrl-C (exit 0) or --duration."""

    puppet = load_checked(args.puppet)
    check_new(args.output, args.force)
    chain, _ = open_chain(puppet, args.port)
    with chain, stop_on_signals() as stop:
        chain.connect(configure=False)
        if args.release:
            chain.torque(False)
        joints = chain.joints
        with RecordingWriter(
            args.output, puppet.name, joints, rate_hz=args.rate, source="measured", force=args.force
        ) as writer:
            print(
                f"recording {puppet.name} to {args.output} at {args.rate:g} Hz; "
                + ("Ctrl-C ends it" if args.duration is None else f"for {args.duration:g} s"),
                file=sys.stderr,
                flush=True,
            )
            held = _record_rows(chain, writer, args.rate, args.duration, stop)
    took = f"{writer.rows / args.rate:.1f} s" if writer.rows else "nothing"
    print(f"wrote {args.output}: {writer.rows} rows ({took})")
    if held:
        print(f"  missing readings held at their last angle: {held}", file=sys.stderr)
    return 0


def _record_rows(chain, writer: RecordingWriter, rate: float, duration, stop) -> int:
    """Rows at `rate` until `stop` or `duration` s; the count of held (missing) readings."""
    period, last, held = 1.0 / rate, np.full(len(chain.joints), np.nan), 0
    start = time.monotonic()
    deadline = start
    while not stop.is_set():
        now = time.monotonic()
        if duration is not None and now - start > duration + 1e-9:
            break
        angles = chain.read_angles()
        missing = ~np.isfinite(angles)
        held += int(np.count_nonzero(missing & np.isfinite(last)))
        last = np.where(missing, last, angles)
        if np.all(np.isfinite(last)):
            writer.write(now - start, last)
            writer.flush()  # no control loop to spare here: every row to the OS at once
        if sys.stderr.isatty():
            print(f"\r  {now - start:6.1f} s, {writer.rows} rows", end="", file=sys.stderr)
        deadline += period
        stop.wait(max(0.0, deadline - time.monotonic()))
    if sys.stderr.isatty():
        print(file=sys.stderr)
    return held


# ---- play -----------------------------------------------------------------------------


def cmd_play(args: argparse.Namespace) -> int:
    """Ramp in, play, then hold (torque on) or --home; Ctrl-C holds (exit 130)."""

    recording = read_checked(args.file, "play")
    puppet = _recording_puppet(recording, args.puppet, args.file)
    clip = _clip(recording, args.start, args.stop)
    chain, _ = open_chain(puppet, args.port)
    # Real-time scheduling as in teleop: a played move keeps its timing on a busy machine.
    controller = Controller(puppet, chain, realtime=True)
    trajectory = trajectory_of(clip, controller.layout, puppet.name, args.ignore_extra)
    with _closing(chain, torque_off=args.release), stop_on_signals() as stop:
        controller.start()
        print(
            f"playing {args.file} ({len(clip.times)} frames, {clip.duration:.2f} s) on "
            f"{puppet.name} at x{args.speed:g}; Ctrl-C holds the pose, torque "
            + ("off" if args.release else "ON"),
            file=sys.stderr,
            flush=True,
        )
        with _progress(len(clip.times)) as show:
            status = play(
                controller, trajectory, speed=args.speed, loop=args.loop, stop=stop, show=show
            )
        if args.home and not stop.is_set():
            controller.home()
            _wait_home(controller, stop)
        time.sleep(3 * controller.period)  # the hold (or home's end) reaches the servos
        controller.stop(torque_off=args.release)
    return _play_report(args, status, stop.is_set())


@contextlib.contextmanager
def _closing(chain, torque_off: bool):
    """Close the chain at the end, torque left on unless `torque_off`; an error on the
    way out still turns torque off."""
    try:
        yield chain
    except BaseException:
        chain.close()
        raise
    chain.close(torque_off=torque_off)


def _clip(recording: Recording, start: float | None, stop: float | None) -> Recording:
    first = float(recording.times[0])
    if start is not None and stop is not None and stop <= start:
        raise RecordingError(f"--to {stop} s is not after --from {start} s")
    if start is not None and start > recording.times[-1] - first:
        raise RecordingError(
            f"--from {start} s is past the recording's end ({recording.duration:.2f} s)"
        )
    clip = recording.between(
        None if start is None else first + start, None if stop is None else first + stop
    )
    if len(clip.times) == 0:
        raise RecordingError("--from and --to leave no frame to play")
    return clip


@contextlib.contextmanager
def _progress(frames: int):
    columns = (
        TextColumn("{task.fields[phase]:>8}"),
        BarColumn(),
        TextColumn("{task.fields[time]:7.2f} / {task.fields[duration]:.2f} s"),
        TextColumn("frame {task.completed:.0f}/{task.total:.0f}"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, transient=False, redirect_stdout=False) as progress:
        task = progress.add_task("play", total=frames, phase="ramp-in", time=0.0, duration=0.0)

        def show(status: Playback) -> None:
            progress.update(
                task,
                completed=status.frame + 1 if status.phase != "ramp-in" else 0,
                phase=status.phase if not status.loops else f"loop {status.loops}",
                time=status.time,
                duration=status.duration,
            )

        yield show


def _wait_home(controller: Controller, stop) -> None:
    while not stop.wait(0.05) and controller.error is None:
        state = controller.state
        if not state.homing and state.tick > 0:
            return


def _play_report(args: argparse.Namespace, status: Playback | None, interrupted: bool) -> int:
    torque = "torque off" if args.release else "servos holding, TORQUE ON"
    for episode in status.guarded if status else ():
        print(f"  guarded: {describe(episode)}")
    if status is not None and status.guarded:
        more = f" (and {status.unkept} more)" if status.unkept else ""
        print(f"  {len(status.guarded)} stretch(es) guarded{more}: limits or speed bounds")
    if interrupted:
        where = f"{status.time:.2f} s, frame {status.frame + 1}" if status else "the start"
        print(f"puppet play: stopped at {where} ({torque})", file=sys.stderr)
        return 130
    end = "home" if args.home else "the last frame"
    print(f"played {args.file} to {end} ({torque})")
    return 0


# ---- plot -----------------------------------------------------------------------------


def cmd_plot(args: argparse.Namespace) -> int:
    recording = read_checked(args.file, "plot")
    puppet = _recording_puppet(recording, args.puppet, args.file)
    unknown = [j for j in recording.joints if j not in (s.joint for s in puppet.servos)]
    if unknown:
        raise RecordingError(
            f"{args.file}: {puppet.name!r} has no servo joint {', '.join(unknown[:3])}"
        )
    output = args.output
    if output.exists() and not args.force:
        raise RecordingError(f"{output}: already exists (give --force to overwrite it)")
    check_new(output, force=True)
    with _replacing(output) as temporary:
        panels = plotting.plot(recording, puppet, temporary)
    print(f"wrote {output}: {panels} panels, {recording.duration:.2f} s of {recording.source}")
    return 0


@contextlib.contextmanager
def _replacing(path: Path):
    """A temporary file beside `path` that replaces it when the block succeeds."""
    try:
        with files.replacing(path) as temporary:
            yield str(temporary)
    except OSError as error:
        raise RecordingError(f"{path}: cannot write it ({error.strerror or error})") from None


# ---- keyframe -------------------------------------------------------------------------


def cmd_keyframe(args: argparse.Namespace) -> int:
    return {"save": _keyframe_save, "list": _keyframe_list, "build": _keyframe_build}[args.action](
        args
    )


def _keyframe_save(args: argparse.Namespace) -> int:

    puppet = load_checked(args.puppet)
    store = KeyframeStore(puppet, args.keyframes)
    store.check_free(args.name, args.force)  # a broken file, or a name taken: before the bus
    chain, _ = open_chain(puppet, args.port)
    with chain:
        chain.connect(configure=False)
        angles = chain.read_angles()
    pose = dict(zip(chain.joints, angles.tolist(), strict=True))
    store.save(args.name, pose, force=args.force)
    print(f"saved keyframe {args.name!r} ({len(pose)} joints) to {store.path}")
    return 0


def _keyframe_list(args: argparse.Namespace) -> int:

    puppet = load_checked(args.puppet)
    store = KeyframeStore(puppet, args.keyframes)
    keyframes = store.load()
    if not keyframes:
        print(f"no keyframes in {store.where}")
        return 0
    table = Table(title=f"keyframes of {puppet.name} ({store.where}), rad")
    table.add_column("joint")
    for name in keyframes:
        table.add_column(name, justify="right")
    for joint in store.layout.joints:
        cells = [f"{pose[joint]:+.3f}" if joint in pose else "-" for pose in keyframes.values()]
        table.add_row(joint, *cells)
    out.print(table)
    return 0


def _keyframe_build(args: argparse.Namespace) -> int:

    puppet = load_checked(args.puppet)
    check_new(args.output, args.force)
    store = KeyframeStore(puppet, args.keyframes)
    recording = build(store, args.names, duration=args.duration, rate_hz=args.rate)
    write_recording(args.output, recording, force=args.force)
    print(
        f"wrote {args.output}: {' -> '.join(args.names)}, {recording.duration:.2f} s, "
        f"{len(recording.times)} rows"
    )
    if "planned" in recording.meta:
        moves = recording.meta["planned"].replace(" ", ", ")
        print(f"planned around what a straight move would hit: {moves}")
    return 0


# ---- resolve --------------------------------------------------------------------------


def cmd_resolve(args: argparse.Namespace) -> int:
    recording = read_checked(args.file, "resolve")
    puppet = _recording_puppet(recording, args.puppet, args.file)
    check_new(args.output, args.force)
    solved = resolve(recording, puppet, str(args.file))
    write_recording(args.output, solved, force=args.force)
    shared = [j for j in solved.joints if j in recording.joints]
    change = {j: float(np.abs(solved.column(j) - recording.column(j)).max()) for j in shared}
    most = max(change, key=change.get) if change else None
    moved = f"; the largest change: {most} {change[most]:.3f} rad" if most else ""
    print(
        f"wrote {args.output}: {len(recording.commands)} commands solved again on "
        f"{puppet.name}, {len(solved.times)} rows{moved}"
    )
    return 0
