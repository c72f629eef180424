"""The compiled PinDragSolver step: ik.solver's maths in one numba function.

ik.solver (with ik.constraints and ik.linalg) stays the readable reference;
this is the same step, written so that a control tick costs a few dozen
microseconds and grows linearly with the tree:

- Kinematics walk the tree once, parent first, and a task's Jacobian walks
  only its link's ancestors: O(links + depth per task), no (links x nodes)
  ancestor matrix.
- On wide trees (over WOODBURY_WIDTH coordinates), level 2 is solved without
  forming any nv x nv matrix. With F = J1 (level 1's
  rows), N = (F F^T + floor I)^-1, W = I - F^T N F, S = J2 W and D the summed
  diagonal weights, its normal matrix is

      A = S^T S + W D W + k2 I = D' + U M U^T,   D' = D + k2 I,
      U = [F^T, D F^T, S^T],   M^-1 = [[0, -N^-1, 0], [-N^-1, -F D F^T, 0], [0, 0, I]]

  so A^-1 b = D'^-1 b - D'^-1 U K^-1 U^T D'^-1 b with K = M^-1 + U^T D'^-1 U
  (Woodbury): one m x m solve, m = 2 r1 + r2 rows, and O(nv m^2) work.
- The eigendecompositions are LAPACK's dsyevd, as in ik.linalg.

tests/ik/test_kernel.py holds both to the same commands within 1e-9 rad, for fixed
and floating bases.

Every array is float64 or int64 and C-contiguous; ik.compiled.CompiledStep
packs them. `info` out: [k1, k2, sigma1, sigma2, scale, moved, trust, failed].

The code is plain loops over scalars on purpose: numba compiles every numpy
array expression, `@` layout and np.linalg routine separately (a second or more
each; a minute for a first version written with them), loops in a fraction of
that, and at these sizes (tens of rows) loops run as fast as BLAS.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import kernel_layout as L
from .trust import next_trust, returned_trust

CACHE = True  # compiled once per machine into __pycache__; later starts load it
LAYOUT_VERSION = 3  # ik.kernel_layout's: numba's cache sees a change here, not there
if L.VERSION != LAYOUT_VERSION:
    raise ImportError(f"ik.kernel_layout is version {L.VERSION}: set kernel.LAYOUT_VERSION too")
# Sums may be reassociated (vectorised) and multiply-adds fused: rounding-level
# differences only. Not the full fastmath: limits and caps are often infinite.
LOOPS = {"reassoc", "contract"}
# Trees wider than this (and than twice their rows) solve level 2 by Woodbury, linear
# in the tree; narrower ones form the nv x nv matrix, which is as cheap there and
# better conditioned: where D is much larger than k2, W D W + k2 I nearly cancels
# in Woodbury's small matrix, and rounding grows a millionfold (1e-9 rad seen).
WOODBURY_WIDTH = 256
# Up to this width W is formed and W D W multiplied out, as ik.linalg does (the
# low-rank expansion of W D W cancels terms of size D down to D floor / sigma^2);
# wider, wherever level 1's column groups make that the cheaper form (_add_wdw).
EXPLICIT_WIDTH = 64
# Matrix products of at least this many multiply-adds call BLAS (numba's np.dot, no
# Python in between): from about that size BLAS beats a compiled loop.
BLAS_MACS = 2000
# Cholesky factors of at least this order come from LAPACK; below, the loop is faster.
LAPACK_CHOLESKY = 128
# Symmetric blocks up to this order are taken apart by Jacobi rotations, larger ones
# by LAPACK's dsyevd: numba's eigh copies, checks and queries its workspace, which
# for a 3 x 3 pin block was a tenth of a panda step.
JACOBI_ORDER = 8
# error_model="numpy": x / 0 is inf or nan, as in ik.solver, not a ZeroDivisionError.


@njit(cache=CACHE, error_model="numpy")
def _copy_frames(source, out):
    """out[:] = source for (n, 4, 4) arrays, as a loop: numba compiles a slice
    assignment from an array with its shape-mismatch message, string formatting
    and all (5-8 s a kind in numba's compile events; 7 s off the whole first
    compile, measured side by side)."""
    for k in range(source.shape[0]):
        for i in range(4):
            for j in range(4):
                out[k, i, j] = source[k, i, j]


@njit(cache=CACHE, error_model="numpy")
def frames_of(q, node_i, node_f, basis, frames, floating):
    """World frames of a tree into `frames` (n + 1 or more, 4, 4): the root, then each
    node's child frame, parent first (any frame after those is left as it is). The
    root is the identity, or with `floating` the base pose of q[:6] (position m,
    rotation vector rad: ik.model). A node's local transform is b0 + s b1 + c b2 + t b3
    of its basis (ik.model), (s, c, t) = (sin, 1 - cos, 0) of its angle when
    revolute, (0, 0, offset) when prismatic. node_i: (parent frame, master,
    revolute); node_f: (multiplier, offset, axis)."""
    n = node_i.shape[0]
    local = np.empty((4, 4))
    for a in range(4):
        for b in range(4):
            frames[0, a, b] = 1.0 if a == b else 0.0
    if floating:
        _rot_exp(q[3], q[4], q[5], frames[0])
        frames[0, 0, 3], frames[0, 1, 3], frames[0, 2, 3] = q[0], q[1], q[2]
    for i in range(n):
        theta = node_f[i, 0] * q[node_i[i, 1]] + node_f[i, 1]
        s, c, t = 0.0, 0.0, theta
        if node_i[i, 2]:
            s, c, t = np.sin(theta), 1.0 - np.cos(theta), 0.0
        # By index, not through views (basis[i + 1], frames[k]): every view numba makes
        # in a loop costs an NRT incref and decref, a call each.
        for e in range(16):
            local[e // 4, e % 4] = (
                basis[i + 1, 0, e]
                + s * basis[i + 1, 1, e]
                + c * basis[i + 1, 2, e]
                + t * basis[i + 1, 3, e]
            )
        _compose_in(frames, node_i[i, 0], local, i + 1)


@njit(cache=CACHE, error_model="numpy")
def _rot_exp(r0, r1, r2, out):
    """out[:3, :3] = so3.exp((r0, r1, r2)) (rad), by Rodrigues' formula as so3.exp."""
    theta2 = r0 * r0 + r1 * r1 + r2 * r2
    theta = np.sqrt(theta2)
    if theta < 1e-8:
        a, b = 1.0, 0.5
    else:
        a, b = np.sin(theta) / theta, (1.0 - np.cos(theta)) / theta2
    # K = [r]x; K^2 = r r^T - theta^2 I
    r = (r0, r1, r2)
    for i in range(3):
        for j in range(3):
            out[i, j] = (1.0 if i == j else 0.0) + b * (r[i] * r[j] - (theta2 if i == j else 0.0))
    out[0, 1] -= a * r2
    out[1, 0] += a * r2
    out[0, 2] += a * r1
    out[2, 0] -= a * r1
    out[1, 2] -= a * r0
    out[2, 1] += a * r0


@njit(cache=CACHE, error_model="numpy")
def _compose_in(frames, a, B, out):
    """frames[out] = frames[a] @ B for rigid transforms, by index (see frames_of)."""
    for r in range(3):
        for c in range(4):
            frames[out, r, c] = (
                frames[a, r, 0] * B[0, c] + frames[a, r, 1] * B[1, c] + frames[a, r, 2] * B[2, c]
            )
        frames[out, r, 3] += frames[a, r, 3]
    frames[out, 3, 0], frames[out, 3, 1], frames[out, 3, 2] = 0.0, 0.0, 0.0
    frames[out, 3, 3] = 1.0


@njit(cache=CACHE, error_model="numpy")
def _compose(A, B, out):
    """out = A @ B for rigid transforms (last rows 0 0 0 1)."""
    for r in range(3):
        for c in range(4):
            out[r, c] = A[r, 0] * B[0, c] + A[r, 1] * B[1, c] + A[r, 2] * B[2, c]
        out[r, 3] += A[r, 3]
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


