"""Recordings: joint angles over time, as CSV (format: README, "Recordings").

    # puppet-recording: 1
    # puppet: marionette
    # joints: l_ankle l_knee ... jaw
    # rate_hz: 100
    # date: 2026-12-16T20:15:03+00:00
    # tool: puppet 0.1.0
    # columns: commanded
    time,l_ankle,l_knee,...,jaw
    0.000000,0.0000000,...

Metadata first, on `#` lines; then the header; then one row per tick, time in s
from the start, angles in rad. pandas reads it with `comment="#"`. Among the
rows, a teleop recording keeps the performer's commands (drag, pin, jog ...),
each on a `# command: <time> <json>` line before the row of the tick that took
it (commands.to_json), so that the performance can be solved again on an
edited puppet (`puppet resolve`).

RecordingWriter writes rows as they come and flushes them at least every
FLUSH_S, so a crash loses at most that much. Every row ends in a newline: a
last line without one is what a crash cut, and read_recording drops it with a
warning. Anything else malformed is a RecordingError naming the file and line.
"""

from __future__ import annotations

import math
import os
import tempfile
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

import numpy as np

from ..control.commands import Command, from_json, to_json

FORMAT = "1"
COMMAND = "# command: "
_ANGLE = "{:.7f}"
FLUSH_S = 0.05  # the writer's flush period: a crash loses at most this (< 100 ms)
SOURCES = ("commanded", "measured", "planned")
REQUIRED = ("puppet", "joints", "columns")


class RecordingError(ValueError):
    """A recording that cannot be read or written; the message names the file."""


class FileExists(RecordingError):
    """The file to write exists, and overwriting it was not asked for."""


class TruncatedRowWarning(UserWarning):
    """The last row of a recording was cut short (by a crash) and was dropped."""


@dataclass(frozen=True)
class Recording:
    """times: (N,) s from the start, strictly increasing; angles: (N, J) rad, the
    columns in `joints` order. source: what the columns are ("commanded", "measured"
    or "planned", a motion built from keyframes). meta: every metadata line.
    commands: (time in s, command) kept beside the angles, in time order."""

    puppet: str
    joints: tuple[str, ...]
    times: np.ndarray
    angles: np.ndarray
    source: str = "commanded"
    rate_hz: float = float("nan")
    meta: dict[str, str] = field(default_factory=dict)
    commands: tuple[tuple[float, Command], ...] = ()

    @property
    def duration(self) -> float:
        """s, from the first row to the last."""
        return float(self.times[-1] - self.times[0]) if len(self.times) else 0.0

    def column(self, joint: str) -> np.ndarray:
        return self.angles[:, self.joints.index(joint)]

    def between(self, start: float | None, stop: float | None) -> Recording:
        """The rows with start <= time <= stop (s), times kept as recorded."""
        keep = np.ones(len(self.times), dtype=bool)
        if start is not None:
            keep &= self.times >= start
        if stop is not None:
            keep &= self.times <= stop
        low = -math.inf if start is None else start
        high = math.inf if stop is None else stop
        return Recording(
            self.puppet,
            self.joints,
            self.times[keep],
            self.angles[keep],
            self.source,
            self.rate_hz,
            dict(self.meta),
            tuple((t, c) for t, c in self.commands if low <= t <= high),
        )


def tool_version() -> str:
    try:
        return f"puppet {metadata.version('puppet')}"
    except metadata.PackageNotFoundError:
        return "puppet (not installed)"


def check_new(path: str | os.PathLike, force: bool = False) -> None:
    """RecordingError unless a new recording can be written at `path` (it does not
    exist, or `force`; its folder exists and is writable). Nothing is created."""
    path = Path(path)
    if path.is_dir():
        raise RecordingError(f"{path}: is a folder, not a file")
    if path.exists() and not force:
        raise FileExists(f"{path}: already exists")
    folder = path.parent
    if not folder.is_dir():
        raise RecordingError(f"{path}: the folder {folder} does not exist")
    if path.exists() and not os.access(path, os.W_OK):
        raise RecordingError(f"{path}: cannot write it (permission denied)")
    try:  # really: root passes os.access even where nothing can be made (/sys)
        handle, probe = tempfile.mkstemp(prefix=f".{path.name}.", dir=folder)
    except OSError as error:
        raise RecordingError(f"{path}: cannot write there ({error.strerror})") from None
    os.close(handle)
    os.unlink(probe)


