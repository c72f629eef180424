"""Shows: a timeline of cues synced to an audio track, kept in a TOML file.

    version = 1
    puppet = "marionette"
    audio = "hello.wav"        # WAV, FLAC or OGG, relative to the show file
    duration = 6.0             # optional: s (default: the audio's length)
    start = "rest"             # optional start keyframe (default: home)

    [lipsync]                  # optional: a joint that follows the audio's loudness
    joint = "jaw"
    closed = 0.0               # rad, at silence
    open = 0.4                 # rad, at the loudest

    [[cue]]
    time = 1.0                 # s from the start of the audio
    keyframe = "wave_up"       # a keyframe of the puppet (joints it does not name hold)
    ease = "ease-in-out"       # linear | ease-in | ease-out | ease-in-out | step

    [[cue]]
    time = 2.5
    drag = { link = "r_hand", position = [0.07, -0.12, 0.2] }  # world, m
    pins = ["l_foot", "r_foot"]  # pinned from this cue on (default: as before)

    [[cue]]
    time = 4.0
    pose = { l_elbow = -0.8, head_pan = 0.3 }   # rad: a pose of its own (others hold)

A cue is a keyframe cue, a pose cue (the angles in the show itself, as the web
timeline adds them), or an IK cue (`drag`: where a link is at that time, the body
solved around it with the pins). `load_show` checks the file on its own
(keys, types, times within the show, the audio readable); `check_show` checks it
against the puppet (keyframes, links, joints). Every refusal is a ShowError of
one line naming the file and the cue or key. Saving (`save_show`) goes through a
temporary file and a rename, so the show already there is never lost.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import tomlkit

from .. import files
from ..description import DescriptionError
from .audio import Audio, AudioError, read_audio

VERSION = 1
EASES = ("linear", "ease-in", "ease-out", "ease-in-out", "step")
TOP_KEYS = {"version", "puppet", "audio", "duration", "start", "lipsync", "cue"}
CUE_KEYS = {"time", "keyframe", "pose", "drag", "ease", "pins"}
LIPSYNC_KEYS = {"joint", "closed", "open"}
DRAG_KEYS = {"link", "position"}


class ShowError(DescriptionError):
    """A show that cannot be played; the message names the file and the cue or key."""


@dataclass(frozen=True)
class Drag:
    """An IK cue's target: `link`'s origin at `position` (world frame, m)."""

    link: str
    position: tuple[float, float, float]


@dataclass(frozen=True)
class Cue:
    """What the puppet does at `time` (s): reach `keyframe` or `pose` ({joint: rad}), or
    have `drag` done; with `ease` on the way there; `pins` from then on (None: as
    before)."""

    time: float
    keyframe: str | None = None
    drag: Drag | None = None
    ease: str = "ease-in-out"
    pins: tuple[str, ...] | None = None
    pose: tuple[tuple[str, float], ...] | None = None

    def describe(self) -> str:
        """The cue in a few words: "cue at 2.5 s (keyframe wave_up)"."""
        if self.keyframe:
            what = f"keyframe {self.keyframe}"
        elif self.pose is not None:
            what = f"pose of {len(self.pose)} joints"
        else:
            what = f"drag {self.drag.link}"
        return f"cue at {self.time:g} s ({what})"


@dataclass(frozen=True)
class Lipsync:
    """`joint` from `closed` (rad, silence) to `open` (rad, the loudest)."""

    joint: str
    closed: float
    open: float


@dataclass(frozen=True)
class Show:
    """A show file's contents (module docstring); cues in time order. `path` is where
    it was read from (the audio is relative to it)."""

    path: Path
    puppet: str
    audio: str | None = None
    duration: float | None = None
    start: str | None = None
    lipsync: Lipsync | None = None
    cues: tuple[Cue, ...] = ()
    track: Audio | None = field(default=None, compare=False, repr=False)

    @property
    def length(self) -> float:
        """s: `duration` if given, else the audio's."""
        if self.duration is not None:
            return self.duration
        return self.track.duration if self.track is not None else 0.0

    @property
    def audio_path(self) -> Path | None:
        return None if self.audio is None else (self.path.parent / self.audio)

    def with_cues(self, cues: Sequence[Cue]) -> Show:
        """The same show with `cues` (sorted by time)."""
        return replace(self, cues=tuple(sorted(cues, key=lambda c: c.time)))


