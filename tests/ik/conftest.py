"""Shared models and poses for the ik tests (real URDF files under tests/ik/urdf)."""

from pathlib import Path

import numpy as np
import pytest

import ik

URDF = Path(__file__).parent / "urdf"


def bent(model: ik.Model, **angles: float) -> np.ndarray:
    """model.neutral() with the named joints set (rad)."""
    q = model.neutral()
    for name, value in angles.items():
        q[model.joint_index(name)] = value
    return q


def random_q(model: ik.Model, rng: np.random.Generator) -> np.ndarray:
    lo = np.where(np.isfinite(model.lower), model.lower, -np.pi)
    hi = np.where(np.isfinite(model.upper), model.upper, np.pi)
    return rng.uniform(lo, hi)


@pytest.fixture(scope="session")
def arm() -> ik.Model:
    return ik.load_urdf(URDF / "arm7.urdf")


@pytest.fixture(scope="session")
def humanoid() -> ik.Model:
    return ik.load_urdf(URDF / "humanoid.urdf")


def humanoid_start(model: ik.Model) -> np.ndarray:
    """A relaxed, non-singular standing pose: elbows, hips and knees bent."""
    angles = {}
    for s in "lr":
        angles |= {
            f"{s}_elbow": -1.0,
            f"{s}_shoulder_pitch": -0.5,
            f"{s}_hip_pitch": -0.4,
            f"{s}_knee": 0.8,
            f"{s}_ankle_pitch": -0.4,
        }
    return bent(model, **angles)
