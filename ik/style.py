"""StyleModel: a learned distribution over poses (Grochow, Martin, Hertzmann & Popovic,
*Style-Based Inverse Kinematics*, SIGGRAPH 2004), and the IK term it gives.

A scaled GPLVM maps a latent point x (d = 2 or 3) to a pose: with the active set's
latent points X_A (M, d) and poses Y_A (M, D, rad), the kernel

    k(x, x') = a exp(-|x - x'|^2 / (2 l^2)) + b   (+ 1/beta on the diagonal: white)

and K = k(X_A, X_A) + I / beta, the GP predicts at x the pose and its variance

    f(x) = mu + k(x)^T K^-1 (Y_A - mu),    s2(x) = k(x, x) - k(x)^T K^-1 k(x) + 1/beta,

k(x) = k(x, X_A). Each joint has its own scale w_k (the paper's W): the model is
learned on w_k (y_k - mu_k), so that joints of small range count as much as large
ones. The IK objective of a pose y at x is the negative log likelihood

    L(x, y) = |W (y - f(x))|^2 / (2 s2(x)) + (D / 2) ln s2(x) + |x - c|^2 / (2 r^2),

the last term the latent prior, a Gaussian over where the training poses sit
(centre c, spread r). `project(q)` minimises it over x; `track(x, q)` first jumps
to the active set's point that explains q better than x does, if any (their f and
s2 are computed once, so that check is one pass over them), then takes a few
gradient steps: that is how the solver keeps its latent point with the pose every
step.
PinDragSolver(style=...) then holds the style's joints near f(x) with weights
proportional to w_k^2 / s2(x) (StyleTerm) in place of the reference posture: a
likely pose is pulled to strongly, an unlikely one (large s2) gently.

The file (`save`, `load`) is a numpy .npz of plain arrays (allow_pickle=False:
loading runs no code), with FORMAT and VERSION, the joint names, the active set,
the kernel's parameters, the scales and the training poses' latent points.
"""

from __future__ import annotations

import os
import zipfile
from dataclasses import dataclass

import numpy as np

from .errors import ModelError

FORMAT = "puppet-style"
VERSION = 1
# track's gradient steps: per control step, the first step's length (times the latent
# spread r^2), how often a step may be halved before the point is left where it is
TRACK_ITERATIONS, TRACK_RATE, TRACK_HALVINGS = 1, 0.3, 8
_SETTINGS = np.array([TRACK_ITERATIONS, TRACK_RATE, TRACK_HALVINGS], dtype=float)
ARRAYS = ("latent_active", "poses_active", "mean", "scale", "kernel", "latent_train")


class StyleError(ModelError):
    """A style file that cannot be read, or a style that does not fit a model."""