@njit(cache=CACHE, error_model="numpy")
def _point_jacobian(frames, frame, p, node_i, node_f, J, floating):
    """J (6, nv) = the world Jacobian of world point p, moved by `frame`: each
    ancestor node adds m (z x (p - o), z) (revolute) or m (z, 0) to its master's column;
    a floating base's twist (v, w) (world) adds (I, -[p - p_base]x; 0, I) in columns
    0-5. A frame past the tree's (the world: obstacles) is moved by nothing."""
    J[:] = 0.0
    if frame > node_i.shape[0]:
        return
    if floating:
        d0, d1, d2 = p[0] - frames[0, 0, 3], p[1] - frames[0, 1, 3], p[2] - frames[0, 2, 3]
        J[0, 0], J[1, 1], J[2, 2], J[3, 3], J[4, 4], J[5, 5] = 1.0, 1.0, 1.0, 1.0, 1.0, 1.0
        J[0, 4], J[0, 5], J[1, 3] = d2, -d1, -d2
        J[1, 5], J[2, 3], J[2, 4] = d0, d1, -d0
    while frame != 0:
        j = frame - 1
        # frames[frame] by index: no view per ancestor (frames_of); z as scalars: no array
        a0, a1, a2 = node_f[j, 2], node_f[j, 3], node_f[j, 4]
        z0 = frames[frame, 0, 0] * a0 + frames[frame, 0, 1] * a1 + frames[frame, 0, 2] * a2
        z1 = frames[frame, 1, 0] * a0 + frames[frame, 1, 1] * a1 + frames[frame, 1, 2] * a2
        z2 = frames[frame, 2, 0] * a0 + frames[frame, 2, 1] * a1 + frames[frame, 2, 2] * a2
        col, m = node_i[j, 1], node_f[j, 0]
        if node_i[j, 2]:
            d0 = p[0] - frames[frame, 0, 3]
            d1, d2 = p[1] - frames[frame, 1, 3], p[2] - frames[frame, 2, 3]
            J[0, col] += m * (z1 * d2 - z2 * d1)
            J[1, col] += m * (z2 * d0 - z0 * d2)
            J[2, col] += m * (z0 * d1 - z1 * d0)
            J[3, col] += m * z0
            J[4, col] += m * z1
            J[5, col] += m * z2
        else:
            J[0, col] += m * z0
            J[1, col] += m * z1
            J[2, col] += m * z2
        frame = node_i[j, 0]


@njit(cache=CACHE, error_model="numpy")
def _rot_log(R, exact, out):
    """Rotation vector (rad) of R into out (3,): so3.log when exact, else so3.log_many's
    formula (the task errors use that one; both turn to so3.log near pi)."""
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    w0, w1, w2 = 0.5 * (R[2, 1] - R[1, 2]), 0.5 * (R[0, 2] - R[2, 0]), 0.5 * (R[1, 0] - R[0, 1])
    if c <= -0.99:
        _log_near_pi(R, c, w0, w1, w2, out)
        return
    if exact and c > 0.9999:
        f = 1.0 + (1.0 - min(c, 1.0)) / 3.0
    elif exact:
        theta = np.arccos(c)
        f = theta / np.sin(theta)
    else:
        theta = np.arccos(min(max(c, -1.0), 1.0))
        s = np.sin(theta)
        f = theta / s if s > 1e-9 else 1.0
    out[0], out[1], out[2] = w0 * f, w1 * f, w2 * f


@njit(cache=CACHE, error_model="numpy")
def _log_near_pi(R, c, w0, w1, w2, out):
    """so3.log's branch near pi: the axis from the symmetric part, the sign from w."""
    k, best = 0, -np.inf
    for a in range(3):
        if R[a, a] - c > best:
            k, best = a, R[a, a] - c
    u = np.empty(3)
    for a in range(3):
        u[a] = (0.5 * (R[a, k] + R[k, a]) - (c if a == k else 0.0)) / np.sqrt(max(best, 1e-300))
    norm = np.sqrt(u[0] ** 2 + u[1] ** 2 + u[2] ** 2)
    sign = -1.0 if u[0] * w0 + u[1] * w1 + u[2] * w2 < 0 else 1.0
    angle = np.arctan2(np.sqrt(w0 * w0 + w1 * w1 + w2 * w2), c)
    for a in range(3):
        out[a] = sign * u[a] / norm * angle


@njit(cache=CACHE, error_model="numpy")
def _r_rt(A, B, out):
    """out (3, 3) = A[:3, :3] @ B[:3, :3].T; returns out."""
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[j, 0] + A[i, 1] * B[j, 1] + A[i, 2] * B[j, 2]
    return out


@njit(cache=CACHE, error_model="numpy")
def task_rows(frames, tree, tasks, drag, dt, errors):
    """Rows of the link tasks in task order, as constraints.LinkTaskSet.rows.

    tree: (node_i, node_f, link_frame, link_offset, nv, floating); tasks: (task_i: link, six
    held flags; task_f: point (link frame, m), gain, caps, six row scales;
    targets (k, 4, 4), the pins'); drag: (n_drag, target, previous target,
    has_previous), the drag being task 0 when n_drag is 1 (its target there is
    not read: the drag's own arrays come as they are, no copy a tick). Writes
    the position and orientation error norms into errors (k, 2). Returns (J, v),
    held rows only, pre-weighted."""
    node_i, node_f, link_frame, link_offset, nv, floating = tree
    task_i, task_f, targets = tasks
    n_drag, drag_target, previous, has_previous = drag
    k = task_i.shape[0]
    rows = 0
    for i in range(k):
        for a in range(6):
            rows += task_i[i, 1 + a]
    J, v = np.empty((rows, nv)), np.empty(rows)
    Ji, pose, R, scratch = np.empty((6, nv)), np.empty((4, 4)), np.empty((3, 3)), np.empty(12)
    e, rot, p = scratch[:6], scratch[6:9], scratch[9:]  # one allocation, not three
    row = 0
    for i in range(k):
        held = task_i[i, 1:]
        target = drag_target if i < n_drag else targets[i]
        frame = link_frame[task_i[i, 0]]
        _compose(frames[frame], link_offset[task_i[i, 0]], pose)
        for a in range(3):
            p[a] = pose[a, 3] + pose[a, 0] * task_f[i, 0] + pose[a, 1] * task_f[i, 1]
            p[a] += pose[a, 2] * task_f[i, 2]
        _point_jacobian(frames, frame, p, node_i, node_f, Ji, floating)
        for a in range(3):
            e[a] = (target[a, 3] - p[a]) * held[a]
            e[3 + a] = 0.0
        turns = held[3] or held[4] or held[5]
        if turns:
            # np.bool_: for a literal True or False numba compiles _rot_log once each
            _rot_log(_r_rt(target, pose, R), np.bool_(False), rot)
            for a in range(3):
                e[3 + a] = rot[a] * held[3 + a]
        errors[i, 0] = np.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2)
        errors[i, 1] = np.sqrt(e[3] ** 2 + e[4] ** 2 + e[5] ** 2)
        g = min(task_f[i, 3] * dt, 1.0)
        for a in range(6):
            e[a] *= g / dt
        if i < n_drag and has_previous:
            for a in range(3):
                e[a] += (target[a, 3] - previous[a, 3]) * ((1 - g) / dt)
            if turns:
                _rot_log(_r_rt(target, previous, R), np.bool_(True), rot)
                for a in range(3):
                    e[3 + a] += rot[a] * ((1 - g) / dt)
        for half in range(2):
            norm = np.sqrt(e[3 * half] ** 2 + e[3 * half + 1] ** 2 + e[3 * half + 2] ** 2)
            factor = min(1.0, task_f[i, 4 + half] / max(norm, 1e-300))
            for a in range(3 * half, 3 * half + 3):
                e[a] *= factor
        for a in range(6):
            if held[a]:
                for c in range(nv):
                    J[row, c] = Ji[a, c] * task_f[i, 6 + a]
                v[row] = e[a] * task_f[i, 6 + a]
                row += 1
    return J, v


@njit(cache=CACHE, error_model="numpy")
def diagonal_rows(q, dt, active, joint_data, params, use_posture):
    """Summed weight d and weighted-mean target r of the limit and posture rows
    (constraints.JointLimits, Posture; PinDragSolver's _combine). Updates
    `active` (+1 upper, -1 lower) with the hysteresis. joint_data, params: see step."""
    n = q.shape[0]
    hi, lo, hi_off, lo_off = (
        joint_data[L.SOFT_UPPER],
        joint_data[L.SOFT_LOWER],
        joint_data[L.UPPER_OFF],
        joint_data[L.LOWER_OFF],
    )
    post_w, continuous, reference = (
        joint_data[L.POSTURE_WEIGHT],
        joint_data[L.CONTINUOUS],
        joint_data[L.REFERENCE],
    )
    weight = params[L.LIMIT_WEIGHT]
    d, r = np.zeros(n), np.zeros(n)
    g_lim = min(params[L.GAIN_LIMIT] * dt, 1.0) / dt
    g_post = min(params[L.GAIN_POSTURE] * dt, 1.0) / dt
    for i in range(n):
        was = active[i]
        up = q[i] > (hi_off[i] if was == 1 else hi[i])
        down = q[i] < (lo_off[i] if was == -1 else lo[i])
        active[i] = int(up) - int(down)
        d[i] = abs(active[i]) * weight
        t_lim = 0.0
        if active[i] == 1:
            t_lim = min(0.0, hi[i] - q[i]) * g_lim
        elif active[i] == -1:
            t_lim = max(0.0, lo[i] - q[i]) * g_lim
        wt = d[i] * t_lim
        if use_posture:
            err = reference[i] - q[i]
            if continuous[i] > 0:
                err = (err + np.pi) % (2 * np.pi) - np.pi
            d[i] += post_w[i]
            wt += post_w[i] * (err * g_post)
        r[i] = wt / d[i] if d[i] > 0 else 0.0
    return d, r


