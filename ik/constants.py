"""Numbers more than one module of ik uses (the kernel gets them through its params)."""

# A joint that passes its bound by less than this (rad or m) is clipped, not locked and
# re-solved: a joint resting on its bound would otherwise be locked or not as rounding
# falls (1e-17 rad), and the re-solve would move the others by 1e-9 rad.
CLAMP_SLACK = 1e-10
VERLET_SKIN_M = 0.02  # how far a shape moves before the broad phase retests every pair (m)
