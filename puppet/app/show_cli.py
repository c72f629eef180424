"""`puppet show render|play|new`: shows (puppet.performance.show) from the command line.

    puppet show new hello.show.toml --audio hello.wav [--puppet marionette]
    puppet show render marionette-hello -o hello.csv      # a "planned" recording
    puppet show play marionette-hello --port sim [--no-audio] [--loop]

SHOW is a show file, or the name of a bundled one (marionette-hello). `play`
renders the show, ramps in to its first pose, then starts the audio and clocks
the motion to the audio's playback position (puppet.performance.audio.AudioClock), so that
they never drift apart; with no sound output it warns and plays on the host's
clock, as --no-audio does. The guards of `puppet play` hold throughout.
"""

from __future__ import annotations

import argparse
import sys
import time
from importlib import resources
from pathlib import Path

from ..control.controller import Controller
from ..control.wiring import open_chain
from ..description import Puppet, bundled
from ..performance.audio import AudioClock, read_audio
from ..performance.keyframes import KeyframeStore
from ..performance.playback import describe, trajectory_of
from ..performance.recording import Recording, check_new, write_recording
from ..performance.show import Show, ShowError, load_show, save_show
from ..performance.show_render import ShowRenderer
from .common import UsageError, load_checked, stop_on_signals

SUFFIX = ".show.toml"


def add_commands(commands, puppets: str) -> None:
    """The parsers of `show render`, `show play` and `show new`."""
    show = commands.add_parser("show", help="shows: cues on a timeline synced to audio")
    actions = show.add_subparsers(dest="action", required=True, metavar="ACTION")
    render = actions.add_parser("render", help="write the whole show as a recording (CSV)")
    render.add_argument("show", help="a show file, or a bundled show's name")
    render.add_argument("-o", "--output", required=True, help="the recording to write")
    render.add_argument("--force", action="store_true", help="overwrite --output")
    play = actions.add_parser("play", help="play the show: the audio and the motion in sync")
    play.add_argument("show", help="a show file, or a bundled show's name")
    play.add_argument("--port", help='device path, or "sim" (default: the description\'s)')
    play.add_argument("--no-audio", action="store_true", help="the motion only")
    play.add_argument("--loop", action="store_true", help="again and again, until Ctrl-C")
    play.add_argument("--release", action="store_true", help="torque off at the end")
    new = actions.add_parser("new", help="an empty show for an audio file")
    new.add_argument("show", help="the show file to make (NAME.show.toml)")
    new.add_argument("--audio", required=True, help="WAV, FLAC or OGG")
    new.add_argument("--puppet", default="marionette", help=puppets)
    new.add_argument("--force", action="store_true", help="overwrite the show if it exists")
    for parser in (render, play):
        parser.add_argument("--keyframes", help="keyframe file (default: the puppet's)")


def show_path(text: str) -> Path:
    """A show file's path, or the bundled show of that name."""
    path = Path(text)
    if path.exists() or path.parent != Path() or text.endswith(".toml"):
        return path
    shipped = Path(str(resources.files("puppet") / "models" / f"{text}{SUFFIX}"))
    return shipped if shipped.is_file() else path


def load_for_play(text: str, keyframes: str | None = None) -> tuple[Show, Puppet, ShowRenderer]:
    """The show, its puppet and a renderer, everything checked; ShowError if not."""

    show = load_show(show_path(text))
    name = show.puppet
    if name.endswith(".toml"):  # a description beside the show
        name = str(show.path.parent / name)
    elif name not in bundled():
        raise ShowError(f"{show.path}: puppet {name!r} is neither bundled nor a .toml file")
    puppet = load_checked(name)
    return show, puppet, ShowRenderer(show, puppet, KeyframeStore(puppet, keyframes))


def cmd_show(args: argparse.Namespace) -> int:
    return {"render": _render, "play": _play, "new": _new}[args.action](args)