@njit(cache=CACHE, error_model="numpy")
def _damping_of(lam, k0, w0, floor):
    """ik.linalg.Damping.of for one Gram eigenvalue lam."""
    weak = max(1.0 - lam / (w0 * w0), 0.0)
    return floor + k0 * weak * weak


@njit(cache=CACHE, fastmath=LOOPS, error_model="numpy")
def _add(A, B, sign):
    """A + sign B, elementwise, sign +-1 (a loop: numba's checked array arithmetic
    compiles slowly)."""
    out = np.empty_like(A)
    a, b, o = A.ravel(), B.ravel(), out.ravel()
    for i in range(a.shape[0]):
        o[i] = a[i] + sign * b[i]
    return out


@njit(cache=CACHE, error_model="numpy")
def _abt(A, B, alpha):
    """A diag(alpha) B.T for A (r, n), B (s, n), alpha (n,): _dot_t of the scaled A
    (one loop function for both: each is a compile in every library that calls it)."""
    r, n = A.shape[0], A.shape[1]
    scaled = np.empty((r, n))
    for i in range(r):
        for k in range(n):
            scaled[i, k] = A[i, k] * alpha[k]
    return _dot_t(scaled, B)


@njit(cache=CACHE, fastmath=LOOPS, error_model="numpy")
def _dot_t(A, B):
    """A B^T for A (r, n), B (s, n): a loop below BLAS_MACS multiply-adds, BLAS dgemm
    above."""
    r, s, n = A.shape[0], B.shape[0], A.shape[1]
    if r * s * n < BLAS_MACS or r == 0 or s == 0 or n == 0:
        out = np.empty((r, s))
        for i in range(r):
            for j in range(s):
                acc = 0.0
                for k in range(n):
                    acc += A[i, k] * B[j, k]
                out[i, j] = acc
        return out
    return np.dot(A, B.T)


@njit(cache=CACHE, fastmath=LOOPS, error_model="numpy")
def _add_ab(C, A, B, sign):
    """C += sign A B, in place, for A (r, m), B (m, n): a row of B for each nonzero
    entry of A, so that A's exact zeros cost one test each; returns C."""
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            a = sign * A[i, j]
            if a != 0.0:
                for c in range(B.shape[1]):
                    C[i, c] += a * B[j, c]
    return C


@njit(cache=CACHE, error_model="numpy")
def _sparse(A):
    """Whether at most a third of A's entries are nonzero: there _add_ab's products
    by rows beat BLAS (level 2's pins on limbs of a tree), and above, BLAS wins
    by up to 5 times (a chain, where every row is full)."""
    nonzero = 0
    for x in A.ravel():
        nonzero += x != 0.0
    return 3 * nonzero <= A.size


@njit(cache=CACHE, fastmath=LOOPS, error_model="numpy")
def _ax(A, x):
    """A @ x."""
    out = np.zeros(A.shape[0])
    for i in range(A.shape[0]):
        acc = 0.0
        for k in range(A.shape[1]):
            acc += A[i, k] * x[k]
        out[i] = acc
    return out


@njit(cache=CACHE, fastmath=LOOPS, error_model="numpy")
def _atx(A, x):
    """A.T @ x."""
    out = np.zeros(A.shape[1])
    for k in range(A.shape[0]):
        for j in range(A.shape[1]):
            out[j] += x[k] * A[k, j]
    return out


@njit(cache=CACHE, fastmath=LOOPS, error_model="numpy")
def _lu_solve(K, x):
    """K^-1 x by LU with partial pivoting (K symmetric indefinite here); overwrites both."""
    n = K.shape[0]
    for c in range(n):
        p = c
        for i in range(c + 1, n):
            if abs(K[i, c]) > abs(K[p, c]):
                p = i
        if p != c:
            for j in range(n):
                K[c, j], K[p, j] = K[p, j], K[c, j]
            x[c], x[p] = x[p], x[c]
        if K[c, c] == 0.0:
            continue
        for i in range(c + 1, n):
            f = K[i, c] / K[c, c]
            for j in range(c + 1, n):
                K[i, j] -= f * K[c, j]
            x[i] -= f * x[c]
    for c in range(n - 1, -1, -1):
        acc = x[c]
        for j in range(c + 1, n):
            acc -= K[c, j] * x[j]
        x[c] = acc / K[c, c] if K[c, c] != 0.0 else 0.0
    return x


@njit(cache=CACHE, error_model="numpy")
def _woodbury(F, gram_floor, S, d, k2, b):
    """A^-1 b for A = S^T S + W D W + k2 I (see the module docstring);
    gram_floor = F F^T + floor I = N^-1."""
    r1, r2, n = F.shape[0], S.shape[0], b.shape[0]
    m = 2 * r1 + r2
    dinv, x = np.empty(n), np.empty(n)
    for i in range(n):
        dinv[i] = 1.0 / (d[i] + k2)
        x[i] = b[i] * dinv[i]
    if m == 0:
        return x
    Ut = np.empty((m, n))
    for i in range(n):
        for a in range(r1):
            Ut[a, i] = F[a, i]
            Ut[r1 + a, i] = F[a, i] * d[i]
        for a in range(r2):
            Ut[2 * r1 + a, i] = S[a, i]
    K = _abt(Ut, Ut, dinv)
    for i in range(r1):
        for j in range(r1):
            fdf = 0.0
            for c in range(n):
                fdf += F[i, c] * d[c] * F[j, c]
            K[i, r1 + j] -= gram_floor[i, j]
            K[r1 + i, j] -= gram_floor[i, j]
            K[r1 + i, r1 + j] -= fdf
    for i in range(2 * r1, m):
        K[i, i] += 1.0
    z = _lu_solve(K, _ax(Ut, x))
    back = _atx(Ut, z)
    for i in range(n):
        x[i] -= dinv[i] * back[i]
    return x


@njit(cache=CACHE, error_model="numpy")
def _dense_solve(F, NF, S, d, k2, b):
    """A^-1 b for A = S^T S + W D W + k2 I formed as an nv x nv matrix (Cholesky), as
    ik.linalg does: better conditioned than Woodbury when D is tiny beside k2's
    floor, and as cheap while the tree is no wider than twice its rows.
    NF = null F, with null = (F F^T + floor I)^-1.
    W D W = D - F^T C - C^T F + B^T (F D F^T) B with B = NF, C = B D."""
    n, r1 = b.shape[0], F.shape[0]
    St = np.ascontiguousarray(S.T)  # S^T S: by rows of S where the pins leave most zero
    A = _add_ab(np.zeros((n, n)), St, S, 1.0) if _sparse(S) else _dot_t(St, St)
    # W itself, then W D W, as ik.linalg rounds, where it is cheaper than the low-rank form
    explicit = r1 > 0 and _add_wdw(A, F, NF, d, n <= EXPLICIT_WIDTH)
    if r1 and not explicit:
        # B^T E B - F^T C - C^T F = Y + Y^T with Y = [B; F]^T [E B / 2; -C]: one
        # n x n product of inner width 2 r1 instead of three of width r1.
        B = NF
        E = _abt(F, F, d)
        EB = _dot_t(E, np.ascontiguousarray(B.T))  # E B
        left, right = np.empty((n, 2 * r1)), np.empty((n, 2 * r1))
        for a in range(r1):
            for i in range(n):
                left[i, a], left[i, r1 + a] = B[a, i], F[a, i]
                right[i, a], right[i, r1 + a] = 0.5 * EB[a, i], -B[a, i] * d[i]
        Y = _dot_t(left, right)
        for i in range(n):
            for j in range(i + 1):
                sym = Y[i, j] + Y[j, i]
                A[i, j] += sym
                if i != j:
                    A[j, i] += sym
    for i in range(n):
        A[i, i] += k2 if explicit else d[i] + k2
    if n >= LAPACK_CHOLESKY:  # blocked: the loop's n^3 / 6 falls behind from here
        for i in range(n):
            if not A[i, i] > 0.0:
                return _lu_solve(A, b.copy())
        return _cholesky_solve(np.linalg.cholesky(A), b)
    L, ok = _cholesky(A, 0.0)
    if not ok:
        return _lu_solve(A, b.copy())
    return _cholesky_solve(L, b)


@njit(cache=CACHE, error_model="numpy")
def _column_groups(F):
    """(group, groups): each column's group, the columns linked through rows of F
    nonzero in both (the joints one set of pins moves together), -1 for a column
    that no row touches; and the number of groups."""
    r, n = F.shape
    root = np.empty(n, np.int64)
    for c in range(n):
        root[c] = c
    touched = np.empty(n, np.int64)  # (np.empty's spelling here: each one is a compile)
    for c in range(n):
        touched[c] = 0
    for k in range(r):
        first = -1
        for c in range(n):
            if F[k, c] == 0.0:
                continue
            touched[c] = 1
            a = c
            while root[a] != a:
                a = root[a]
            if first < 0:
                first = a
            elif a != first:  # join the two trees under the smaller column
                root[max(a, first)] = min(a, first)
                first = min(a, first)
    group, groups = np.empty(n, np.int64), 0
    for c in range(n):
        a = c
        while root[a] != a:
            a = root[a]
        if not touched[c]:
            group[c] = -1
        elif a == c:
            group[c] = groups
            groups += 1
        else:
            group[c] = group[a]  # a < c: already numbered
    return group, groups


@njit(cache=CACHE, fastmath=LOOPS, error_model="numpy")
def _add_wdw(A, F, NF, d, always):
    """A += W D W for W = I - F^T NF, group by group of F's columns (_column_groups),
    and True; unless `always`, only where that is cheaper than the low-rank form
    (sum m_g^3 <= 2 r1 n^2), else False, A untouched.

    NF = null F with null block diagonal in F's row blocks (_level_one), so W is
    the identity outside the groups and block diagonal in them: the groups' blocks
    (I - F_g^T NF_g) D_g (I - F_g^T NF_g) are every nonzero term of the n x n
    products (W D W^T, W symmetric: half of them, mirrored), at sum m_g^3 / 2 instead
    of n^3 (three pins on a 29-joint humanoid: groups of 6, 6 and 10 joints)."""
    r, n = F.shape
    group, groups = _column_groups(F)
    cubes = 0
    for g in range(groups if not always else 0):
        m = 0
        for c in range(n):
            m += group[c] == g
        cubes += m * m * m
    if cubes > 2 * r * n * n:
        return False
    for c in range(n):
        if group[c] < 0:
            A[c, c] += d[c]
    cols, rows = np.empty(n, np.int64), np.empty(r, np.int64)
    # Made once, each group using its top left corner: an allocation costs as much
    # as a small group's products.
    Fg, NFg, W, WD = np.empty((r, n)), np.empty((r, n)), np.empty((n, n)), np.empty((n, n))
    for g in range(groups):
        m, p = 0, 0
        for c in range(n):
            if group[c] == g:
                cols[m] = c
                m += 1
        for k in range(r):
            for c in range(n):
                if F[k, c] != 0.0:
                    if group[c] == g:
                        rows[p] = k
                        p += 1
                    break
        for k in range(p):  # gathered: the loops below run along rows
            for a in range(m):
                Fg[k, a], NFg[k, a] = F[rows[k], cols[a]], NF[rows[k], cols[a]]
        for a in range(m):
            for b in range(m):
                W[a, b] = 1.0 if a == b else 0.0
        for k in range(p):
            for a in range(m):
                f = Fg[k, a]
                for b in range(m):
                    W[a, b] -= f * NFg[k, b]
        for a in range(m):
            for c in range(m):
                WD[a, c] = W[a, c] * d[cols[c]]
        for a in range(m):  # W is symmetric: (W D W)_ab = sum_c (W D)_ac W_bc, along rows
            for b in range(a + 1):
                acc = 0.0
                for c in range(m):
                    acc += WD[a, c] * W[b, c]
                A[cols[a], cols[b]] += acc
                if a != b:
                    A[cols[b], cols[a]] += acc
    return True


@njit(cache=CACHE, error_model="numpy")
def _project(F, NF, x):
    """W x = x - F^T NF x, into level 1's null space (NF = (F F^T + floor I)^-1 F)."""
    back = _atx(F, _ax(NF, x))
    for i in range(x.shape[0]):
        x[i] -= back[i]
    return x


@njit(cache=CACHE, fastmath=LOOPS, error_model="numpy")
def _cholesky(G, shift):
    """Lower Cholesky factor of G + shift I, and whether G + shift I is positive definite.

    A row of G whose first nonzero column is right of j has L[i, j] = 0 (the factor
    has no entry left of a row's first nonzero: George and Liu's envelope), and is
    skipped there. Level 2's matrix is block diagonal in the limbs that share no
    pin. (The sums themselves run from column 0: a loop from the envelope's edge
    is not vectorised, four times slower at 100 joints.) Until column i, L[i, i]
    marks whether row i has had a nonzero yet: no array for the envelope."""
    n = G.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        acc = G[j, j] + shift
        for k in range(j):
            acc -= L[j, k] * L[j, k]
        if not acc > 0.0:  # also catches NaN
            return L, False
        L[j, j] = np.sqrt(acc)
        for i in range(j + 1, n):
            if L[i, i] == 0.0 and G[i, j] == 0.0:  # nothing of row i yet, nor here
                continue
            L[i, i] = 1.0
            acc = G[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            L[i, j] = acc / L[j, j]
    return L, True


@njit(cache=CACHE, fastmath=LOOPS, error_model="numpy")
def _spd_inverse(L):
    """(L L^T)^-1 = L^-T L^-1 from a Cholesky factor L: the triangular inverse, then
    the symmetric product, n^3/3 multiply-adds in all (n solves by the factor cost
    n^3, and several times the time at the block sizes of two humanoids' pins)."""
    n = L.shape[0]
    upper = np.zeros((n, n))  # (L^-1)^T, kept by rows so that every inner loop runs along one
    for j in range(n):
        upper[j, j] = 1.0 / L[j, j]
        for i in range(j + 1, n):
            acc = 0.0
            for k in range(j, i):
                acc -= L[i, k] * upper[j, k]
            upper[j, i] = acc / L[i, i]
    inv = np.empty((n, n))
    for i in range(n):
        for j in range(i + 1):
            acc = 0.0
            for k in range(i, n):  # upper[j, k] = 0 for k < j <= i
                acc += upper[i, k] * upper[j, k]
            inv[i, j] = acc
            inv[j, i] = acc
    return inv


@njit(cache=CACHE, error_model="numpy")
def _level_one(J1, v1, damp):
    """(x1, null, gram, k1, sigma1, ok) as ik.linalg.Damping.inverses: x1 = J1* v1
    damped per direction, null = (J1 J1^T + floor I)^-1, gram = J1 J1^T.

    gram is taken apart into the blocks it is diagonal in (pins that share no
    joint: every cross term is exactly 0), and each is inverted on its own
    (_block_inverses): by Cholesky where every singular value is above w0, by
    its eigendecomposition where not. The inverses are functions of gram, so the
    blocks give them whole; where all are well conditioned they are, to the bit,
    the whole gram's Cholesky inverse (its factor has exact zeros across blocks),
    at a fraction of its n^3 (three 6-row pins: 108 multiply-adds, not 972)."""
    n, r1 = J1.shape[1], J1.shape[0]
    gram = _dot_t(J1, J1)
    block = _blocks(gram)
    one_block = True
    for i in range(r1):
        one_block &= block[i] == 0
    if one_block:  # no copy into a sub-block
        task, null, k1, s1, ok = _block_inverses(gram, damp)
        if not ok:
            return np.zeros(n), gram, gram, 0.0, 0.0, False
        return _atx(J1, _ax(task, v1)), null, gram, k1, s1, True
    task, null = np.zeros((r1, r1)), np.zeros((r1, r1))
    k1, s1 = 0.0, np.inf
    rows = np.empty(r1, np.int64)
    for b in range(r1):
        if block[b] != b:  # a block is named by its smallest row: b is none's
            continue
        sub = _sub_block(gram, block, b, rows)
        m = sub.shape[0]
        sub_task, sub_null, kb, sb, ok = _block_inverses(sub, damp)
        if not ok:
            return np.zeros(n), gram, gram, 0.0, 0.0, False
        for i in range(m):
            for j in range(m):
                task[rows[i], rows[j]] = sub_task[i, j]
                null[rows[i], rows[j]] = sub_null[i, j]
        k1, s1 = max(k1, kb), min(s1, sb)
    return _atx(J1, _ax(task, v1)), null, gram, k1, s1, True


@njit(cache=CACHE, error_model="numpy")
def _blocks(G):
    """Each row's block of a symmetric G: the smallest row linked to it through
    nonzero entries. G is block diagonal in these blocks, under a permutation."""
    r = G.shape[0]
    block = np.empty(r, np.int64)
    for i in range(r):
        block[i] = i
    for i in range(r):
        for j in range(i):
            if G[i, j] != 0.0 and block[i] != block[j]:
                old, new = max(block[i], block[j]), min(block[i], block[j])
                for k in range(r):
                    if block[k] == old:
                        block[k] = new
    return block


@njit(cache=CACHE, error_model="numpy")
def _sub_block(G, block, b, rows):
    """G's rows and columns in block b (_blocks) as a matrix of their own; rows[:m]
    gets their indices in G."""
    m = 0
    for i in range(b, G.shape[0]):
        if block[i] == b:
            rows[m] = i
            m += 1
    sub = np.empty((m, m))
    for i in range(m):
        for j in range(m):
            sub[i, j] = G[rows[i], rows[j]]
    return sub


@njit(cache=CACHE, error_model="numpy")
def _block_inverses(G, damp):
    """(task, null, k, sigma, ok) of Damping.inverses for one block G."""
    r = G.shape[0]
    _, fine = _cholesky(G, -damp[1] * damp[1])
    if fine:
        L, _ = _cholesky(G, damp[2])
        null = _spd_inverse(L)
        return null, null, damp[2], damp[1], True
    lam, U = _eigh(G)
    for i in range(r):
        if not np.isfinite(lam[i]):
            return G, G, 0.0, 0.0, False
    k = 0.0
    scaled, inv_floor = np.empty((r, r)), np.empty((r, r))
    for j in range(r):
        lam[j] = max(lam[j], 0.0)
        kj = _damping_of(lam[j], damp[0], damp[1], damp[2])
        k = max(k, kj)
        for i in range(r):
            scaled[i, j] = U[i, j] / (lam[j] + kj)
            inv_floor[i, j] = U[i, j] / (lam[j] + damp[2])
    U = np.ascontiguousarray(U)
    return _dot_t(scaled, U), _dot_t(inv_floor, U), k, np.sqrt(lam[0]), True


@njit(cache=CACHE, error_model="numpy")
def _level_two_damping(S, k0, w0, floor):
    """(k2, sigma2) of ik.linalg.Damping.__call__ for the block S.

    The Gram matrix S S^T is block diagonal in the rows of pins that share no
    joint (_blocks), and its smallest eigenvalue is the smallest of its blocks'.
    Taken whole, the feet of identical humanoids tie, and inverse iteration
    leaves them to dsyevd, a large share of the step at a hundred joints."""
    r = S.shape[0]
    gram = (
        _add_ab(np.zeros((r, r)), S, np.ascontiguousarray(S.T), 1.0) if _sparse(S) else _dot_t(S, S)
    )
    _, ok = _cholesky(gram, -w0 * w0)
    if ok:
        return floor, w0
    block, rows, lam2 = _blocks(gram), np.empty(r, np.int64), np.inf
    one_block = True
    for i in range(r):
        one_block &= block[i] == 0
    if one_block:  # no copy, and no second test
        lam2 = _smallest_eigenvalue(gram)
    for b in range(0 if one_block else r):
        if block[b] != b:
            continue
        sub = _sub_block(gram, block, b, rows)
        _, fine = _cholesky(sub, -w0 * w0)  # above w0^2: not the smallest
        if not fine:
            lam2 = min(lam2, _smallest_eigenvalue(sub))
    if lam2 == np.inf:  # every block passed where the whole did not: by rounding
        return floor, w0
    return _damping_of(lam2, k0, w0, floor), np.sqrt(lam2)


@njit(cache=CACHE, error_model="numpy")
def _eigh(G):
    """(lam, U) of a symmetric G as np.linalg.eigh gives them: eigenvalues ascending,
    eigenvectors in U's columns. Up to JACOBI_ORDER by _jacobi, else LAPACK."""
    if G.shape[0] <= JACOBI_ORDER:
        lam, U, ok = _jacobi(G)
        if ok:
            return lam, U
    return np.linalg.eigh(G)


@njit(cache=CACHE, error_model="numpy")
def _jacobi(G):
    """(lam, U, converged): cyclic Jacobi. Each rotation R in the (p, q) plane, with
    theta = (a_qq - a_pp) / (2 a_pq), t = sign(theta) / (|theta| + sqrt(theta^2 + 1)),
    c = 1 / sqrt(t^2 + 1), s = t c, makes a_pq of R^T A R zero; U collects the
    rotations. An a_pq below eps sqrt(|a_pp a_qq|) is left, which keeps the small
    eigenvalues of a semi-definite G to high relative accuracy (Demmel and
    Veselic 1992), at least as accurate as dsyevd's. Sweeps end when one rotates
    nothing."""
    n = G.shape[0]
    A, U = G.copy(), np.zeros((n, n))
    for i in range(n):
        U[i, i] = 1.0
    for _sweep in range(60):
        rotated = False
        for p in range(n - 1):
            for q in range(p + 1, n):
                apq = A[p, q]
                if abs(apq) <= 2.2e-16 * np.sqrt(abs(A[p, p] * A[q, q])) or apq == 0.0:
                    continue
                rotated = True
                theta = (A[q, q] - A[p, p]) / (2.0 * apq)
                if abs(theta) > 1e150:
                    t = 0.5 / theta
                else:
                    t = 1.0 / (abs(theta) + np.sqrt(theta * theta + 1.0))
                    t = -t if theta < 0.0 else t
                c = 1.0 / np.sqrt(t * t + 1.0)
                s = t * c
                # R^T A R by its closed form, on one triangle mirrored: a_pp - t a_pq,
                # a_qq + t a_pq, a_pq = 0, and rows p, q rotated.
                A[p, p] -= t * apq
                A[q, q] += t * apq
                A[p, q] = A[q, p] = 0.0
                for k in range(n):
                    if k != p and k != q:
                        akp, akq = A[k, p], A[k, q]
                        A[k, p] = A[p, k] = c * akp - s * akq
                        A[k, q] = A[q, k] = s * akp + c * akq
                    ukp, ukq = U[k, p], U[k, q]
                    U[k, p], U[k, q] = c * ukp - s * ukq, s * ukp + c * ukq
        if not rotated:
            break
    lam = np.empty(n)
    for i in range(n):
        lam[i] = A[i, i]
    order = _ascending(lam)
    out_lam, out_U = np.empty(n), np.empty((n, n))
    for j in range(n):
        out_lam[j] = lam[order[j]]
        for i in range(n):
            out_U[i, j] = U[i, order[j]]
    return out_lam, out_U, not rotated


@njit(cache=CACHE, error_model="numpy")
def _ascending(lam):
    """np.argsort(lam) for an array of up to 15 floats: an insertion sort, NaN last,
    as numba's quicksort is below 16 items. (np.argsort itself compiles numba's
    whole quicksort, two seconds of the first compile.)"""
    n = lam.shape[0]
    order = np.empty(n, np.int64)
    for i in range(n):
        order[i] = i
    for i in range(1, n):
        k, v = order[i], lam[order[i]]
        j = i
        while j > 0 and (
            v < lam[order[j - 1]] or (np.isnan(lam[order[j - 1]]) and not np.isnan(v))
        ):
            order[j] = order[j - 1]
            j -= 1
        order[j] = k
    return order


@njit(cache=CACHE, fastmath=LOOPS, error_model="numpy")
def _smallest_eigenvalue(G):
    """The smallest eigenvalue of a symmetric positive semi-definite G, clipped at 0.

    Inverse iteration and its Rayleigh quotient x^T G x, which is exact to
    rounding once x is within 1e-8 of the eigenvector: a few solves when the
    smallest eigenvalue stands apart (a rank-deficient block, the usual case),
    and LAPACK's dsyevd when it converges slowly (a near-tie, as between the
    feet of identical humanoids). dsyevd alone costs as much as the rest of
    a 30-joint step."""
    n = G.shape[0]
    trace = 0.0
    for i in range(n):
        trace += G[i, i]
    L, ok = _cholesky(G, 1e-13 * trace + 1e-300)
    if not ok:
        return max(_eigh(G)[0][0], 0.0)
    x = np.empty(n)  # loops, not array expressions: each of those is a compile of its own
    for i in range(n):
        x[i] = 1.0 / np.sqrt(n)
    mu, change = np.inf, np.inf
    for iteration in range(30):
        y = _cholesky_solve(L, x)
        norm = 0.0
        for i in range(n):
            norm += y[i] * y[i]
        norm = np.sqrt(norm)
        for i in range(n):
            x[i] = y[i] / norm
        gx = _ax(G, x)
        before, mu = mu, 0.0
        for i in range(n):
            mu += x[i] * gx[i]
        last, change = change, abs(mu - before)
        if change <= 1e-14 * trace:
            return max(mu, 0.0)
        if iteration >= 3 and change > 0.25 * last:  # a near-tie: it would crawl
            break
    return max(_eigh(G)[0][0], 0.0)


@njit(cache=CACHE, fastmath=LOOPS, error_model="numpy")
def _cholesky_solve(L, b):
    """(L L^T)^-1 b."""
    n = L.shape[0]
    x = b.copy()
    for i in range(n):
        acc = x[i]
        for k in range(i):
            acc -= L[i, k] * x[k]
        x[i] = acc / L[i, i]
    for i in range(n - 1, -1, -1):
        acc = x[i]
        for k in range(i + 1, n):
            acc -= L[k, i] * x[k]
        x[i] = acc / L[i, i]
    return x


@njit(cache=CACHE, error_model="numpy")
def two_level(J1, v1, J2, v2, d, r, damp, info):
    """ik.linalg.prioritized_solve. Returns (qdot, x1, ok); info[:4] gets k1, k2,
    sigma1, sigma2. damp: [k0, w0, floor] of level 1, then of level 2."""
    n, r1, r2 = J1.shape[1], J1.shape[0], J2.shape[0]
    k1, s1, k2, s2 = damp[2], np.inf, damp[5], np.inf
    # Each array made only on the branch that needs it (an allocation and a fill each:
    # a tenth of a small tree's step was NRT allocations). S is only read below.
    if r1:
        x1, null, gram, k1, s1, ok = _level_one(J1, v1, damp)
        if not ok:
            return x1, x1, False
        # NF = null J1 and S = J2 - (J2 J1^T) NF, by rows of J1 and NF for each
        # nonzero entry of null and J2 J1^T (_add_ab): null is block diagonal, and
        # J2 J1^T is zero wherever a pin shares no joint with level 2's rows.
        NF = _add_ab(np.zeros((r1, n)), null, J1, 1.0)
        S = np.empty((r2, n))
        for a in range(r2):
            for c in range(n):
                S[a, c] = J2[a, c]
        S = _add_ab(S, _dot_t(J2, J1), NF, -1.0)
    else:
        x1, gram, NF, S = np.zeros(n), np.zeros((0, 0)), np.zeros((0, n)), J2
    if r2:
        k2, s2 = _level_two_damping(S, damp[3], damp[4], damp[5])
        b = _atx(S, _add(v2, _ax(J2, x1), -1.0))
    else:
        b = np.zeros(n)
    c = np.empty(n)
    for i in range(n):
        c[i] = d[i] * (r[i] - x1[i])
    if r1:
        c = _project(J1, NF, c)
    rhs = _add(b, c, 1.0)
    if n > WOODBURY_WIDTH and n > 2 * (2 * r1 + r2):
        for i in range(r1):  # N^-1 = J1 J1^T + floor I (this step's own gram, used no more)
            gram[i, i] += damp[2]
        y = _woodbury(J1, gram, S, d, k2, rhs)
    else:
        y = _dense_solve(J1, NF, S, d, k2, rhs)
    if r1:
        y = _project(J1, NF, y)
    info[0], info[1], info[2], info[3] = k1, k2, s1, s2
    return _add(x1, y, 1.0), x1, True


@njit(cache=CACHE, error_model="numpy")
def priority_scale(primary, total, cap):
    """ik.linalg.priority_scale: (qdot, s)."""
    n = total.shape[0]
    fits, primary_fits = True, True
    for i in range(n):
        fits &= abs(total[i]) <= cap[i]
        primary_fits &= abs(primary[i]) <= cap[i]
    if fits:
        return total.copy(), 1.0
    if not primary_fits:
        k = np.inf
        for i in range(n):
            k = min(k, cap[i] / max(abs(primary[i]), 1e-300))
        return primary * k, -k
    s = np.inf
    for i in range(n):
        b = total[i] - primary[i]
        if b != 0.0:
            s = min(s, (cap[i] - np.sign(b) * primary[i]) / abs(b))
    s = min(max(s, 0.0), 1.0)
    out = np.empty(n)
    for i in range(n):
        out[i] = primary[i] + s * (total[i] - primary[i])
    return out, s


@njit(cache=CACHE, error_model="numpy")
def _columns(J, v, qdot, locked):
    """J's free columns, and v less what the locked columns already contribute."""
    free = 0
    for c in range(J.shape[1]):
        free += not locked[c]
    out, rest = np.empty((J.shape[0], free)), v.copy()
    for i in range(J.shape[0]):
        f = 0
        for c in range(J.shape[1]):
            if locked[c]:
                rest[i] -= J[i, c] * qdot[c]
            else:
                out[i, f] = J[i, c]
                f += 1
    return out, rest


@njit(cache=CACHE, error_model="numpy")
def _free(x, locked):
    """x's entries where not locked."""
    free = 0
    for i in range(x.shape[0]):
        free += not locked[i]
    out = np.empty(free)
    f = 0
    for i in range(x.shape[0]):
        if not locked[i]:
            out[f] = x[i]
            f += 1
    return out


@njit(cache=CACHE, error_model="numpy")
def _share_of_two(x, x1, share):
    """x = x1 + share (x - x1) in place: level 2's part of a solve scaled by share."""
    if share != 1.0:
        for i in range(x.shape[0]):
            x[i] = x1[i] + share * (x[i] - x1[i])


@njit(cache=CACHE, error_model="numpy")
def _drag_residual(frames, task_i, task_f, link_frame, link_offset, target, pose, R, e):
    """The drag's (task 0's) error rows scaled as its rows of J, into e (6,): zero on
    the axes it does not hold (constraints.LinkTaskSet.residual)."""
    link = task_i[0, 0]
    _compose(frames[link_frame[link]], link_offset[link], pose)
    for a in range(3):
        p = pose[a, 3] + pose[a, 0] * task_f[0, 0] + pose[a, 1] * task_f[0, 1]
        e[a] = target[a, 3] - (p + pose[a, 2] * task_f[0, 2])
        e[3 + a] = 0.0
    if task_i[0, 4] or task_i[0, 5] or task_i[0, 6]:
        _rot_log(_r_rt(target, pose, R), np.bool_(False), e[3:])
    for a in range(6):
        e[a] *= task_f[0, 6 + a]


# The drag's trust: the reference's own functions, compiled (plain float arithmetic).
_next_trust = njit(cache=CACHE, error_model="numpy")(next_trust)
_returned_trust = njit(cache=CACHE, error_model="numpy")(returned_trust)


@njit(cache=CACHE, error_model="numpy")
def _squares(e):
    total = 0.0
    for a in range(e.shape[0]):
        total += e[a] * e[a]
    return total


@njit(cache=CACHE, error_model="numpy")
def velocity(q, dt, levels, d, r, bounds, cap, locked, damp, iterations, info):
    """Solve, scale to the speed caps, and lock joints that would leave range, as
    PinDragSolver._velocity. Returns (qdot, locked); info[:5] gets k, sigma, scale;
    info[6] is the drag's trust, level 2's share."""
    J1, v1, J2, v2 = levels
    lower, upper, slack = bounds
    n = q.shape[0]
    locked = locked.copy()
    qdot = np.zeros(n)
    for attempt in range(iterations + 1):
        none_locked = True
        for i in range(n):
            none_locked &= not locked[i]
        if none_locked:
            x, x1, ok = two_level(J1, v1, J2, v2, d, r, damp, info)
            if not ok:
                return qdot, locked, False
            _share_of_two(x, x1, info[6])
            qdot, info[4] = priority_scale(x1, x, cap)
        else:
            A1, b1 = _columns(J1, v1, qdot, locked)
            A2, b2 = _columns(J2, v2, qdot, locked)
            x, x1, ok = two_level(A1, b1, A2, b2, _free(d, locked), _free(r, locked), damp, info)
            if not ok:
                return qdot, locked, False
            _share_of_two(x, x1, info[6])
            part, info[4] = priority_scale(x1, x, _free(cap, locked))
            f = 0
            for i in range(n):
                if not locked[i]:
                    qdot[i] = part[f]
                    f += 1
        over = False
        for i in range(n):
            over |= not (lower[i] - slack <= q[i] + qdot[i] * dt <= upper[i] + slack)
        if not over or attempt == iterations:
            break
        for i in range(n):
            after = q[i] + qdot[i] * dt
            if after > upper[i] + slack or after < lower[i] - slack:
                qdot[i] = ((upper[i] if after > upper[i] else lower[i]) - q[i]) / dt
                locked[i] = True
    return qdot, locked, True


@njit(cache=CACHE, error_model="numpy")
def step(q, dt, params, tree, tasks, rows, shapes, state, out, q_new):
    """One PinDragSolver step (see ik.solver) from q (clipped into range); the new q
    (rad or m) is written into q_new (nv,), so that no array is boxed on the way
    out. A q that is not finite leaves info[7] = 2 and q_new unwritten (the
    caller's check names the joints). The inputs are ik.kernel_layout's named
    tuples, as ik.compiled.CompiledStep packs them:

    params (PARAMS,): by kernel_layout's names (the flags, gains, damping, slack,
        collision margin and skin, the drag's trust, the floating base).
    tree (Tree): the model, its joint data (ranges, speeds, soft limits, posture
        weights and reference) and where each link sits.
    tasks (Tasks): the link tasks (task_rows) and the joint targets.
    rows (Rows): rows made outside (couplings, contacts, balance, a CoM pin), each
        put with its group: TOP first at level 1, HELD beside the pins, DRIVEN
        beside the drag; none for r = 0.
    shapes (Shapes): self-collision's broad phase at the clipped q (shapes_near;
        P = 0 for none), within the collision margin (m), with its skin (m).
    state (State): the limit rows' state, updated; the locked joints; the frames
        at the clipped q, written (the self-collision rows are built on them).
    out: errors (k, 2), joint errors (m,), clamped (nv,), the limit rows' state
        after this step's update (nv,), info (8,), flat."""
    joint_data, node_i, node_f, basis = tree.joint_data, tree.node_i, tree.node_f, tree.basis
    link_frame, link_offset = tree.link_frame, tree.link_offset
    task_i, task_f, targets = tasks.task_i, tasks.task_f, tasks.targets
    drag_target, previous, joint_tasks = tasks.drag_target, tasks.previous, tasks.joint_tasks
    active, locked, frames_out = state.active, state.locked, state.frames
    nv, k, m = q.shape[0], task_i.shape[0], joint_tasks.shape[0]
    lower, upper = joint_data[L.LOWER], joint_data[L.UPPER]
    out[:] = 0.0
    errors = out[: 2 * k].reshape((k, 2))
    info = out[2 * k + m + 2 * nv :]
    info[0], info[1], info[2], info[3], info[4], info[5] = 0, 0, np.inf, np.inf, 1, 0
    info[6], info[7] = params[L.TRUST], 0  # the drag's trust: this step's, until the next one's
    x = q_new
    for i in range(nv):
        if not np.isfinite(q[i]):
            info[7] = 2
            return
        x[i] = min(max(q[i], lower[i]), upper[i])
    n_drag, floating = int(params[L.N_DRAG]), params[L.FLOATING] > 0
    frames = frames_out
    frames_of(x, node_i, node_f, basis, frames, floating)
    shapes.found[0] = 0
    if shapes.pairs.shape[0] > 0:
        shapes_near(
            frames,
            shapes.shape_i,
            shapes.shape_f,
            shapes.pairs,
            shapes.memory,
            shapes.found,
            params[L.COLLISION_MARGIN],
            params[L.VERLET_SKIN],
        )
    tree = (node_i, node_f, link_frame, link_offset, nv, floating)
    drag = (n_drag, drag_target, previous, params[L.HAS_PREVIOUS] > 0)
    J, v = task_rows(frames, tree, (task_i, task_f, targets), drag, dt, errors)
    scratch = np.empty(37)  # the drag's error rows at q (against its target, and the old)
    held = False
    if n_drag:
        pose, R = scratch[12:28].reshape((4, 4)), scratch[28:37].reshape((3, 3))
        _drag_residual(frames, task_i, task_f, link_frame, link_offset, drag_target, pose, R,
                       scratch[:6])  # fmt: skip
        held = params[L.HAS_PREVIOUS] > 0
        for i in range(4):
            for j in range(4):
                held &= drag_target[i, j] == previous[i, j]
        if params[L.HAS_PREVIOUS] > 0 and not held and info[6] != 1.0:
            _drag_residual(frames, task_i, task_f, link_frame, link_offset, previous, pose, R,
                           scratch[6:12])  # fmt: skip
            info[6] = _returned_trust(info[6], _squares(scratch[:6]), _squares(scratch[6:12]))
        if params[L.DRAG_FIRST] > 0:  # the trust scales the drag's rows at level 1 (at 2, velocity)
            for row in range(split_of(task_i, n_drag)):
                v[row] *= info[6]
    moving = n_drag > 0 or params[L.IDLE_POSTURE] > 0
    for i in range(rows.v.shape[0]):  # rows from outside asking for motion
        moving |= rows.v[i] != 0.0
    for i in range(m):
        out[2 * k + i] = abs(joint_tasks[i, 1] - x[int(joint_tasks[i, 0])])
        moving |= out[2 * k + i] > 0
    use_posture = n_drag > 0 or params[L.IDLE_POSTURE] > 0
    d, r = diagonal_rows(x, dt, active, joint_data, params, use_posture)
    for i in range(nv):  # the report's copy: active is updated again next step
        out[2 * k + m + nv + i] = active[i]
    still = not moving
    for i in range(n_drag, k):
        still &= errors[i, 0] <= 1e-12 and errors[i, 1] <= 1e-12
    if still:
        return
    drag_first = params[L.DRAG_FIRST] > 0
    levels = _levels(x, dt, (J, v), task_i, joint_tasks, n_drag, drag_first, rows)
    cap = np.empty(nv)
    for i in range(nv):
        cap[i] = min(params[L.MAX_STEP], joint_data[L.SPEED, i] * dt) / dt
    bounds = (lower, upper, params[L.CLAMP_SLACK])
    damp = params[L.DAMP1_K0 : L.DAMPING_END]
    qdot, now, ok = velocity(
        x, dt, levels, d, r, bounds, cap, locked, damp, int(params[L.RESOLVE_ITERATIONS]), info
    )
    info[7] = not ok
    turn = np.empty((3, 3, 3))
    if floating:  # the base turns by exp(w dt) in the world frame, as ik.solver integrates
        _rot_exp(qdot[3] * dt, qdot[4] * dt, qdot[5] * dt, turn[0])
        _rot_exp(x[3], x[4], x[5], turn[1])
        for i in range(3):
            for j in range(3):
                turn[2, i, j] = (turn[0, i, 0] * turn[1, 0, j] + turn[0, i, 1] * turn[1, 1, j]
                                 + turn[0, i, 2] * turn[1, 2, j])  # fmt: skip
    for i in range(nv):
        out[2 * k + m + i] = now[i] and not locked[i]
        x[i] = min(max(x[i] + qdot[i] * dt, lower[i]), upper[i])
    if floating:
        rotation = np.empty(3)
        _rot_log(turn[2], np.bool_(True), rotation)
        for a in range(3):
            x[3 + a] = min(max(rotation[a], lower[3 + a]), upper[3 + a])
    info[5] = ok
    if n_drag and ok:
        tree = (node_i, node_f, basis, link_frame, link_offset, floating)
        info[6] = _trust_after(x, qdot * dt, tree, task_i, task_f, J, drag_target, held,
                               info[6], scratch)  # fmt: skip


@njit(cache=CACHE, error_model="numpy")
def _trust_after(x, dq, tree, task_i, task_f, J, target, held, trust, scratch):
    """The drag's trust after a step of dq to x (PinDragSolver._next_trust), from its
    error rows at the step's input (scratch[:6]) and rows of J (the first of J), and
    its error at x."""
    node_i, node_f, basis, link_frame, link_offset, floating = tree
    e0, pose, R = scratch[:6], scratch[12:28].reshape((4, 4)), scratch[28:37].reshape((3, 3))
    frames = np.empty((node_i.shape[0] + 1, 4, 4))
    frames_of(x, node_i, node_f, basis, frames, floating)
    e1 = np.empty(6)
    _drag_residual(frames, task_i, task_f, link_frame, link_offset, target, pose, R, e1)
    before, predicted, after, row = 0.0, 0.0, 0.0, 0
    for a in range(6):
        before += e0[a] * e0[a]
        after += e1[a] * e1[a]
        if task_i[0, 1 + a]:
            left = e0[a]
            for c in range(dq.shape[0]):
                left -= J[row, c] * dq[c]
            predicted += left * left
            row += 1
    return _next_trust(trust, before, predicted, after, held)


@njit(cache=CACHE, error_model="numpy")
def split_of(task_i, n_drag):
    """How many of the task rows are the drag's (its held axes; 0 without a drag)."""
    split = 0
    for a in range(6 * n_drag):
        split += task_i[0, 1 + a]
    return split


@njit(cache=CACHE, error_model="numpy")
def _levels(q, dt, task_rows, task_i, joint_tasks, n_drag, drag_first, rows):
    """(J1, v1, J2, v2). The driven rows: the drag's, the joint targets', then the
    DRIVEN `rows`; the held: the pins', then the HELD rows; in the priority mode's
    order, the TOP rows first at level 1. task_rows: (J, v) of task_rows."""
    J, v = task_rows
    nv, m, e = q.shape[0], joint_tasks.shape[0], rows.v.shape[0]
    split = split_of(task_i, n_drag)
    if m == 0 and e == 0:  # views of J: no row is written after task_rows made it
        if drag_first:
            return J[:split], v[:split], J[split:], v[split:]
        return J[split:], v[split:], J[:split], v[:split]
    count = np.zeros(3, np.int64)
    for i in range(e):
        count[rows.group[i]] += 1
    n_driven, n_held = split + m + count[L.DRIVEN], J.shape[0] - split + count[L.HELD]
    first = n_driven if drag_first else n_held
    J1, v1 = np.zeros((count[L.TOP] + first, nv)), np.empty(count[L.TOP] + first)
    J2, v2 = np.zeros((n_driven + n_held - first, nv)), np.empty(n_driven + n_held - first)
    Jd, vd, d = (J1, v1, count[L.TOP]) if drag_first else (J2, v2, 0)
    Jh, vh, h = (J2, v2, 0) if drag_first else (J1, v1, count[L.TOP])
    for i in range(split):
        _copy_row(J, v, i, Jd, vd, d + i)
    for i in range(m):
        j, target, rate = int(joint_tasks[i, 0]), joint_tasks[i, 1], joint_tasks[i, 2]
        Jd[d + split + i, j] = 1.0
        vd[d + split + i] = min(max((target - q[j]) / dt, -rate), rate)
    for i in range(J.shape[0] - split):
        _copy_row(J, v, split + i, Jh, vh, h + i)
    top, d, h = 0, d + split + m, h + J.shape[0] - split
    for i in range(e):
        if rows.group[i] == L.TOP:
            _copy_row(rows.J, rows.v, i, J1, v1, top)
            top += 1
        elif rows.group[i] == L.DRIVEN:
            _copy_row(rows.J, rows.v, i, Jd, vd, d)
            d += 1
        else:
            _copy_row(rows.J, rows.v, i, Jh, vh, h)
            h += 1
    return J1, v1, J2, v2


@njit(cache=CACHE, error_model="numpy")
def _copy_row(J, v, i, J_out, v_out, row):
    """Row i of (J, v) into row `row` of (J_out, v_out), by loop (see _copy_frames)."""
    v_out[row] = v[i]
    for c in range(J.shape[1]):
        J_out[row, c] = J[i, c]


@njit(cache=CACHE, error_model="numpy")
def distance_rows(frames, node_i, node_f, nv, floating, frame_a, frame_b, witness, normal):
    """(c, nv) gradients of c distances in the velocity coordinates (m per rad or m):
    row k = n_k^T (J_a - J_b), J_a the translational Jacobian of the world point
    witness[k, 0] moved by frame frame_a[k], J_b of witness[k, 1] by frame_b[k],
    n_k = normal[k] (world). frames: the tree's world frames (frames_of), the world
    sentinel after them; floating: whether the root is a floating base."""
    c = frame_a.shape[0]
    rows = np.zeros((c, nv))
    J = np.empty((6, nv))
    for k in range(c):
        for side in range(2):
            frame = frame_a[k] if side == 0 else frame_b[k]
            sign = 1.0 if side == 0 else -1.0
            _point_jacobian(frames, frame, witness[k, side], node_i, node_f, J, floating)
            for col in range(nv):
                rows[k, col] += sign * (
                    normal[k, 0] * J[0, col] + normal[k, 1] * J[1, col] + normal[k, 2] * J[2, col]
                )
    return rows


# ---- self-collision's broad phase (ik.collision), inside the step ----------------------
# A shape's row of shape_f: its pose in its frame (16, row-major), its core's half
# extents (3), its swept radius and its bounding radius (m).
SHAPE_F = 21


@njit(cache=CACHE, error_model="numpy")
def pair_gap(poses, shape_f, i, j, stop):
    """A lower bound on the distance (m) of shapes i and j at world `poses` (S, 4, 4):
    their bounding spheres' gap and, where that is under `stop`, the larger gap of
    their projections on the six face normals of their cores, less both radii."""
    dx = poses[i, 0, 3] - poses[j, 0, 3]
    dy = poses[i, 1, 3] - poses[j, 1, 3]
    dz = poses[i, 2, 3] - poses[j, 2, 3]
    spheres = np.sqrt(dx * dx + dy * dy + dz * dz) - shape_f[i, 20] - shape_f[j, 20]
    if spheres >= stop:
        return spheres
    gap = -np.inf
    for side in range(2):
        s = i if side == 0 else j
        for axis in range(3):
            ux, uy, uz = poses[s, 0, axis], poses[s, 1, axis], poses[s, 2, axis]
            reach = 0.0
            for col in range(3):
                reach += abs(ux * poses[i, 0, col] + uy * poses[i, 1, col]
                             + uz * poses[i, 2, col]) * shape_f[i, 16 + col]  # fmt: skip
                reach += abs(ux * poses[j, 0, col] + uy * poses[j, 1, col]
                             + uz * poses[j, 2, col]) * shape_f[j, 16 + col]  # fmt: skip
            gap = max(gap, abs(ux * dx + uy * dy + uz * dz) - reach)
    return max(spheres, gap - shape_f[i, 19] - shape_f[j, 19])


@njit(cache=CACHE, error_model="numpy")
def maybe_near(poses, shape_f, pairs, within):
    """Indices k of the shape pairs (P, 2) whose pair_gap is under `within` (m)."""
    out = np.empty(pairs.shape[0], np.int64)
    found = 0
    for k in range(pairs.shape[0]):
        if pair_gap(poses, shape_f, pairs[k, 0], pairs[k, 1], within) < within:
            out[found] = k
            found += 1
    return out[:found]


@njit(cache=CACHE, error_model="numpy")
def shapes_near(frames, shape_i, shape_f, pairs, memory, found, within, skin):
    """maybe_near for shapes on a tree's world `frames`: shape s on frame shape_i[s].
    memory (2 S + ceil(P / 16), 4, 4): the shapes' poses, written; the reference
    poses; then each pair's pair_gap there (flat). found (P + 1,): the count, then
    the indices.

    Pairs far apart are not tested every call (a Verlet list). No point of shape s
    has moved more than m_s = |c_s - c_s,ref| + bound_s |R_s - R_s,ref|_F since the
    references were taken, so a pair whose gap there less m_i + m_j is still
    `within` or more cannot be nearer. When some m_s passes `skin` (m), or at the
    first call (a zero reference), the references are taken again."""
    S, P = shape_i.shape[0], pairs.shape[0]
    for s in range(S):
        F, P_s = frames[shape_i[s]], memory[s]
        for r in range(3):
            for c in range(4):
                P_s[r, c] = (F[r, 0] * shape_f[s, c] + F[r, 1] * shape_f[s, 4 + c]
                             + F[r, 2] * shape_f[s, 8 + c])  # fmt: skip
            P_s[r, 3] += F[r, 3]
        P_s[3, 0], P_s[3, 1], P_s[3, 2], P_s[3, 3] = 0.0, 0.0, 0.0, 1.0
    gaps = memory[2 * S :]
    moved = np.empty(S)
    worst = 0.0 if memory[S, 3, 3] == 1.0 else np.inf
    for s in range(S):
        shift, turn = 0.0, 0.0
        for r in range(3):
            shift += (memory[s, r, 3] - memory[S + s, r, 3]) ** 2
            for c in range(3):
                turn += (memory[s, r, c] - memory[S + s, r, c]) ** 2
        moved[s] = np.sqrt(shift) + shape_f[s, 20] * np.sqrt(turn)
        worst = max(worst, moved[s])
    if worst > skin:
        _copy_frames(memory[:S], memory[S : 2 * S])
        moved[:] = 0.0
        for k in range(P):  # a pair further than this cannot come near before the next
            gap = pair_gap(memory, shape_f, pairs[k, 0], pairs[k, 1], within + 2.0 * skin)
            gaps[k // 16, (k % 16) // 4, k % 4] = gap
    count = 0
    for k in range(P):
        i, j = pairs[k, 0], pairs[k, 1]
        if gaps[k // 16, (k % 16) // 4, k % 4] - moved[i] - moved[j] >= within:
            continue  # as far as it was, less what both have moved: still not near
        if pair_gap(memory, shape_f, i, j, within) < within:
            found[1 + count] = k
            count += 1
    found[0] = count