def load_show(path: str | Path) -> Show:
    """The show at `path`, checked on its own (module docstring); ShowError if not."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ShowError(f"{path}: no such show file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ShowError(f"{path}: cannot read it: {error}") from None
    try:
        data = tomlkit.parse(text).unwrap()
    except tomlkit.exceptions.ParseError as error:
        raise ShowError(f"{path}: invalid TOML: {error}") from None
    return parse_show(path, data)


def parse_show(path: Path, data: dict) -> Show:
    """A Show from a show file's TOML table; ShowError naming the key or cue."""
    _unknown(path, "", data, TOP_KEYS)
    version = data.get("version", VERSION)
    if version != VERSION or isinstance(version, bool):
        raise ShowError(f"{path}: version {version!r}: this puppet reads show version {VERSION}")
    puppet = _text(path, "puppet", data.get("puppet"))
    audio = data.get("audio")
    track = None
    if audio is not None:
        audio = _text(path, "audio", audio)
        try:
            track = read_audio(path.parent / audio)
        except AudioError as error:
            raise ShowError(f"{path}: audio: {error}") from None
    duration = data.get("duration")
    if duration is not None:
        duration = _number(path, "duration", duration)
        if duration <= 0:
            raise ShowError(f"{path}: duration = {duration}: must be > 0 (s)")
    elif track is None:
        raise ShowError(f"{path}: give audio = FILE, or duration = S for a show without sound")
    start = data.get("start")
    start = None if start is None else _text(path, "start", start)
    lipsync = _lipsync(path, data["lipsync"]) if "lipsync" in data else None
    if lipsync is not None and track is None:
        raise ShowError(f"{path}: [lipsync] needs the show's audio")
    show = Show(path, puppet, audio, duration, start, lipsync, (), track)
    raw = data.get("cue", [])
    if not isinstance(raw, list):
        raise ShowError(f"{path}: cue must be an array of tables ([[cue]])")
    cues = [_cue(path, k + 1, entry, show.length) for k, entry in enumerate(raw)]
    times = sorted(c.time for c in cues)
    for a, b in zip(times, times[1:], strict=False):
        if b - a < 1e-6:
            raise ShowError(f"{path}: two cues at {a:g} s")
    return show.with_cues(cues)


def _cue(path: Path, number: int, entry, length: float) -> Cue:
    where = f"{path}: cue {number}"
    if not isinstance(entry, dict):
        raise ShowError(f"{where}: must be a table")
    _unknown(path, f"cue {number}", entry, CUE_KEYS)
    if "time" not in entry:
        raise ShowError(f"{where}: has no time")
    time = _number(path, f"cue {number} time", entry["time"])
    where = f"{path}: cue {number} (at {time:g} s)"
    if not 0 <= time <= length + 1e-9:
        raise ShowError(f"{where}: outside the show (0 to {length:g} s)")
    if sum(key in entry for key in ("keyframe", "pose", "drag")) != 1:
        raise ShowError(
            f"{where}: give one of keyframe = NAME, pose = {{JOINT = RAD, ...}} or "
            "drag = {link, position}"
        )
    ease = entry.get("ease", "ease-in-out")
    if ease not in EASES:
        raise ShowError(f"{where}: ease {ease!r} is not one of {', '.join(EASES)}")
    pins = entry.get("pins")
    if pins is not None:
        if not isinstance(pins, list) or not all(isinstance(p, str) and p for p in pins):
            raise ShowError(f"{where}: pins must be a list of link names")
        pins = tuple(pins)
    keyframe = entry.get("keyframe")
    if keyframe is not None:
        keyframe = _text(path, f"cue {number} keyframe", keyframe)
    drag = _drag(path, where, entry["drag"]) if "drag" in entry else None
    pose = _pose(where, entry["pose"]) if "pose" in entry else None
    return Cue(time, keyframe, drag, ease, pins, pose)


def _pose(where: str, entry) -> tuple[tuple[str, float], ...]:
    if not isinstance(entry, dict) or not entry:
        raise ShowError(f"{where}: pose must be a table of joint angles (rad)")
    for joint, angle in entry.items():
        if not _is_number(angle) or not math.isfinite(angle):
            raise ShowError(f"{where}: pose {joint} = {angle!r}: must be an angle in rad")
    return tuple((joint, float(angle)) for joint, angle in entry.items())


def _drag(path: Path, where: str, entry) -> Drag:
    if not isinstance(entry, dict) or set(entry) != DRAG_KEYS:
        raise ShowError(f"{where}: drag must be {{ link = NAME, position = [X, Y, Z] }}")
    link = entry["link"]
    position = entry["position"]
    if not isinstance(link, str) or not link:
        raise ShowError(f"{where}: drag link must be a link name")
    if not (
        isinstance(position, list)
        and len(position) == 3
        and all(_is_number(v) and math.isfinite(v) for v in position)
    ):
        raise ShowError(f"{where}: drag position must be [X, Y, Z] in m (world frame)")
    return Drag(link, tuple(float(v) for v in position))


def _lipsync(path: Path, entry) -> Lipsync:
    if not isinstance(entry, dict):
        raise ShowError(f"{path}: [lipsync] must be a table of joint, closed, open")
    _unknown(path, "lipsync", entry, LIPSYNC_KEYS)
    for key in LIPSYNC_KEYS:
        if key not in entry:
            raise ShowError(f"{path}: [lipsync] has no {key}")
    joint = _text(path, "lipsync joint", entry["joint"])
    closed = _number(path, "lipsync closed", entry["closed"])
    opened = _number(path, "lipsync open", entry["open"])
    return Lipsync(joint, closed, opened)


