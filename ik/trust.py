"""The drag's trust: how much of its desired velocity a drag asks, step by step.

Plain Python on floats: ik.solver calls it, and ik.kernel compiles it with numba
(njit(next_trust)), so the two steps cannot drift apart.
"""

from __future__ import annotations

# next_trust's constants. TRUST_MIN: the least share a drag asks. TRUST_PREDICTED: a step
# predicting less decrease of f than this share of f tells nothing of the model's fit
# (rounding would be the ratio). TRUST_NEAR: a drag nearer its target than this (scaled
# error rows, dimensionless: 1e-4 of the model's length) is not stalled but there.
# TRUST_STALL: a held drag whose f falls by less than this share a step is stalled.
# TRUST_BACK: a target that moves so that f falls by this share of itself gives its drag
# its whole trust back (returned_trust).
TRUST_MIN, TRUST_PREDICTED, TRUST_NEAR, TRUST_STALL, TRUST_BACK = 1e-3, 1e-9, 1e-4, 1e-3, 1e-2


def next_trust(trust: float, before: float, predicted: float, after: float, held: bool) -> float:
    """The drag's trust for the next step: the share of its desired velocity it asks,
    and of level 2's step (everything solved in the drag's null space, or the drag).

    before, predicted, after: f = |e|^2 of the drag's scaled error rows (dimensionless)
    at the step's input, as the step's linear model J dq predicted them, and at its
    output, all against the step's target; held: the target did not move since the
    step before. With Levenberg-Marquardt's gain ratio rho = (before - after) /
    (before - predicted),

        trust' = clip(trust * 2^x, TRUST_MIN, 1),   fit = clip(4 rho - 2, -1, 1),

    halving where rho <= 1/4 and doubling where rho >= 3/4: x is fit, ramped in from 0
    over predicted decreases of TRUST_PREDICTED to twice that (of f); below them
    rounding would be the ratio. While the target is held, x <= 0,
    and a stalled drag halves it: x = min(x, stall), stall = clip(progress / TRUST_STALL
    - 2, -1, 0) with progress = (before - after) / before, ramped in over f from
    TRUST_NEAR^2 to twice that (nearer, the drag is there, not stalled). Every switch is
    a ramp, so that the numpy step and the kernel, whose f differ by rounding, agree.

    Every step is a Gauss-Newton step, exact to first order only. Past reach the
    residual is large, the curvature that J leaves out takes back the progress J
    predicts, and a step in a weak direction overshoots (rho < 0 exactly when it
    lands beyond the mirror point); and once the link is as near as it can get,
    level 2 (pins, limits, posture) works around a stretched, near-singular chain,
    where its own corrections overshoot. Either way a held drag would swing between
    two poses every tick; with the trust falling the pose settles and stays. A
    reachable drag fits its model (rho near 1) and keeps a trust of 1; a moving
    target lets the trust grow back within ten steps.
    """
    gain = before - predicted
    x = 0.0
    if gain > TRUST_PREDICTED * before:
        fit = min(max(4.0 * (before - after) / gain - 2.0, -1.0), 1.0)
        x = fit * min(gain / (TRUST_PREDICTED * before) - 1.0, 1.0)
    if held:
        x = min(x, 0.0)
        far = min(max(before / (TRUST_NEAR * TRUST_NEAR) - 1.0, 0.0), 1.0)
        if far > 0.0:
            stall = min(max((before - after) / (TRUST_STALL * before) - 2.0, -1.0), 0.0)
            x = min(x, far * stall)
    return min(max(trust * 2.0**x, TRUST_MIN), 1.0)


def returned_trust(trust: float, before: float, previous: float) -> float:
    """The trust a step starts with once the drag's target has moved: before, previous:
    f = |e|^2 of the link's error rows against the new target and against the old one,
    at the same pose. A target brought nearer the link (back into reach, say) asks for
    what the link can do again, and gets it at once, rather than ten steps later:

        trust = max(trust, clip((previous - before) / (TRUST_BACK previous), 0, 1)).
    """
    if not previous > 0.0:
        return trust
    back = min(max((previous - before) / (TRUST_BACK * previous), 0.0), 1.0)
    return max(trust, back)
