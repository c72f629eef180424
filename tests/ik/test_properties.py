"""Property test: whatever the drags, pins and dt, commands stay in range and in speed."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ik

from .conftest import URDF

MODELS = {
    "arm7": ik.load_urdf(URDF / "arm7.urdf"),
    "humanoid": ik.load_urdf(URDF / "humanoid.urdf"),
    "humanoid-floating": ik.load_urdf(URDF / "humanoid.urdf", floating_base=True),
}

vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3)


@st.composite
def scenarios(draw):
    name = draw(st.sampled_from(sorted(MODELS)))
    model = MODELS[name]
    unit = draw(st.lists(st.floats(0.0, 1.0), min_size=model.nq, max_size=model.nq))
    lo = np.where(np.isfinite(model.lower), model.lower, -np.pi)
    hi = np.where(np.isfinite(model.upper), model.upper, np.pi)
    q = lo + (hi - lo) * np.array(unit)
    links = st.sampled_from(model.link_names)
    pins = draw(
        st.lists(
            st.tuples(links, st.sampled_from(["position", "orientation", "pose"])),
            max_size=3,
            unique_by=lambda p: p[0],
        )
    )
    drag = draw(links)
    offsets = draw(st.lists(vectors, min_size=1, max_size=4))
    dt = draw(st.floats(0.001, 0.05))
    priority = draw(st.sampled_from(["drag_first", "pins_first"]))
    return model, q, pins, drag, offsets, dt, priority


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenarios())
def test_commands_stay_within_range_and_speed(scenario):
    model, q, pins, drag, offsets, dt, priority = scenario
    solver = ik.PinDragSolver(model, priority=priority)
    for link, axes in pins:
        solver.pin(link, axes=axes)
    start = model.link_pose(q, drag)[:3, 3]
    vmax = np.minimum(model.velocity_limit * dt, solver.options.max_step)
    for offset in offsets:  # each offset is held for a few steps, like a mouse drag
        solver.drag(drag, start + np.array(offset) * 0.5)
        for _ in range(5):
            q_next = solver.step(q, dt)
            assert np.all(np.isfinite(q_next))
            assert np.all(q_next >= model.lower) and np.all(q_next <= model.upper)
            joints = slice(6, None) if model.floating_base else slice(None)
            assert np.all(np.abs(q_next - q)[joints] <= vmax[joints] + 1e-12)
            q = q_next