def _unknown(path: Path, where: str, entry: dict, known: set[str]) -> None:
    extra = sorted(set(entry) - known)
    if extra:
        place = f" [{where}]" if where else ""
        raise ShowError(
            f"{path}:{place} unknown key {extra[0]!r} (known: {', '.join(sorted(known))})"
        )


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _number(path: Path, key: str, value) -> float:
    if not _is_number(value) or not math.isfinite(value):
        raise ShowError(f"{path}: {key} = {value!r}: must be a number")
    return float(value)


def _text(path: Path, key: str, value) -> str:
    if not isinstance(value, str) or not value:
        raise ShowError(f"{path}: {key} = {value!r}: must be a name (text)")
    return value


def check_show(show: Show, puppet, keyframes: set[str]) -> None:
    """ShowError unless every name in the show is the puppet's: the start and the
    keyframe cues among `keyframes`, links among its model's, the lipsync joint
    among its servo joints with its angles in range."""
    where = show.path
    if show.puppet != puppet.name:
        raise ShowError(f"{where}: the show is for {show.puppet!r}, not {puppet.name!r}")
    known = ", ".join(sorted(keyframes)) or "none"
    if show.start is not None and show.start not in keyframes:
        raise ShowError(f"{where}: start: no keyframe {show.start!r} (known: {known})")
    links = set(puppet.model.link_names)
    for cue in show.cues:
        if cue.keyframe is not None and cue.keyframe not in keyframes:
            raise ShowError(f"{where}: {cue.describe()}: no keyframe {cue.keyframe!r} ({known})")
        if cue.pose is not None:
            _check_pose(show, cue, puppet)
        for link in ([cue.drag.link] if cue.drag else []) + list(cue.pins or ()):
            if link not in links and link != "com":
                raise ShowError(f"{where}: {cue.describe()}: {puppet.name} has no link {link!r}")
    if show.lipsync is not None:
        _check_lipsync(show, puppet)


def _check_pose(show: Show, cue: Cue, puppet) -> None:
    from ..control.joints import JointLayout

    layout = JointLayout.of(puppet)
    for joint, angle in cue.pose:
        if joint not in layout.joints:
            raise ShowError(
                f"{show.path}: {cue.describe()}: {puppet.name} has no servo joint {joint!r}"
            )
        k = layout.slot(joint)
        if not layout.lower[k] - 1e-9 <= angle <= layout.upper[k] + 1e-9:
            raise ShowError(
                f"{show.path}: {cue.describe()}: {joint} = {angle} rad is outside its range "
                f"[{layout.lower[k]:.3f}, {layout.upper[k]:.3f}]"
            )


def _check_lipsync(show: Show, puppet) -> None:
    from ..control.joints import JointLayout

    layout = JointLayout.of(puppet)
    sync = show.lipsync
    if sync.joint not in layout.joints:
        raise ShowError(f"{show.path}: [lipsync] joint {sync.joint!r} is not a servo joint")
    k = layout.slot(sync.joint)
    for key, angle in (("closed", sync.closed), ("open", sync.open)):
        if not layout.lower[k] - 1e-9 <= angle <= layout.upper[k] + 1e-9:
            raise ShowError(
                f"{show.path}: [lipsync] {key} = {angle} rad is outside {sync.joint}'s range "
                f"[{layout.lower[k]:.3f}, {layout.upper[k]:.3f}]"
            )


def show_document(show: Show) -> tomlkit.TOMLDocument:
    """The show as a TOML document (the file format of the module docstring)."""
    document = tomlkit.document()
    document.add(tomlkit.comment(f"a show of {show.puppet} (puppet show play FILE)"))
    document["version"] = VERSION
    document["puppet"] = show.puppet
    for key in ("audio", "duration", "start"):
        if getattr(show, key) is not None:
            document[key] = getattr(show, key)
    if show.lipsync is not None:
        sync = show.lipsync
        document["lipsync"] = {"joint": sync.joint, "closed": sync.closed, "open": sync.open}
    cues = tomlkit.aot()
    for cue in show.cues:
        entry = tomlkit.table()
        entry["time"] = round(cue.time, 4)
        if cue.keyframe is not None:
            entry["keyframe"] = cue.keyframe
        elif cue.pose is not None:
            pose = tomlkit.inline_table()
            pose.update({joint: round(angle, 5) for joint, angle in cue.pose})
            entry["pose"] = pose
        else:
            drag = tomlkit.inline_table()
            drag.update(
                {"link": cue.drag.link, "position": [round(v, 5) for v in cue.drag.position]}
            )
            entry["drag"] = drag
        entry["ease"] = cue.ease
        if cue.pins is not None:
            entry["pins"] = list(cue.pins)
        cues.append(entry)
    if show.cues:
        document["cue"] = cues
    return document


def save_show(show: Show, path: str | Path | None = None) -> Path:
    """Write the show (to `path`, default its own) through a temporary file and a rename;
    ShowError if it cannot be written (the old file stays whole)."""
    path = Path(path or show.path)
    try:
        with files.replacing(path) as temporary:
            temporary.write_text(tomlkit.dumps(show_document(show)), encoding="utf-8")
    except OSError as error:
        raise ShowError(
            f"{path}: cannot write the show there ({error.strerror or error})"
        ) from None
    return path