def create(path: str | os.PathLike, force: bool = False):
    """Open `path` for a new recording: RecordingError if it exists (unless `force`),
    or if it cannot be written. Checked before anything moves."""
    path = Path(path)
    if path.is_dir():
        raise RecordingError(f"{path}: is a folder, not a file")
    try:
        return path.open("w" if force else "x", encoding="utf-8", newline="\n")
    except FileExistsError:
        raise FileExists(f"{path}: already exists") from None
    except OSError as error:
        raise RecordingError(f"{path}: cannot write it: {error.strerror or error}") from None


class RecordingWriter:
    """Rows to a new CSV recording as they come (module docstring).

    joints: column names; source: "commanded", "measured" or "planned"; rate_hz:
    the nominal row rate. `force` overwrites an existing file. Use as a context
    manager, or call close()."""

    def __init__(
        self,
        path: str | os.PathLike,
        puppet: str,
        joints: Sequence[str],
        *,
        rate_hz: float,
        source: str = "commanded",
        force: bool = False,
        clock=time.monotonic,
    ) -> None:
        if source not in SOURCES:
            raise ValueError(f"source must be one of {', '.join(SOURCES)}, not {source!r}")
        self.path, self.joints = Path(path), tuple(joints)
        self.rows = 0
        self._clock = clock
        self._file = create(self.path, force)
        self._last_flush = clock()
        header = {
            "puppet-recording": FORMAT,
            "puppet": puppet,
            "joints": " ".join(self.joints),
            "rate_hz": f"{rate_hz:g}",
            "date": datetime.now(UTC).isoformat(timespec="seconds"),
            "tool": tool_version(),
            "columns": source,
        }
        lines = [f"# {key}: {value}\n" for key, value in header.items()]
        lines.append(",".join(("time", *self.joints)) + "\n")
        self._write("".join(lines))
        self.flush()

    def write(self, t: float, angles: Sequence[float]) -> None:
        """One row: t (s from the start), angles (rad, in `joints` order)."""
        # As Python floats: they check and format several times faster than numpy's.
        values = np.asarray(angles, dtype=float).reshape(-1).tolist()
        if len(values) != len(self.joints) or not all(map(math.isfinite, values)):
            raise RecordingError(f"{self.path}: a row must be {len(self.joints)} finite angles")
        self._write(f"{t:.6f}," + ",".join(map(_ANGLE.format, values)) + "\n")
        self.rows += 1
        if self._clock() - self._last_flush >= FLUSH_S:
            self.flush()

    def write_command(self, t: float, command: Command) -> None:
        """A kept command, taken at t (s from the start), before that tick's row."""
        self._write(f"{COMMAND}{t:.6f} {to_json(command)}\n")

    def _write(self, text: str) -> None:
        try:
            self._file.write(text)
        except OSError as error:
            raise RecordingError(f"{self.path}: cannot write it: {error.strerror}") from None

    def flush(self) -> None:
        """To the OS now: what is flushed survives the process being killed."""
        try:
            self._file.flush()
        except OSError as error:
            raise RecordingError(f"{self.path}: cannot write it: {error.strerror}") from None
        self._last_flush = self._clock()

    def close(self) -> None:
        if not self._file.closed:
            try:
                self.flush()
            finally:
                self._file.close()

    def __enter__(self) -> RecordingWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_recording(path: str | os.PathLike, recording: Recording, force: bool = False) -> None:
    """A whole Recording to a new file (see RecordingWriter)."""
    with RecordingWriter(
        path,
        recording.puppet,
        recording.joints,
        rate_hz=recording.rate_hz,
        source=recording.source,
        force=force,
    ) as writer:
        commands = list(recording.commands)
        for t, row in zip(recording.times, recording.angles, strict=True):
            while commands and commands[0][0] <= t:
                writer.write_command(*commands.pop(0))
            writer.write(float(t), row)


