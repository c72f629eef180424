"""puppet.control: the control loop and what it obeys: commands, joints and their limits,
faults, the thermal budget, the motion step, wiring a puppet to its bus.
"""
