"""Keyframes: named poses kept in a TOML file, and motions built from them.

Where they are kept: in the file named (`--keyframes`); else beside the
puppet's description (`marionette.toml` -> `marionette.keyframes.toml`), or,
for a bundled puppet, in the user's data folder (puppet.files.user_folder:
`keyframes/marionette.keyframes.toml`), read together with the keyframes the
package ships, which are never written:

    [wave_up]
    l_shoulder_pitch = -1.2   # rad, one entry per servo joint
    ...

Saving keeps the file's comments and layout (tomlkit), and rewrites it through
a temporary one and a rename, so a crash or a full disk never loses the
keyframes already there; an existing name (the package's too) is replaced only
when asked (`force`). A motion from keyframes is a Recording of "planned"
columns: rest-to-rest ruckig moves (puppet.control.trajectory.plan_moves) within each
servo's velocity and acceleration limits, and around the scene and the puppet
itself where a straight move would collide (puppet.performance.planning).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import tomlkit

from .. import files
from ..control.joints import JointLayout
from ..control.trajectory import Trajectory, minimum_duration, plan_moves
from ..description import DescriptionError, Puppet, is_bundled, read_toml
from .recording import Recording

SUFFIX = ".keyframes.toml"


class KeyframeExists(DescriptionError):
    """A keyframe of that name exists, and replacing it was not asked for."""


def default_path(puppet: Puppet) -> Path:
    """The keyframe file beside the puppet's description."""
    return puppet.path.with_name(puppet.path.name.removesuffix(".toml") + SUFFIX)


class KeyframeStore:
    """The keyframes of `puppet`: `path`, where saves go (module docstring), and for a
    bundled puppet `shipped`, the package's own (read-only; None otherwise)."""

    def __init__(self, puppet: Puppet, path: str | os.PathLike | None = None) -> None:
        self.puppet = puppet
        self.layout = JointLayout.of(puppet)
        self.shipped: Path | None = None
        if path is not None:
            self.path = Path(path)
        elif is_bundled(puppet):
            self.shipped = default_path(puppet)
            self.path = files.user_folder("keyframes") / self.shipped.name
        else:
            self.path = default_path(puppet)

    def load(self) -> dict[str, dict[str, float]]:
        """Every keyframe, checked: name -> {joint: rad}; the user's over the package's
        of the same name. {} when there are none."""
        keyframes = {} if self.shipped is None else self._read(self.shipped)
        keyframes.update(self._read(self.path))
        return keyframes

    def _read(self, path: Path) -> dict[str, dict[str, float]]:
        if not path.exists():
            return {}
        data = read_toml(path)
        return {name: self._checked(name, pose, path) for name, pose in data.items()}

    def _checked(self, name: str, pose, path: Path) -> dict[str, float]:
        layout = self.layout
        if not isinstance(pose, dict):
            raise DescriptionError(f"{path}: [{name}] must be a table of joint angles")
        for joint, angle in pose.items():
            where = f"{path}: [{name}] {joint}"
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
        """Keep `pose` ({joint: rad}) as `name` in `path`; DescriptionError if the name is
        taken (unless `force`) or the file cannot be written. The old file stays whole."""
        self.check_free(name, force)
        pose = self._checked(name, dict(pose), self.path)
        document = self._document()
        document[name] = {joint: angle for joint, angle in pose.items()}
        self._write(document)

    def check_free(self, name: str, force: bool = False) -> None:
        """DescriptionError unless `name` is a keyframe name that is free (or `force`)."""
        if not name or not name.replace("_", "").replace("-", "").isalnum():
            raise DescriptionError(f"keyframe name {name!r}: use letters, digits, '_' and '-' only")
        if force or name not in self.load():
            return
        where = self.path if name in self._read(self.path) else self.shipped
        raise KeyframeExists(f"{where}: keyframe {name!r} exists")

    @property
    def where(self) -> str:
        """Where the keyframes are read from, for a user."""
        if self.shipped is None:
            return str(self.path)
        return f"{self.shipped} and {self.path}"

    def _document(self) -> tomlkit.TOMLDocument:
        """The file's TOML as tomlkit keeps it (comments and all), or a new one."""
        if not self.path.exists():
            document = tomlkit.document()
            document.add(tomlkit.comment(f"keyframes of {self.puppet.name} (rad)"))
            return document
        self._read(self.path)  # checked: a broken file is named, not overwritten
        return tomlkit.parse(self.path.read_text(encoding="utf-8"))

    def _write(self, document: tomlkit.TOMLDocument) -> None:
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with files.replacing(self.path) as temporary:
                temporary.write_text(tomlkit.dumps(document), encoding="utf-8")
        except OSError as error:
            raise DescriptionError(
                f"{self.path}: cannot write keyframes there ({error.strerror or error}); "
                "name another keyframe file"
            ) from None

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
    timeout: float = 5.0,
) -> Recording:
    """A motion through keyframes `names` (at least two), as a "planned" Recording.

    Joints a keyframe does not name keep the previous keyframe's angle (home's in
    the first). A move whose straight line would collide (with the description's
    obstacles or the puppet itself) is planned around it (puppet.performance.planning); the
    recording's meta "planned" lists those moves ("a->b"). duration: total s, every
    move stretched alike from its shortest time; DescriptionError if it is shorter
    than the shortest motion; ik.PlanError if a move cannot be planned."""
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
    moves = _planned_moves(store.puppet, points, rate_hz, timeout)
    shortest = [
        moves[k].trajectory.duration
        if k in moves
        else minimum_duration(a, b, layout.speed, layout.acceleration)
        for k, (a, b) in enumerate(zip(points[:-1], points[1:], strict=True))
    ]
    stretch = 1.0
    if duration is not None:
        total = sum(shortest)
        if duration < total - 1e-9:
            raise DescriptionError(
                f"a duration of {duration} s is too short: the joints' limits need {total:.2f} s"
            )
        stretch = duration / total if total > 0 else 1.0
    trajectory = _joined(points, moves, shortest, stretch, layout, rate_hz, duration)
    meta = {"keyframes": " ".join(names)}
    if moves:
        meta["planned"] = " ".join(f"{names[k]}->{names[k + 1]}" for k in sorted(moves))
    return Recording(
        store.puppet.name, layout.joints, trajectory.times, trajectory.vectors, "planned",
        rate_hz, meta,
    )  # fmt: skip


def _planned_moves(puppet: Puppet, points: np.ndarray, rate_hz: float, timeout: float) -> dict:
    """Move number -> its puppet.performance.planning.PlannedMove, for the moves whose straight line
    collides; {} when the puppet has no collision model."""
    if not (puppet.collision.enabled or puppet.obstacles):
        return {}
    from .planning import MovePlanner  # its solver is made only when there is one

    planner = MovePlanner(puppet, rate_hz)
    return {
        k: planner.to_pose(a, b, timeout=timeout, seed=k)
        for k, (a, b) in enumerate(zip(points[:-1], points[1:], strict=True))
        if planner.collision_on_the_way(a, b) is not None
    }


def _joined(points, moves: dict, shortest, stretch: float, layout, rate_hz, duration):
    """One Trajectory: straight moves (plan_moves) and planned ones, each `stretch`
    times its shortest time (a planned move is sampled again, slower)."""
    if not moves:
        durations = None if duration is None else [s * stretch for s in shortest]
        return plan_moves(points, layout.speed, layout.acceleration, rate_hz, durations)
    times, vectors = [0.0], [points[0]]
    dt = 1.0 / rate_hz
    for k, (a, b) in enumerate(zip(points[:-1], points[1:], strict=True)):
        if k in moves:
            part = moves[k].trajectory
            steps = max(1, math.ceil(part.duration * stretch / dt - 1e-9))
            scale = part.duration / (steps * dt)
            rows = [part.sample(i * dt * scale) for i in range(1, steps + 1)]
        else:
            want = [shortest[k] * stretch]
            part = plan_moves(np.array([a, b]), layout.speed, layout.acceleration, rate_hz, want)
            rows = list(part.vectors[1:])
        times += [times[-1] + dt * (i + 1) for i in range(len(rows))]
        vectors += rows
    return Trajectory(np.array(times), np.array(vectors))
