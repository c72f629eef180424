"""GJK distance and separating-axis depth of two cores, as numba functions.

A core is a centre c (3,), a rotation R (3, 3) and half extents e (3,): a box,
which with e = (0, 0, h) is a segment and with e = 0 a point (see ik.collision).
The code is plain loops over scalars, as in ik.kernel, so that it compiles to a
few microseconds a pair; until ik.kernel_cache has compiled it, callers
run the same functions interpreted (`.py_func`), which gives the same numbers.

gjk: the distance of two cores and their closest points (Gilbert, Johnson and
Keerthi 1988): v, the point of the Minkowski difference A - B nearest the
origin, is kept as barycentric weights of up to four support points w_i =
s_A(-v) - s_B(v), and the witnesses are the same weights of the A and B parts.
It stops when a new support point brings v no nearer (relative GJK_TOLERANCE),
or when |v| stops shrinking (rounding, in a nearly flat simplex).
"""

from __future__ import annotations

import numpy as np
from numba import njit

CACHE = True
GJK_ITERATIONS = 64
GJK_TOLERANCE = 1e-12


@njit(cache=CACHE)
def _support(c, R, e, ux, uy, uz, out, k):
    """out[k] = the core's farthest point along (ux, uy, uz)."""
    for i in range(3):
        out[k, i] = c[i]
    for j in range(3):
        local = R[0, j] * ux + R[1, j] * uy + R[2, j] * uz
        s = e[j] if local >= 0.0 else -e[j]
        for i in range(3):
            out[k, i] += R[i, j] * s


@njit(cache=CACHE)
def _dot(W, i, j):
    return W[i, 0] * W[j, 0] + W[i, 1] * W[j, 1] + W[i, 2] * W[j, 2]


@njit(cache=CACHE)
def _segment(W, i, j, lam):
    """Weights (lam[i], lam[j]) of the point of segment W[i] W[j] nearest the origin."""
    ab_ab = _dot(W, j, j) - 2.0 * _dot(W, i, j) + _dot(W, i, i)
    a_ab = _dot(W, i, j) - _dot(W, i, i)
    t = 0.0 if ab_ab <= 0.0 else min(max(-a_ab / ab_ab, 0.0), 1.0)
    lam[i], lam[j] = 1.0 - t, t


@njit(cache=CACHE)
def _triangle(W, a, b, c, lam):
    """Weights of the point of triangle W[a] W[b] W[c] nearest the origin (Ericson,
    Real-Time Collision Detection 5.1.5, p = 0); the rest of lam is zeroed."""
    for k in range(4):
        lam[k] = 0.0
    aa, ab, ac = _dot(W, a, a), _dot(W, a, b), _dot(W, a, c)
    bb, bc, cc = _dot(W, b, b), _dot(W, b, c), _dot(W, c, c)
    d1, d2 = aa - ab, aa - ac  # (b - a).(p - a), (c - a).(p - a) with p = 0
    if d1 <= 0.0 and d2 <= 0.0:
        lam[a] = 1.0
        return
    d3, d4 = ab - bb, ab - bc
    if d3 >= 0.0 and d4 <= d3:
        lam[b] = 1.0
        return
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        t = d1 / (d1 - d3)
        lam[a], lam[b] = 1.0 - t, t
        return
    d5, d6 = ac - bc, ac - cc
    if d6 >= 0.0 and d5 <= d6:
        lam[c] = 1.0
        return
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        t = d2 / (d2 - d6)
        lam[a], lam[c] = 1.0 - t, t
        return
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        t = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        lam[b], lam[c] = 1.0 - t, t
        return
    total = va + vb + vc
    if total > 0.0:
        lam[a], lam[b], lam[c] = va / total, vb / total, vc / total
        return
    best = np.inf  # a flat triangle: its best edge
    edge = np.zeros(4)
    for i, j in ((a, b), (a, c), (b, c)):
        edge[:] = 0.0
        _segment(W, i, j, edge)
        n = _norm2_of(W, edge)
        if n < best:
            best = n
            for k in range(4):
                lam[k] = edge[k]


@njit(cache=CACHE)
def _norm2_of(W, lam):
    x = y = z = 0.0
    for k in range(4):
        x += lam[k] * W[k, 0]
        y += lam[k] * W[k, 1]
        z += lam[k] * W[k, 2]
    return x * x + y * y + z * z


@njit(cache=CACHE)
def _tetrahedron(W, lam):
    """Weights of the tetrahedron W[0..3]'s point nearest the origin: the origin
    (all four > 0) when inside, else the nearest point of its four faces (every
    face tried: which faces the origin sees is decided wrongly, by rounding, in
    the nearly flat tetrahedra GJK ends with)."""
    if _inside(W, lam):
        return
    best = np.inf
    face = np.zeros(4)
    for a, b, c in ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)):
        _triangle(W, a, b, c, face)
        n = _norm2_of(W, face)
        if n < best:
            best = n
            for k in range(4):
                lam[k] = face[k]


