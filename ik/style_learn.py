"""Learning a StyleModel from example poses with GPy's GPLVM (the `style` extra).

The poses are scaled joint by joint (w_k = 1 / the joint's spread over the
examples: the paper's W, fixed here rather than learned, which GPy's GPLVM has no
parameter for), a GPLVM with an RBF + bias + white kernel is fitted (sparse, with
`active` inducing points, when there are more examples than that), and the style
keeps an active set of that many examples spread over the latent space (farthest
point first), whose exact GP predicts poses at run time (ik.style).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .style import StyleModel

# rad: a joint that barely moves in the examples is scaled as one that moves this much, so
# that the style holds it near its pose without outweighing the pins
MIN_SPREAD = 0.05
# The style's noise (scaled units, where each joint's spread is 1) is at least this: a
# GPLVM fitted to clean examples learns almost none, and its likelihood then has a
# narrow peak at each example, between which the latent point cannot move.
MIN_NOISE = 0.01


def learn(
    poses: np.ndarray,
    joint_names: tuple[str, ...],
    latent_dim: int = 2,
    active: int = 60,
    iterations: int = 400,
    progress: Callable[[int, int, float], None] | None = None,
    seed: int = 0,
) -> StyleModel:
    """A style from `poses` (N, D) rad of `joint_names`. progress(done, total, objective)
    is called after each chunk of the optimisation (GPy's negative log likelihood)."""
    import GPy  # the style extra: only learning needs it

    Y = np.asarray(poses, float)
    mean = Y.mean(axis=0)
    scale = 1.0 / np.maximum(Y.std(axis=0), MIN_SPREAD)
    Z = (Y - mean) * scale
    np.random.seed(seed)  # noqa: NPY002 (GPy draws its inducing points from numpy's global)
    kernel = (
        GPy.kern.RBF(latent_dim, variance=1.0, lengthscale=1.0)
        + GPy.kern.Bias(latent_dim, variance=0.1)
        + GPy.kern.White(latent_dim, variance=0.01)
    )
    if len(Y) > active:
        model = GPy.models.SparseGPLVM(Z, latent_dim, kernel=kernel, num_inducing=active)
    else:
        model = GPy.models.GPLVM(Z, latent_dim, kernel=kernel)
    chunk, done = 10, 0  # iterations between progress calls: about a second each
    while done < iterations:
        model.optimize(max_iters=chunk, messages=False)
        done += chunk
        if progress is not None:
            progress(min(done, iterations), iterations, float(model.objective_function()))
    X = np.asarray(model.X.values if hasattr(model.X, "values") else model.X, float)
    rbf, bias, white = model.kern.parts
    noise = max(_number(white.variance) + _number(model.likelihood.variance), MIN_NOISE)
    params = np.array(
        [_number(rbf.variance), _number(rbf.lengthscale), _number(bias.variance), noise]
    )
    chosen = _spread(X, min(active, len(X)))
    return StyleModel(tuple(joint_names), X[chosen], Y[chosen], mean, scale, params, X)


def _number(parameter) -> float:
    """A GPy parameter's value (a one-element array)."""
    return float(np.asarray(parameter).ravel()[0])


def _spread(X: np.ndarray, m: int) -> np.ndarray:
    """Indices of m rows of X, each the farthest from those chosen before (from the
    one nearest the centre)."""
    chosen = [int(np.argmin(np.linalg.norm(X - X.mean(axis=0), axis=1)))]
    far = np.linalg.norm(X - X[chosen[0]], axis=1)
    while len(chosen) < m:
        k = int(np.argmax(far))
        chosen.append(k)
        far = np.minimum(far, np.linalg.norm(X - X[k], axis=1))
    return np.array(chosen)
