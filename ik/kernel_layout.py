"""The compiled step's packed inputs by name: the slots of its `params` and the rows
of its `joint_data` (ik.compiled writes them, ik.kernel reads them).

numba compiles these numbers into ik.kernel, and its cache looks at kernel.py
alone: a change here goes with a new VERSION, which kernel.py must name too (it
refuses to load otherwise), so that the cache is compiled again.
"""

VERSION = 2

# params: the step's flags and constants (float64)
(
    DRAG_FIRST, IDLE_POSTURE, GAIN_LIMIT, GAIN_POSTURE, MAX_STEP, RESOLVE_ITERATIONS,
    LIMIT_WEIGHT, N_DRAG, HAS_PREVIOUS,
    DAMP1_K0, DAMP1_W0, DAMP1_FLOOR, DAMP2_K0, DAMP2_W0, DAMP2_FLOOR,
    CLAMP_SLACK, COLLISION_MARGIN, VERLET_SKIN, TRUST, FLOATING,
) = range(20)  # fmt: skip
PARAMS = 20
DAMPING_END = DAMP2_FLOOR + 1  # params[DAMP1_K0:DAMPING_END]: (k0, w0, floor) x 2

# joint_data rows, each (nv,): rad or m, rad/s or m/s
(
    LOWER, UPPER, SPEED, SOFT_UPPER, SOFT_LOWER, UPPER_OFF, LOWER_OFF,
    POSTURE_WEIGHT, CONTINUOUS, REFERENCE,
) = range(10)  # fmt: skip
JOINT_ROWS = 10
