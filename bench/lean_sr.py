"""The IK benchmark's reference: a lean SR step written directly on Pinocchio + numpy.

The least a pin-and-drag step can do (../shared/notes/pin-drag-ik.md), with no
limits as rows, clamping, speed scaling, scheduled damping or report:

    X = solve(Jd Jd^T + 1e-6 I, Jd),  dq1 = (x_target - x_d) X,  N = I - X^T Jd
    H = Ja^T Ja + 1e-3 I,  g = Ja^T e_a - H dq1,  y = solve(N H N + 1e-6 I, N g)
    q_next = clip(q + dq1 + y, lower, upper)

Jd: the dragged frame's 3 position rows; Ja: 6 rows per pose pin (3 per position
pin), e_a their position errors and log3(R_ref R^T). Frames are
LOCAL_WORLD_ALIGNED, as ik's Jacobians are.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


class LeanStep:
    """The lean SR step on a fixed-base Pinocchio model built from URDF text."""

    def __init__(self, urdf_xml: str, drag: str, pins, position_pins=()):
        self.model = pin.buildModelFromXML(urdf_xml)
        self.data = self.model.createData()
        self.frame = self.model.getFrameId(drag)
        self.pins = [self.model.getFrameId(name) for name in pins]
        self.position_pins = [self.model.getFrameId(name) for name in position_pins]
        self.lower = self.model.lowerPositionLimit
        self.upper = self.model.upperPositionLimit
        self.eye3, self.eye = np.eye(3), np.eye(self.model.nv)
        self.held: list = []
        self.target = np.zeros(3)

    def start(self, q: np.ndarray) -> np.ndarray:
        """Hold the pins where they are at q; returns the dragged frame's position."""
        pin.framesForwardKinematics(self.model, self.data, q)
        self.held = [self.data.oMf[f].copy() for f in self.pins + self.position_pins]
        self.target = self.data.oMf[self.frame].translation.copy()
        return self.target.copy()

    def drag(self, position: np.ndarray) -> None:
        self.target = position

    def step(self, q: np.ndarray) -> np.ndarray:
        model, data, world = self.model, self.data, pin.LOCAL_WORLD_ALIGNED
        pin.computeJointJacobians(model, data, q)
        rows, errors = [], []
        for frame, held in zip(self.pins, self.held, strict=False):
            now = pin.updateFramePlacement(model, data, frame)
            rows.append(pin.getFrameJacobian(model, data, frame, world))
            errors.append(held.translation - now.translation)
            errors.append(pin.log3(held.rotation @ now.rotation.T))
        for frame, held in zip(self.position_pins, self.held[len(self.pins) :], strict=True):
            now = pin.updateFramePlacement(model, data, frame)
            rows.append(pin.getFrameJacobian(model, data, frame, world)[:3])
            errors.append(held.translation - now.translation)
        x_d = pin.updateFramePlacement(model, data, self.frame).translation
        Jd = pin.getFrameJacobian(model, data, self.frame, world)[:3]
        X = np.linalg.solve(Jd @ Jd.T + 1e-6 * self.eye3, Jd)
        dq1 = (self.target - x_d) @ X
        N = self.eye - X.T @ Jd
        Ja, e_a = np.vstack(rows), np.concatenate(errors)
        H = Ja.T @ Ja + 1e-3 * self.eye
        g = Ja.T @ e_a - H @ dq1
        y = np.linalg.solve(N @ H @ N + 1e-6 * self.eye, N @ g)
        return np.clip(q + dq1 + y, self.lower, self.upper)
