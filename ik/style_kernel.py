"""ik.style's per-step work compiled: the latent point tracked (StyleModel.track) and
the pose predicted there (predict), in one numba call, so that a control step with
a style costs little more than one without. tests/ik/test_style.py holds it to the
numpy code.

packed: StyleModel.packed()'s arrays; see there.
"""

from __future__ import annotations

import numpy as np
from numba import njit

CACHE = True


@njit(cache=CACHE, error_model="numpy")
def _objective(x, y, X, alpha, k_inv, mean, scale, kernel, centre, r2, grad):
    """StyleModel.objective: L(x, y), its gradient into grad (d,)."""
    M, d, D = X.shape[0], X.shape[1], y.shape[0]
    a, length, bias = kernel[0], kernel[1], kernel[2]
    kxx = kernel[0] + kernel[2] + kernel[3]
    k, dk = np.empty(M), np.empty((M, d))
    for m in range(M):
        d2 = 0.0
        for j in range(d):
            d2 += (x[j] - X[m, j]) ** 2
        rbf = a * np.exp(-0.5 * d2 / length**2)
        k[m] = rbf + bias
        for j in range(d):
            dk[m, j] = -rbf * (x[j] - X[m, j]) / length**2
    Kk = np.zeros(M)
    for i in range(M):
        for m in range(M):
            Kk[i] += k_inv[i, m] * k[m]
    s2 = kxx
    for m in range(M):
        s2 -= k[m] * Kk[m]
    s2 = max(s2, 1e-12)
    r = np.empty(D)
    e = 0.0
    for c in range(D):
        f = 0.0
        for m in range(M):
            f += k[m] * alpha[m, c]
        r[c] = (y[c] - mean[c]) * scale[c] - f
        e += r[c] * r[c]
    prior = 0.0
    for j in range(d):
        prior += (x[j] - centre[j]) ** 2
    value = e / (2 * s2) + 0.5 * D * np.log(s2) + 0.5 * prior / r2
    ra = np.zeros(M)  # r^T alpha, per active point
    for m in range(M):
        for c in range(D):
            ra[m] += r[c] * alpha[m, c]
    for j in range(d):
        d_s2, d_e = 0.0, 0.0
        for m in range(M):
            d_s2 -= 2.0 * Kk[m] * dk[m, j]
            d_e -= 2.0 * ra[m] * dk[m, j]
        grad[j] = d_e / (2 * s2) + (D / (2 * s2) - e / (2 * s2**2)) * d_s2
        grad[j] += (x[j] - centre[j]) / r2
    return value


@njit(cache=CACHE, error_model="numpy")
def track(x, y, model, train, settings, out):
    """StyleModel.track(x, y) then predict: out = [x (d), pose (D), s2, -L]. model:
    (X, alpha, k_inv, mean, scale, kernel, centre, r2 (1,)); train: (latent (N, d),
    W (f - mu) (N, D), s2 (N,), prior (N,)); settings: (iterations, rate, halvings)."""
    X, alpha, k_inv, mean, scale, kernel, centre, r2a = model
    r2 = r2a[0]
    latent, scaled_f, train_s2, prior = train
    d, D = X.shape[1], y.shape[0]
    grad, trial_grad = np.empty(d), np.empty(d)
    value = _objective(x, y, X, alpha, k_inv, mean, scale, kernel, centre, r2, grad)
    best, at_best = -1, value
    for n in range(latent.shape[0]):
        e = 0.0
        for c in range(D):
            r = (y[c] - mean[c]) * scale[c] - scaled_f[n, c]
            e += r * r
        v = e / (2 * train_s2[n]) + 0.5 * D * np.log(train_s2[n]) + prior[n]
        if v < at_best:
            best, at_best = n, v
    x = x.copy()
    if best >= 0:
        for j in range(d):
            x[j] = latent[best, j]
        value = _objective(x, y, X, alpha, k_inv, mean, scale, kernel, centre, r2, grad)
    rate = settings[1] * r2
    trial = np.empty(d)
    for _ in range(int(settings[0])):
        moved = False
        for _ in range(int(settings[2])):
            for j in range(d):
                trial[j] = x[j] - rate * grad[j]
            v = _objective(trial, y, X, alpha, k_inv, mean, scale, kernel, centre, r2, trial_grad)
            if v < value:
                for j in range(d):
                    x[j], grad[j] = trial[j], trial_grad[j]
                value, moved = v, True
                break
            rate *= 0.5
        if not moved:
            break
        rate *= 2.0
    # predict at x
    M = X.shape[0]
    k = np.empty(M)
    for m in range(M):
        d2 = 0.0
        for j in range(d):
            d2 += (x[j] - X[m, j]) ** 2
        k[m] = kernel[0] * np.exp(-0.5 * d2 / kernel[1] ** 2) + kernel[2]
    s2 = kernel[0] + kernel[2] + kernel[3]
    for i in range(M):
        acc = 0.0
        for m in range(M):
            acc += k_inv[i, m] * k[m]
        s2 -= k[i] * acc
    for j in range(d):
        out[j] = x[j]
    for c in range(D):
        f = 0.0
        for m in range(M):
            f += k[m] * alpha[m, c]
        out[d + c] = mean[c] + f / scale[c]
    out[d + D] = s2
    out[d + D + 1] = -value


@njit(cache=CACHE, error_model="numpy")
def fill_posture(out, d, index, lower, upper, at_examples, reference, weights, ref_out, w_out):
    """StyleTerm.posture's arrays from track's `out`: ref_out = reference with the
    style's joints at the predicted pose (clipped into [lower, upper]), w_out = weights
    with theirs at at_examples / s2."""
    for i in range(reference.shape[0]):
        ref_out[i], w_out[i] = reference[i], weights[i]
    D = index.shape[0]
    s2 = max(out[d + D], 1e-12)
    for k in range(D):
        ref_out[index[k]] = min(max(out[d + k], lower[k]), upper[k])
        w_out[index[k]] = at_examples[k] / s2