@njit(cache=CACHE)
def _inside(W, lam):
    """Whether the origin is strictly inside tetrahedron W[0..3]; if so, lam holds
    its barycentric weights (Cramer's rule)."""
    m = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            m[i, j] = W[j + 1, i] - W[0, i]
    scale = 0.0
    for i in range(3):
        for j in range(3):
            scale = max(scale, abs(m[i, j]))
    det = _det3(m)
    if not scale > 0.0 or abs(det) < 1e-12 * scale * scale * scale:
        return False
    t = np.empty(3)
    for col in range(3):
        mc = m.copy()
        for i in range(3):
            mc[i, col] = -W[0, i]
        t[col] = _det3(mc) / det
    w0 = 1.0 - t[0] - t[1] - t[2]
    if not (w0 > 0.0 and t[0] > 0.0 and t[1] > 0.0 and t[2] > 0.0):
        return False
    lam[0], lam[1], lam[2], lam[3] = w0, t[0], t[1], t[2]
    return True


@njit(cache=CACHE)
def _det3(m):
    return (
        m[0, 0] * (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1])
        - m[0, 1] * (m[1, 0] * m[2, 2] - m[1, 2] * m[2, 0])
        + m[0, 2] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0])
    )


@njit(cache=CACHE)
def gjk(ca, Ra, ea, cb, Rb, eb, on_a, on_b):
    """Distance of two cores (m; 0 when they meet); their closest points (world)
    go to on_a, on_b (3,). See the module docstring."""
    W, A, B = np.zeros((4, 3)), np.zeros((4, 3)), np.zeros((4, 3))
    lam, trial = np.zeros(4), np.zeros(4)
    ux, uy, uz = ca[0] - cb[0], ca[1] - cb[1], ca[2] - cb[2]
    if ux == 0.0 and uy == 0.0 and uz == 0.0:
        ux = 1.0
    # Point counts and indices are np.int64, never literals: numba compiles a function
    # once more for each literal argument a call gives it (_dot was compiled 7 times).
    n = np.int64(0)
    _support(ca, Ra, ea, -ux, -uy, -uz, A, n)
    _support(cb, Rb, eb, ux, uy, uz, B, n)
    for i in range(3):
        W[0, i] = A[0, i] - B[0, i]
    lam[0], n = 1.0, np.int64(1)
    for _ in range(GJK_ITERATIONS):
        vx = vy = vz = 0.0
        for k in range(n):
            vx += lam[k] * W[k, 0]
            vy += lam[k] * W[k, 1]
            vz += lam[k] * W[k, 2]
        vv = vx * vx + vy * vy + vz * vz
        if vv <= 1e-24:
            break
        _support(ca, Ra, ea, -vx, -vy, -vz, A, n)
        _support(cb, Rb, eb, vx, vy, vz, B, n)
        for i in range(3):
            W[n, i] = A[n, i] - B[n, i]
        if vv - (vx * W[n, 0] + vy * W[n, 1] + vz * W[n, 2]) <= GJK_TOLERANCE * vv:
            break  # no support point comes nearer: v is the nearest point of A - B
        trial[:] = 0.0
        if n + 1 == 2:
            _segment(W, n - 1, n, trial)  # points 0 and 1
        elif n + 1 == 3:
            _triangle(W, n - 2, n - 1, n, trial)  # points 0, 1 and 2
        else:
            _tetrahedron(W, trial)
        if n == 3 and trial[0] > 0.0 and trial[1] > 0.0 and trial[2] > 0.0 and trial[3] > 0.0:
            _mix(trial, A, B, n + 1, on_a, on_b)
            return 0.0  # the origin is inside: the cores overlap
        if _norm2_of(W, trial) >= vv:
            break  # rounding in a nearly flat simplex: |v| must shrink, so v stands
        n = _compact(W, A, B, trial, lam, n + 1)
    _mix(lam, A, B, n, on_a, on_b)
    if vv <= 1e-24:
        return 0.0
    dx, dy, dz = on_a[0] - on_b[0], on_a[1] - on_b[1], on_a[2] - on_b[2]
    return np.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=CACHE)
def _compact(W, A, B, trial, lam, n):
    """Keep the points of positive weight, in order; returns how many."""
    kept = 0
    for k in range(n):
        if trial[k] > 0.0:
            for i in range(3):
                W[kept, i], A[kept, i], B[kept, i] = W[k, i], A[k, i], B[k, i]
            lam[kept] = trial[k]
            kept += 1
    for k in range(kept, 4):
        lam[k] = 0.0
    return kept


@njit(cache=CACHE)
def _mix(lam, A, B, n, on_a, on_b):
    for i in range(3):
        on_a[i] = on_b[i] = 0.0
        for k in range(n):
            on_a[i] += lam[k] * A[k, i]
            on_b[i] += lam[k] * B[k, i]