def read_recording(path: str | os.PathLike) -> Recording:
    """Parse and check a recording; RecordingError naming the file and line, or
    TruncatedRowWarning (once) when a crash cut its last row, which is dropped."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise RecordingError(f"{path}: no such file") from None
    except UnicodeDecodeError:
        raise RecordingError(f"{path}: not a recording (not CSV text)") from None
    except OSError as error:
        raise RecordingError(f"{path}: cannot read it: {error.strerror or error}") from None
    lines = text.split("\n")
    cut = lines.pop()  # "" when the file ends in a newline, as every whole row does
    meta, first = _metadata(path, lines)
    joints = _header(path, lines, first, meta)
    rows = lines[first + 1 :]
    if cut:
        warnings.warn(
            f"{path}: line {len(lines) + 1}: the last row was cut short (a crash?); it was dropped",
            TruncatedRowWarning,
            stacklevel=2,
        )
    table, commands = _rows(path, rows, first + 2, len(joints) + 1)
    rate = _number(meta.get("rate_hz", "nan"))
    return Recording(
        meta["puppet"], joints, table[:, 0], table[:, 1:], meta["columns"], rate, meta, commands
    )


def _metadata(path: Path, lines: list[str]) -> tuple[dict[str, str], int]:
    meta: dict[str, str] = {}
    k = 0
    while k < len(lines) and lines[k].startswith("#"):
        key, sep, value = lines[k][1:].partition(":")
        if not sep:
            raise RecordingError(f"{path}: line {k + 1}: metadata must be '# key: value'")
        meta[key.strip()] = value.strip()
        k += 1
    if "puppet-recording" not in meta:
        raise RecordingError(
            f"{path}: not a puppet recording (no '# puppet-recording: {FORMAT}' line)"
        )
    for key in REQUIRED:
        if not meta.get(key):
            raise RecordingError(f"{path}: the metadata has no '{key}'")
    if meta["columns"] not in SOURCES:
        raise RecordingError(
            f"{path}: columns must be one of {', '.join(SOURCES)}, not {meta['columns']!r}"
        )
    return meta, k


def _header(path: Path, lines: list[str], k: int, meta: dict[str, str]) -> tuple[str, ...]:
    if k >= len(lines):
        raise RecordingError(f"{path}: no header row after the metadata")
    names = [name.strip() for name in lines[k].split(",")]
    if names[0] != "time" or len(names) < 2:
        raise RecordingError(f"{path}: line {k + 1}: the header must be time,<joint>,...")
    joints = tuple(names[1:])
    if len(set(joints)) != len(joints) or "" in joints:
        raise RecordingError(f"{path}: line {k + 1}: joint names must be unique and non-empty")
    if tuple(meta["joints"].split()) != joints:
        raise RecordingError(f"{path}: line {k + 1}: the header's joints are not the metadata's")
    return joints


def _rows(path: Path, rows: list[str], first_line: int, width: int):
    table = np.empty((len(rows), width))
    commands: list[tuple[float, Command]] = []
    previous, count = -math.inf, 0
    for n, line in enumerate(rows):
        where = f"{path}: line {first_line + n}"
        if line.startswith("#"):
            commands.append(_command(where, line))
            continue
        fields = line.split(",")
        if len(fields) != width:
            raise RecordingError(f"{where}: {len(fields)} fields, the header has {width}")
        values = [_number(f) for f in fields]
        if not all(math.isfinite(v) for v in values):
            raise RecordingError(f"{where}: not a finite number: {line[:60]!r}")
        if not values[0] > previous:
            raise RecordingError(f"{where}: time {values[0]} s does not increase")
        previous = values[0]
        table[count] = values
        count += 1
    if count == 0:
        raise RecordingError(f"{path}: no rows")
    return table[:count], tuple(commands)


def _command(where: str, line: str) -> tuple[float, Command]:
    if not line.startswith(COMMAND):
        raise RecordingError(f"{where}: among the rows, a '#' line must be '{COMMAND}<t> <json>'")
    stamp, _, text = line[len(COMMAND) :].partition(" ")
    t = _number(stamp)
    if not math.isfinite(t):
        raise RecordingError(f"{where}: command time {stamp!r} is not a number")
    try:
        return t, from_json(text)
    except ValueError as error:
        raise RecordingError(f"{where}: {error}") from None


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan
