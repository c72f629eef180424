"""Guided calibration: zero pose -> offsets, sweeps -> ranges, a new description.

The chain is connected read-only with torque off, so the user moves the
puppet by hand. Offsets are the raw ticks at the zero pose; each joint's range
is what its sweep covered, tightened by `margin` (rad) on both sides. A joint
that was not swept keeps its range. The result is written as a new TOML (the
original's comments are not carried over) and validated by loading it back;
an existing file is never overwritten unless asked.
"""

from __future__ import annotations

import math
import os
import tomllib
from collections.abc import Callable
from pathlib import Path

import numpy as np
import tomli_w

import hw

from ..description import DescriptionError, Puppet, load
from .common import UsageError

MIN_SWEEP = 0.1  # rad: less than this and the joint counts as not swept


def raw_ticks(chain: hw.ServoChain) -> dict[str, float]:
    """The present position of every answering servo, in raw ticks."""
    angles = chain.read_angles()
    return {
        spec.joint: spec.to_ticks(angle)
        for spec, angle in zip(chain.specs, angles, strict=True)
        if math.isfinite(angle)
    }


def sweep(
    chain: hw.ServoChain,
    joint: str,
    done: Callable[[], bool],
    show: Callable[[float, float, float], None] | None = None,
) -> tuple[float, float]:
    """Track one joint's raw ticks until done() is true; (lowest, highest) seen.
    show(angle, lowest, highest), in rad, is called with each reading."""
    seen: list[float] = []
    spec = chain.spec(joint)
    while True:
        ticks = raw_ticks(chain)
        if joint in ticks:
            seen.append(ticks[joint])
            if show is not None:
                angles = sorted(spec.to_angle(t) for t in (min(seen), max(seen)))
                show(spec.to_angle(ticks[joint]), *angles)
        if done():
            break
    if not seen:
        raise hw.BusError(f"joint {joint!r} did not answer during its sweep")
    return min(seen), max(seen)


def calibrated(
    puppet: Puppet, zero: dict[str, float], sweeps: dict[str, tuple[float, float]], margin: float
) -> tuple[dict, list[str]]:
    """The description's TOML data with new offsets and ranges; and notes for the user."""
    data = tomllib.loads(puppet.path.read_text(encoding="utf-8"))
    notes = []
    for entry in data["servo"]:
        spec = puppet.servo(entry["joint"])
        if spec.joint not in zero:
            notes.append(f"{spec.joint}: no reading at the zero pose, kept as it was")
            continue
        offset = round(zero[spec.joint])
        entry["offset"] = offset
        low, high = sweeps.get(spec.joint, (offset, offset))
        ends = sorted(spec.direction * (t - offset) * spec.servo.rad_per_tick for t in (low, high))
        if ends[1] - ends[0] < MIN_SWEEP + 2 * margin:
            notes.append(f"{spec.joint}: not swept, range kept")
            continue
        entry["min"], entry["max"] = round(ends[0] + margin, 4), round(ends[1] - margin, 4)
        notes.append(f"{spec.joint}: offset {offset}, range [{entry['min']}, {entry['max']}] rad")
    return data, notes


def check_output(out: Path, *, force: bool = False) -> Path:
    """The file the new description will be written to, checked before anything is
    asked of the user: not a folder, its folder there and writable with room to spare,
    not an existing file unless force. A symlink is written through (its target is
    replaced, the link kept). DescriptionError naming the path otherwise."""
    out = Path(out)
    target = out.resolve() if out.is_symlink() else out
    if target.is_dir():
        raise DescriptionError(f"{out} is a folder; give a file name with -o")
    if target.exists() and not force:
        raise UsageError(f"{out} exists; choose another -o, or --force to replace it")
    if not target.parent.is_dir():
        raise DescriptionError(f"{out}: the folder {target.parent} does not exist")
    trial = _trial(target)
    try:
        with trial.open("wb") as probe:  # room for the file, not just permission
            probe.write(b"\0" * 65536)
            probe.flush()
            os.fsync(probe.fileno())
    except OSError as error:
        raise DescriptionError(f"cannot write {out}: {error.strerror or error}") from None
    finally:
        trial.unlink(missing_ok=True)
    return target


def write(data: dict, puppet: Puppet, out: Path, *, force: bool = False) -> Puppet:
    """Write the new description to `out` (its URDF path made relative to it) and load
    it back; an existing file is only replaced with force, and only by a valid one."""
    shown = Path(out)
    out = check_output(shown, force=force)
    urdf = (puppet.path.parent / data["urdf"]).resolve()
    data = dict(data, urdf=os.path.relpath(urdf, out.resolve().parent))
    trial = _trial(out)
    try:
        trial.write_text(tomli_w.dumps(_plain(data)), encoding="utf-8")
        load(trial)
        trial.replace(out)
    except OSError as error:
        raise DescriptionError(f"cannot write {shown}: {error.strerror or error}") from None
    finally:
        trial.unlink(missing_ok=True)
    return load(out)


def _trial(out: Path) -> Path:
    return out.with_name(f".{out.name}.tmp")


def _plain(value):
    """numpy numbers to Python ones, for tomli_w."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value.item() if isinstance(value, np.generic) else value