@njit(cache=CACHE)
def penetration(ca, Ra, ea, cb, Rb, eb, axis_out):
    """How deep two cores are in each other (m, >= 0; 0 if apart), and into
    axis_out the unit world direction, from b toward a, that parts them soonest:
    the smallest overlap of their projections on the 15 separating axes (three
    face normals of each, and the cross products of an edge of each)."""
    depth = np.inf
    u = np.empty(3)
    for k in range(15):
        if k < 3:
            for i in range(3):
                u[i] = Ra[i, k]
        elif k < 6:
            for i in range(3):
                u[i] = Rb[i, k - 3]
        else:
            p, q = (k - 6) // 3, (k - 6) % 3
            u[0] = Ra[1, p] * Rb[2, q] - Ra[2, p] * Rb[1, q]
            u[1] = Ra[2, p] * Rb[0, q] - Ra[0, p] * Rb[2, q]
            u[2] = Ra[0, p] * Rb[1, q] - Ra[1, p] * Rb[0, q]
            norm = np.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
            if norm <= 1e-9:
                continue
            for i in range(3):
                u[i] /= norm
        reach = 0.0
        for j in range(3):
            reach += abs(u[0] * Ra[0, j] + u[1] * Ra[1, j] + u[2] * Ra[2, j]) * ea[j]
            reach += abs(u[0] * Rb[0, j] + u[1] * Rb[1, j] + u[2] * Rb[2, j]) * eb[j]
        along = u[0] * (ca[0] - cb[0]) + u[1] * (ca[1] - cb[1]) + u[2] * (ca[2] - cb[2])
        overlap = reach - abs(along)
        if overlap <= 0.0:
            for i in range(3):
                axis_out[i] = u[i]
            return 0.0
        if overlap < depth:
            depth = overlap
            sign = 1.0 if along >= 0.0 else -1.0
            for i in range(3):
                axis_out[i] = sign * u[i]
    return depth


@njit(cache=CACHE)
def posed_distance(Ta, ea, Tb, eb, on_a, on_b):
    """gjk for cores given as (4, 4) world poses and half extents."""
    return gjk(Ta[:3, 3], Ta[:3, :3], ea, Tb[:3, 3], Tb[:3, :3], eb, on_a, on_b)


@njit(cache=CACHE)
def posed_penetration(Ta, ea, Tb, eb, axis_out):
    """penetration for cores given as (4, 4) world poses and half extents."""
    return penetration(Ta[:3, 3], Ta[:3, :3], ea, Tb[:3, 3], Tb[:3, :3], eb, axis_out)


@njit(cache=CACHE)
def measure_pairs(poses, half, radius, a, b, maybe, within, witness, normal, distance):
    """The pairs (a[k], b[k]), k in `maybe`, of shapes at `poses` that are closer
    than `within` (m): their indices into `maybe` are returned, and for each, in
    order, its world witness points on the cores (witness (P, 2, 3), a then b), the
    unit normal from b toward a (P, 3) and the signed distance (P,), m: GJK where
    the cores are apart, the shallowest separating axis where they overlap (as
    ik.collision's _measure)."""
    kept = np.empty(maybe.shape[0], np.int64)
    count = 0
    on_a, on_b, axis = np.empty(3), np.empty(3), np.empty(3)
    for n in range(maybe.shape[0]):
        i, j = a[maybe[n]], b[maybe[n]]
        gap = posed_distance(poses[i], half[i], poses[j], half[j], on_a, on_b)
        if gap > 0.0:
            for x in range(3):
                axis[x] = (on_a[x] - on_b[x]) / gap
        else:
            gap = -posed_penetration(poses[i], half[i], poses[j], half[j], axis)
        gap -= radius[i] + radius[j]
        if gap >= within:
            continue
        for x in range(3):  # by element: a slice assignment compiles its error message
            witness[count, 0, x], witness[count, 1, x] = on_a[x], on_b[x]
            normal[count, x] = axis[x]
        distance[count] = gap
        kept[count] = n
        count += 1
    return kept[:count]


def warm_up() -> None:
    """Compile (or load) every signature SelfCollision calls."""
    pose, half, out = np.eye(4), np.full(3, 0.01), np.zeros(3)
    other = np.eye(4)
    other[0, 3] = 0.1
    posed_distance(pose, half, other, half, out, out.copy())
    posed_penetration(pose, half, pose, half, out)
    poses, halves, one = np.stack((pose, other)), np.stack((half, half)), np.ones(2)
    pairs = np.array([1], np.int64), np.array([0], np.int64)
    maybe = np.array([0], np.int64)
    outs = np.zeros((1, 2, 3)), np.zeros((1, 3)), np.zeros(1)
    measure_pairs(poses, halves, one * 0.0, *pairs, maybe, 0.2, *outs)
