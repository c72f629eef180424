"""puppet.performance: what a puppet performs beyond a live drag: recordings, playback,
keyframes, re-solving, plots, planned moves and shows (timeline, audio, lipsync).
"""
