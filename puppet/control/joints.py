"""The servo vector: one commanded angle per servo, and how it maps onto the IK model.

A *servo vector* holds one angle (rad) per servo of the puppet, in the order of
`Puppet.servos` (which is the order of its hw.ServoChain). The IK joints are a
subset of it by index; the others are the *direct* joints (`ik = false`),
driven by joint name and never seen by the solver. The model's passive joints
(actuated in the URDF, no servo) are not in it: they hold their reference.

`JointLayout.limit_step` is the last guard before hw: whatever the motion
step asked for, each servo's command stays in its range and moves at most its
speed limit times dt from the previous command, for the sum of every source
(drag, pins, jog, home), never per source.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..description import DescriptionError, Puppet


@dataclass(frozen=True)
class JointLayout:
    """Where each joint sits in the servo vector.

    joints: servo joint names, servo-vector order. ik_slots / ik_coords: servo-vector
    positions of the IK joints and their model coordinates. direct_slots: positions
    of the direct joints. lower / upper (rad) and speed (rad/s): per servo joint, the
    IK model's (already narrowed to the servo) or the direct servo's own.
    reference: model q that fills the coordinates no servo drives: the passive
    joints (rad, at their reference) and a floating base's (m and rad, where the
    solver last put it: `carry`). base: how many of those lead q (6 or 0).
    """

    joints: tuple[str, ...]
    ik_slots: np.ndarray
    ik_coords: np.ndarray
    direct_slots: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    speed: np.ndarray
    reference: np.ndarray
    acceleration: np.ndarray
    base: int = 0

    @classmethod
    def of(cls, puppet: Puppet) -> JointLayout:
        model = puppet.model
        joints = tuple(spec.joint for spec in puppet.servos)
        ik = [k for k, j in enumerate(joints) if j not in puppet.direct]
        lower, upper, speed = (np.empty(len(joints)) for _ in range(3))
        for k, spec in enumerate(puppet.servos):
            if k in ik:
                i = model.joint_index(spec.joint)
                lower[k], upper[k] = model.lower[i], model.upper[i]
                speed[k] = model.velocity_limit[i]
            else:
                (lower[k], upper[k]), speed[k] = spec.angle_range, spec.speed_limit
        return cls(
            joints,
            np.array(ik, dtype=int),
            np.array([model.joint_index(joints[k]) for k in ik], dtype=int),
            np.array([k for k in range(len(joints)) if k not in ik], dtype=int),
            lower,
            upper,
            speed,
            puppet.reference.copy(),
            np.array([spec.acceleration for spec in puppet.servos]),
            6 if model.floating_base else 0,
        )

    def slot(self, joint: str) -> int:
        """Position of `joint` in the servo vector; DescriptionError if it has no servo."""
        try:
            return self.joints.index(joint)
        except ValueError:
            raise DescriptionError(
                f"no servo joint {joint!r} (joints: {', '.join(self.joints)})"
            ) from None

    def to_model(self, vector: np.ndarray) -> np.ndarray:
        """Model q (rad, model.joint_names order) of a servo vector; passive joints at
        their reference, a floating base where it was carried. NaN where the vector is NaN."""
        q = self.reference.copy()
        q[self.ik_coords] = vector[self.ik_slots]
        return q

    def carry(self, q: np.ndarray) -> None:
        """Keep q's floating-base coordinates (m, rad) for to_model: no servo drives them,
        so a free-standing puppet's base stays where the solver moved it."""
        self.reference[: self.base] = q[: self.base]

    def from_model(self, vector: np.ndarray, q: np.ndarray) -> np.ndarray:
        """A copy of `vector` with its IK joints taken from model q."""
        out = np.array(vector, dtype=float)
        out[self.ik_slots] = q[self.ik_coords]
        return out

    def direct(self, vector: np.ndarray) -> dict[str, float]:
        """The direct joints' angles of a servo vector, by joint (rad)."""
        return {self.joints[k]: float(vector[k]) for k in self.direct_slots}

    def limit_step(
        self, previous: np.ndarray, wanted: np.ndarray, dt: float, scale: np.ndarray | None = None
    ) -> np.ndarray:
        """`wanted` moved at most speed * dt (times `scale`, per joint, where given: a
        hot servo's slower share) from `previous` and kept in range; a joint that
        starts outside its range (pushed there by hand) comes back at its speed, never
        in a jump. NaN in `wanted` holds the previous angle."""
        step = self.speed * dt if scale is None else self.speed * scale * dt
        low = np.minimum(np.maximum(self.lower, previous - step), previous + step)
        high = np.maximum(np.minimum(self.upper, previous + step), previous - step)
        wanted = np.where(np.isfinite(wanted), wanted, previous)
        return np.minimum(np.maximum(wanted, low), high)