@dataclass(frozen=True)
class StyleModel:
    """A learned style (module docstring). joint_names: the D joints it covers, in the
    order of its poses; latent_active (M, d), poses_active (M, D) rad; mean (D,) rad;
    scale (D,) the per-joint w_k (1/rad); kernel: (a, l, b, 1/beta) the RBF's variance
    and length, the bias and the white noise; latent_train (N, d): where the
    training poses sit (for pictures of the latent space)."""

    joint_names: tuple[str, ...]
    latent_active: np.ndarray
    poses_active: np.ndarray
    mean: np.ndarray
    scale: np.ndarray
    kernel: np.ndarray
    latent_train: np.ndarray

    def __post_init__(self):
        a, length, bias, noise = (float(v) for v in self.kernel)
        X = self.latent_active
        K = self._k(X, X) + noise * np.eye(len(X))
        L = np.linalg.cholesky(K)
        inverse = np.linalg.inv(L)
        object.__setattr__(self, "_k_inv", inverse.T @ inverse)
        # alpha: K^-1 (W (Y_A - mu)), the scaled poses' weights
        scaled = (self.poses_active - self.mean) * self.scale
        object.__setattr__(self, "_alpha", self._k_inv @ scaled)
        object.__setattr__(self, "_kxx", a + bias + noise)
        everyone = self.latent_train if len(self.latent_train) else X
        object.__setattr__(self, "_centre", everyone.mean(axis=0))
        spread = float(np.mean(((everyone - everyone.mean(axis=0)) ** 2).sum(axis=1)))
        object.__setattr__(self, "_r2", max(spread / max(X.shape[1], 1), 1e-6))
        train = X  # the jump's candidates: the active set, spread over the latent space
        k = self._k(train, X)
        scaled_f = k @ self._alpha  # (N, D): W (f - mu) at each training point
        s2 = np.maximum(self._kxx - np.einsum("nm,mk,nk->n", k, self._k_inv, k), 1e-12)
        prior = ((train - self._centre) ** 2).sum(axis=1) / (2 * self._r2)
        object.__setattr__(self, "_train", (train, scaled_f, s2, prior))

    @property
    def latent_dim(self) -> int:
        return int(self.latent_active.shape[1])

    def _k(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        a, length, bias, _ = self.kernel
        d2 = ((A[:, None, :] - B[None, :, :]) ** 2).sum(axis=2)
        return a * np.exp(-0.5 * d2 / length**2) + bias

    def predict(self, x) -> tuple[np.ndarray, float]:
        """(the mean pose f(x) (D,) rad, the variance s2(x)) at latent point x (d,)."""
        x = np.asarray(x, float).reshape(1, -1)
        k = self._k(x, self.latent_active)[0]
        pose = self.mean + (k @ self._alpha) / self.scale
        return pose, float(self._kxx - k @ self._k_inv @ k)

    def objective(self, x: np.ndarray, y: np.ndarray) -> tuple[float, np.ndarray]:
        """(L(x, y), dL/dx (d,)) for a pose y (D,) rad (module docstring)."""
        X, (a, length, _, _) = self.latent_active, self.kernel
        diff = x[None, :] - X  # (M, d)
        rbf = a * np.exp(-0.5 * (diff**2).sum(axis=1) / length**2)
        k = rbf + self.kernel[2]
        dk = -(rbf[:, None] * diff) / length**2  # (M, d): dk/dx
        Kk = self._k_inv @ k
        s2 = max(float(self._kxx - k @ Kk), 1e-12)
        r = (y - self.mean) * self.scale - k @ self._alpha  # W (y - f(x))
        e = float(r @ r)
        D = len(r)
        d_s2 = -2.0 * (Kk @ dk)  # (d,)
        d_e = -2.0 * (r @ (self._alpha.T @ dk))  # (d,): d|r|^2/dx
        offset = x - self._centre
        value = e / (2 * s2) + 0.5 * D * np.log(s2) + 0.5 * float(offset @ offset) / self._r2
        grad = d_e / (2 * s2) + (D / (2 * s2) - e / (2 * s2**2)) * d_s2 + offset / self._r2
        return value, grad

    def _best_active_point(self, y: np.ndarray) -> tuple[np.ndarray, float]:
        """(the active set's latent point where L(., y) is least, that L)."""
        train, scaled_f, s2, prior = self._train
        r = (y - self.mean) * self.scale - scaled_f
        values = (r * r).sum(axis=1) / (2 * s2) + 0.5 * len(y) * np.log(s2) + prior
        n = int(np.argmin(values))
        return train[n], float(values[n])

    def project(self, q) -> np.ndarray:
        """The latent point (d,) where a pose q (D,) rad is most likely (L's minimum):
        from the best training point, by L-BFGS."""
        from scipy.optimize import minimize

        y = np.asarray(q, float)
        best = self._best_active_point(y)[0]
        found = minimize(lambda x: self.objective(x, y), best, jac=True, method="L-BFGS-B")
        return found.x if found.fun <= self.objective(best, y)[0] else np.array(best, float)

    def track(self, x: np.ndarray, q: np.ndarray, iterations: int = TRACK_ITERATIONS) -> np.ndarray:
        """x moved toward L's minimum for pose q: to the best training point if that is
        better, then by `iterations` gradient steps, each halved until it lowers L (the
        latent point follows the pose step by step; ik.style_kernel does the same)."""
        value, grad = self.objective(x, q)
        best, at_best = self._best_active_point(q)
        if at_best < value:
            x = np.array(best, float)
            value, grad = self.objective(x, q)
        rate = TRACK_RATE * self._r2
        for _ in range(iterations):
            for _ in range(TRACK_HALVINGS):
                trial = x - rate * grad
                v, g = self.objective(trial, q)
                if v < value:
                    x, value, grad = trial, v, g
                    break
                rate *= 0.5
            else:
                break
            rate *= 2.0
        return x

    def packed(self) -> tuple[tuple, tuple]:
        """(model, train): the arrays ik.style_kernel.track reads (X_A, alpha, K^-1,
        mu, W, kernel, c, (r^2,)) and (the training latents, W (f - mu) there, s2
        there, the prior there)."""
        model = (self.latent_active, self._alpha, self._k_inv, self.mean, self.scale,
                 np.asarray(self.kernel, float), self._centre, np.array([self._r2]))  # fmt: skip
        train, scaled_f, s2, prior = self._train
        packed = tuple(np.ascontiguousarray(a, dtype=float) for a in model)
        return packed, tuple(
            np.ascontiguousarray(a, dtype=float) for a in (train, scaled_f, s2, prior)
        )

    # -- the file ---------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> None:
        """Write the style as a .npz of plain arrays (module docstring)."""
        arrays = {name: np.asarray(getattr(self, name), float) for name in ARRAYS}
        with open(path, "wb") as f:
            np.savez(
                f,
                format=np.array(FORMAT),
                version=np.array(VERSION),
                joint_names=np.array(self.joint_names, dtype=str),
                **arrays,
            )

    @staticmethod
    def load(path: str | os.PathLike) -> StyleModel:
        """Read a style file; StyleError naming the file and what is wrong (never a
        traceback from a bad file, and no code run: pickles are refused)."""
        try:
            with np.load(path, allow_pickle=False) as data:
                fields = {name: data[name] for name in data.files}
        except FileNotFoundError:
            raise StyleError(f"{path}: no such style file") from None
        except (OSError, ValueError, zipfile.BadZipFile, EOFError) as error:
            raise StyleError(f"{path}: not a style file ({error})") from None
        return _checked(path, fields)


def _checked(path, fields: dict) -> StyleModel:
    """A StyleModel from a file's arrays, each checked; StyleError naming the first wrong."""
    missing = [k for k in ("format", "version", "joint_names", *ARRAYS) if k not in fields]
    if missing:
        raise StyleError(f"{path}: not a style file (no '{missing[0]}')")
    if str(fields["format"]) != FORMAT:
        raise StyleError(f"{path}: not a style file (format {str(fields['format'])!r})")
    if int(fields["version"]) != VERSION:
        raise StyleError(f"{path}: style version {int(fields['version'])}, this reads {VERSION}")
    names = tuple(str(n) for n in np.atleast_1d(fields["joint_names"]))
    arrays = {}
    for name in ARRAYS:
        value = fields[name]
        if value.dtype.kind not in "fiu" or not np.all(np.isfinite(value)):
            raise StyleError(f"{path}: '{name}' must be finite numbers")
        arrays[name] = np.asarray(value, float)
    M, D = arrays["poses_active"].shape if arrays["poses_active"].ndim == 2 else (0, 0)
    d = arrays["latent_active"].shape[1] if arrays["latent_active"].ndim == 2 else 0
    shapes = {
        "latent_active": (M, d), "mean": (D,), "scale": (D,), "kernel": (4,),
    }  # fmt: skip
    if len(names) != D or M < 1 or d not in (1, 2, 3):
        raise StyleError(f"{path}: {M} poses of {D} joints, {d} latent dims for {len(names)} names")
    for name, shape in shapes.items():
        if arrays[name].shape != shape:
            raise StyleError(f"{path}: '{name}' has shape {arrays[name].shape}, not {shape}")
    if arrays["latent_train"].ndim != 2 or arrays["latent_train"].shape[1] != d:
        raise StyleError(f"{path}: 'latent_train' must be (N, {d})")
    if np.any(arrays["scale"] <= 0) or np.any(arrays["kernel"][[0, 1]] <= 0):
        raise StyleError(f"{path}: scales, the kernel's variance and length must be > 0")
    if arrays["kernel"][2] < 0 or arrays["kernel"][3] <= 0:
        raise StyleError(f"{path}: the kernel's bias must be >= 0 and its noise > 0")
    try:
        return StyleModel(names, **arrays)
    except np.linalg.LinAlgError:
        raise StyleError(
            f"{path}: its active set's kernel matrix is not positive definite"
        ) from None


class StyleTerm:
    """A StyleModel bound to a model's joints, as PinDragSolver uses it: its latent point
    (kept with the pose, step by step) and the posture it asks for.

    weight: the style's weight (SolverOptions.style_weight); each style joint k is
    held toward f_k(x) with weight (w_k^2 / mean w^2) (noise / s2(x)): L's Hessian in
    the pose, scaled to `weight` on average where the examples are and less away from
    them; the other joints as before."""

    def __init__(self, style: StyleModel, model, weight: float) -> None:
        missing = [j for j in style.joint_names if j not in model.joint_names]
        if missing:
            raise StyleError(f"the style's joint {missing[0]!r} is not in model {model.name!r}")
        self.style = style
        self.index = np.array([model.joint_index(j) for j in style.joint_names], dtype=int)
        self.lower, self.upper = model.lower[self.index], model.upper[self.index]
        # L's Hessian in the pose, w_k^2 / s2(x), relative: 1 on average at the examples
        self._relative = style.kernel[3] * style.scale**2 / np.mean(style.scale**2)
        self.weight = weight
        self.x: np.ndarray | None = None  # the latent point, found at the first step
        self._packed: tuple | None = None  # style_kernel's arrays, packed at its first use
        self.likelihood = np.nan  # -L at the last step's pose (higher: more in style)

    @property
    def weight(self) -> float:
        return self._weight

    @weight.setter
    def weight(self, weight: float) -> None:
        self._weight = float(weight)
        self._at_examples = self._weight * self._relative

    def posture(self, q: np.ndarray, reference: np.ndarray, weights: np.ndarray,
                compiled: bool = False):  # fmt: skip
        """(reference, weights) for the posture rows at pose q (rad): new arrays, the
        style's joints at f(x) (clipped into range) with their weights. compiled:
        track and predict in ik.style_kernel (the same numbers, to rounding)."""
        style, y = self.style, q[self.index]  # (a fancy index: a new contiguous array)
        if self.x is None:
            self.x = style.project(y)
        if compiled:
            from . import style_kernel

            if self._packed is None:
                self._packed = style.packed()
                d, D = style.latent_dim, len(style.joint_names)
                self._out = np.empty(d + D + 2)
            model, train = self._packed
            out, d = self._out, style.latent_dim
            style_kernel.track(self.x, y, model, train, _SETTINGS, out)
            new = np.empty_like(reference), np.empty_like(weights)
            style_kernel.fill_posture(out, d, self.index, self.lower, self.upper,
                                      self._at_examples, reference, weights, *new)  # fmt: skip
            self.x, self.likelihood = out[:d].copy(), out.item(-1)
            return new
        else:
            self.x = style.track(self.x, y)
            pose, s2 = style.predict(self.x)
            self.likelihood = -style.objective(self.x, y)[0]
        reference, weights = reference.copy(), weights.copy()
        reference[self.index] = np.minimum(np.maximum(pose, self.lower), self.upper)
        weights[self.index] = self._at_examples / max(s2, 1e-12)
        return reference, weights
