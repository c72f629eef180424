"""sim: a byte-level simulated Dynamixel bus (issue 3; so far its packet layer).

Never imports hw: the two speak the protocol from opposite ends.
"""
