"""Keyframes: named poses kept in a TOML file, and motions built from them.

The file sits beside the puppet's description (`marionette.toml` ->
`marionette.keyframes.toml`) unless one is named (`--keyframes`):

    [wave_up]
    l_shoulder_pitch = -1.2   # rad, one entry per servo joint
    ...

Saving rewrites the file through a temporary one and a rename, so a crash or
a full disk never loses the keyframes already there; an existing name is
replaced only when asked (`force`). A motion from keyframes is a Recording of
"planned" columns: rest-to-rest ruckig moves (puppet.trajectory.plan_moves)
within each servo's velocity and acceleration limits.
"""

from __future__ import annotations

import math
import os
import tempfile
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import tomli_w

from .description import DescriptionError, Puppet
from .joints import JointLayout
from .recording import Recording
from .trajectory import minimum_duration, plan_moves

SUFFIX = ".keyframes.toml"


def default_path(puppet: Puppet) -> Path:
    """The keyframe file beside the puppet's description."""
    return puppet.path.with_name(puppet.path.name.removesuffix(".toml") + SUFFIX)


class KeyframeStore:
    """The keyframes of `puppet` in `path` (default: beside its description)."""

    def __init__(self, puppet: Puppet, path: str | os.PathLike | None = None) -> None:
        self.puppet = puppet
        self.layout = JointLayout.of(puppet)
        self.path = Path(path) if path is not None else default_path(puppet)

    def load(self) -> dict[str, dict[str, float]]:
        """Every keyframe, checked: name -> {joint: rad}. {} when the file is absent."""
        if not self.path.exists():
            return {}
        try:
            data = tomllib.loads(self.path.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as error:
            raise DescriptionError(f"{self.path}: invalid TOML: {error}") from None
        except (OSError, UnicodeDecodeError) as error:
            raise DescriptionError(f"{self.path}: cannot read it: {error}") from None
        return {name: self._checked(name, pose) for name, pose in data.items()}

    def _checked(self, name: str, pose) -> dict[str, float]:
        layout = self.layout
        if not isinstance(pose, dict):
            raise DescriptionError(f"{self.path}: [{name}] must be a table of joint angles")
        for joint, angle in pose.items():
            where = f"{self.path}: [{name}] {joint}"
            if joint not in layout.joints:
                raise DescriptionError(f"{where}: {self.puppet.name} has no servo joint {joint!r}")
            if isinstance(angle, bool) or not isinstance(angle, int | float):
                raise DescriptionError(f"{where}: must be an angle in rad, not {angle!r}")
            k = layout.slot(joint)
            if not (
                math.isfinite(angle) and layout.lower[k] - 1e-9 <= angle <= layout.upper[k] + 1e-9
            ):
                raise DescriptionError(
                    f"{where}: {angle} rad is outside the joint's range "
                    f"[{layout.lower[k]:.4f}, {layout.upper[k]:.4f}]"
                )
        return {joint: float(angle) for joint, angle in pose.items()}

    def get(self, name: str) -> dict[str, float]:
        keyframes = self.load()
        if name not in keyframes:
            known = ", ".join(keyframes) or "none yet"
            raise DescriptionError(f"{self.path}: no keyframe {name!r} (known: {known})")
        return keyframes[name]

    def save(self, name: str, pose: Mapping[str, float], force: bool = False) -> None:
        """Keep `pose` ({joint: rad}) as `name`; DescriptionError if the name is taken
        (unless `force`) or the file cannot be written. The old file stays whole."""
        if not name or not name.replace("_", "").replace("-", "").isalnum():
            raise DescriptionError(f"keyframe name {name!r}: use letters, digits, '_' and '-' only")
        keyframes = self.load()
        if name in keyframes and not force:
            raise DescriptionError(
                f"{self.path}: keyframe {name!r} exists (give --force to replace it)"
            )
        keyframes[name] = self._checked(name, dict(pose))
        self._write(keyframes)

    def _write(self, keyframes: dict[str, dict[str, float]]) -> None:
        folder = self.path.parent
        try:
            handle, temporary = tempfile.mkstemp(prefix=f".{self.path.name}.", dir=folder)
        except OSError as error:
            raise DescriptionError(
                f"{self.path}: cannot write keyframes there ({error.strerror}); "
                "name another file with --keyframes"
            ) from None
        try:
            with os.fdopen(handle, "wb") as file:
                file.write(f"# keyframes of {self.puppet.name} (rad)\n".encode())
                tomli_w.dump(keyframes, file)
            os.replace(temporary, self.path)
        except OSError as error:
            Path(temporary).unlink(missing_ok=True)
            raise DescriptionError(f"{self.path}: cannot write it: {error.strerror}") from None

    def vector(self, name: str, around: np.ndarray | None = None) -> np.ndarray:
        """Keyframe `name` as a servo vector (rad); joints it does not name take
        `around` (default: NaN, they hold)."""
        pose = self.get(name)
        vector = np.full(len(self.layout.joints), np.nan) if around is None else around.copy()
        for joint, angle in pose.items():
            vector[self.layout.slot(joint)] = angle
        return vector


def build(
    store: KeyframeStore,
    names: Sequence[str],
    *,
    duration: float | None = None,
    rate_hz: float = 100.0,
) -> Recording:
    """A motion through keyframes `names` (at least two), as a "planned" Recording.

    Joints a keyframe does not name keep the previous keyframe's angle (home's in
    the first). duration: total s, spread over the moves in proportion to their
    shortest times; DescriptionError if it is shorter than the shortest motion."""
    if len(names) < 2:
        raise DescriptionError("a motion needs at least two keyframes")
    layout = store.layout
    home = layout.from_model(np.zeros(len(layout.joints)), store.puppet.home)
    for joint, angle in store.puppet.direct_home.items():
        home[layout.slot(joint)] = angle
    waypoints = [store.vector(names[0], home)]
    for name in names[1:]:
        waypoints.append(store.vector(name, waypoints[-1]))
    points = np.array(waypoints)
    shortest = [
        minimum_duration(a, b, layout.speed, layout.acceleration)
        for a, b in zip(points[:-1], points[1:], strict=True)
    ]
    durations = None
    if duration is not None:
        total = sum(shortest)
        if duration < total - 1e-9:
            raise DescriptionError(
                f"--duration {duration} s is too short: the joints' limits need {total:.2f} s"
            )
        durations = [
            duration * s / total if total > 0 else duration / len(shortest) for s in shortest
        ]
    trajectory = plan_moves(points, layout.speed, layout.acceleration, rate_hz, durations)
    return Recording(
        store.puppet.name,
        layout.joints,
        trajectory.times,
        trajectory.vectors,
        "planned",
        rate_hz,
        {"keyframes": " ".join(names)},
    )