def _render(args: argparse.Namespace) -> int:
    show, _, renderer = load_for_play(args.show, args.keyframes)
    check_new(args.output, args.force)
    recording = renderer.render()
    write_recording(args.output, recording, force=args.force)
    print(
        f"wrote {args.output}: {show.path.name}, {len(show.cues)} cues, "
        f"{recording.duration:.2f} s at {recording.rate_hz:g} Hz"
    )
    return 0


def _new(args: argparse.Namespace) -> int:

    path = Path(args.show)
    if path.exists() and not args.force:
        raise UsageError(f"{path}: exists (give --force to replace it)")
    puppet = load_checked(args.puppet)
    audio = Path(args.audio)
    track = read_audio(audio)
    try:
        relative = audio.resolve().relative_to(path.resolve().parent)
    except ValueError:
        relative = audio.resolve()
    name = puppet.name if puppet.name in bundled() else str(puppet.path.resolve())
    show = Show(path, name, str(relative), None, None, None, (), track)
    save_show(show)
    print(f"wrote {path}: {track.duration:.2f} s of {audio.name}, no cues yet")
    return 0


def _play(args: argparse.Namespace) -> int:
    """Render, ramp in, then the audio and the motion together (module docstring)."""

    show, puppet, renderer = load_for_play(args.show, args.keyframes)
    recording = renderer.render()
    chain, _ = open_chain(puppet, args.port)
    controller = Controller(puppet, chain, realtime=True)
    trajectory = trajectory_of(recording, controller.layout, puppet.name)
    track = None if args.no_audio else show.track
    try:
        with stop_on_signals() as stop:
            controller.start()
            print(f"playing {show.path.name} on {puppet.name} ({recording.duration:.2f} s); "
                  "Ctrl-C holds the pose", file=sys.stderr, flush=True)  # fmt: skip
            passes = 0
            while not stop.is_set():
                drift = play_once(controller, trajectory, track, stop)
                passes += 1
                print(f"  pass {passes}: motion and audio apart by at most {1000 * drift:.1f} ms")
                if not args.loop:
                    break
            time.sleep(3 * controller.period)  # the hold reaches the servos
            controller.stop(torque_off=args.release)
    finally:
        chain.close(torque_off=args.release)
    status = controller.state.playback
    for episode in status.guarded if status else ():
        print(f"  guarded: {describe(episode)}")
    if stop.is_set():
        print("puppet show play: stopped (the pose holds)", file=sys.stderr)
        return 130
    print(f"played {show.path.name} ({'torque off' if args.release else 'TORQUE ON'})")
    return 0


def play_once(
    controller: Controller, trajectory, track, stop, poll: float = 0.01, samples=None
) -> float:
    """One pass: the ramp-in, then the audio started and the motion clocked to it,
    until the end or `stop`. Returns the drift (s): the most the playback's time at
    a tick differed from where the audio was at that tick's time (the audio's
    position now, less the time since the tick); `samples`, a list, gets each
    (audio s, difference s) as it is measured."""
    clock = AudioClock(track)
    if clock.warning:
        print(f"puppet show play: warning: {clock.warning}", file=sys.stderr)
    before = controller.state.playback
    controller.play(trajectory, clock=clock.position)
    drift, started = 0.0, 0.0
    try:
        while not stop.wait(poll):
            if controller.error is not None:
                raise ShowError(f"the control loop stopped: {controller.error}")
            status = controller.state.playback
            if status is None or status is before:
                continue
            if status.phase == "playing" and not started:
                clock.start(0.0)
                started = controller.clock()
            elif started and status.phase == "playing":
                state = controller.state  # a tick after the audio began, and its playback
                heard = clock.position() - (controller.clock() - state.time)
                ended = status.time >= trajectory.duration - 1e-9  # it holds the end there
                if state.playback is status and state.time > started and not ended:
                    drift = max(drift, abs(heard - status.time))
                    if samples is not None:
                        samples.append((heard, heard - status.time))
            if not status.active:
                break
    finally:
        clock.stop()
        controller.hold()
    return drift


def recording_of(text: str, keyframes: str | None = None) -> Recording:
    """The show named or at `text`, rendered."""
    return load_for_play(text, keyframes)[2].render()
