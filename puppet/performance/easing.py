"""Eases: the shape of a move between two cues, rest to rest.

A move from pose a to pose b over T s is q(t) = a + s(t / T) (b - a), with s an
ease: s(0) = 0, s(1) = 1, s'(0) = s'(1) = 0 (so a cue is passed at rest and
moves join without a jump in velocity), and bounded s' and s''. Joint j then moves
at most |b_j - a_j| S1 / T rad/s and |b_j - a_j| S2 / T² rad/s², with S1 = max s'
and S2 = max |s''|, so the shortest T within its limits v_j, a_j is

    T_min = max_j max(|Δ_j| S1 / v_j, sqrt(|Δ_j| S2 / a_j)).

"step" is the ease-in-out move over T_min, at the end of the interval: the
pose holds, then goes as quickly as the limits allow, arriving at the cue.
"""

from __future__ import annotations

import math

import numpy as np


class Ease:
    """s(τ) on [0, 1] with its bounds S1 = max s' and S2 = max |s''|."""

    name = ""
    peak_velocity = 1.0
    peak_acceleration = 1.0

    def __call__(self, tau: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def shortest(self, delta: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> float:
        """T_min (s) of a move by `delta` (rad) within `velocity` (rad/s) and
        `acceleration` (rad/s²), per joint."""
        d = np.abs(np.nan_to_num(delta))
        need = np.maximum(
            d * self.peak_velocity / velocity, np.sqrt(d * self.peak_acceleration / acceleration)
        )
        return float(np.max(need, initial=0.0))


class Linear(Ease):
    """Constant speed with short blends of fraction r at each end (uniform
    acceleration there): s' = 1 / (1 - r) in the middle, |s''| = 1 / (r (1 - r))."""

    name = "linear"
    BLEND = 0.1

    def __init__(self) -> None:
        r = self.BLEND
        self.peak_velocity, self.peak_acceleration = 1 / (1 - r), 1 / (r * (1 - r))

    def __call__(self, tau: np.ndarray) -> np.ndarray:
        r = self.BLEND
        tau = np.clip(tau, 0.0, 1.0)
        c = 1 / (2 * r * (1 - r))
        middle = (tau - r / 2) / (1 - r)
        return np.where(tau < r, c * tau**2, np.where(tau > 1 - r, 1 - c * (1 - tau) ** 2, middle))


class Triangle(Ease):
    """Uniform acceleration for fraction f of the move, uniform braking for the rest:
    s' peaks at 2, |s''| = 2 / min(f, 1 - f). f > 1/2 eases in (a gentle start),
    f < 1/2 eases out (a gentle arrival)."""

    def __init__(self, name: str, f: float) -> None:
        self.name, self.f = name, f
        self.peak_velocity, self.peak_acceleration = 2.0, 2.0 / min(f, 1 - f)

    def __call__(self, tau: np.ndarray) -> np.ndarray:
        f = self.f
        tau = np.clip(tau, 0.0, 1.0)
        return np.where(tau <= f, tau**2 / f, 1 - (1 - tau) ** 2 / (1 - f))


class Quintic(Ease):
    """The minimum-jerk move s = 10τ³ - 15τ⁴ + 6τ⁵: S1 = 15/8, S2 = 10/√3; its
    acceleration is 0 at both ends too."""

    name = "ease-in-out"
    peak_velocity = 15 / 8
    peak_acceleration = 10 / math.sqrt(3)

    def __call__(self, tau: np.ndarray) -> np.ndarray:
        tau = np.clip(tau, 0.0, 1.0)
        return tau**3 * (10 - 15 * tau + 6 * tau**2)


class Step(Quintic):
    """Hold, then the quickest ease-in-out move, arriving at the cue (module docstring).
    `within(fraction)` is the ease for a move taking that fraction of the interval."""

    name = "step"

    def __init__(self, fraction: float = 1.0) -> None:
        self.fraction = min(1.0, max(fraction, 1e-9))

    def within(self, fraction: float) -> Step:
        return Step(fraction)

    def __call__(self, tau: np.ndarray) -> np.ndarray:
        m = self.fraction
        return super().__call__((np.asarray(tau) - (1 - m)) / m)


EASES: dict[str, Ease] = {
    "linear": Linear(),
    "ease-in": Triangle("ease-in", 0.75),
    "ease-out": Triangle("ease-out", 0.25),
    "ease-in-out": Quintic(),
    "step": Step(),
}
