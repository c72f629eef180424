"""Drift of a show's motion from its audio over a minute: `python bench/show_drift.py`.

A 60 s show on the marionette (the bundled keyframes in turn every 1.5 s, the
jaw on a synthesised voice) played on the simulated bus as `puppet show play`
plays it: the motion clocked to the sound output's playback position. The
output is a JACK server on its dummy driver, started here, which consumes
samples at the real rate as a sound card does (jackd2); without jackd the host
clock stands in and the line says so. Printed: the largest difference between
the playback's time at a tick and the audio's position at that tick, over the
whole minute and in each 10 s of it (no growth means no drift). Target: < 10 ms.
"""

from __future__ import annotations

import argparse
import atexit
import os
import shutil
import subprocess
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

SERVER = f"puppet-bench-{os.getpid()}"
os.environ.setdefault("JACK_DEFAULT_SERVER", SERVER)  # before PortAudio starts

import soundfile  # noqa: E402

import puppet  # noqa: E402
from puppet.app.show_cli import play_once  # noqa: E402
from puppet.control.controller import Controller  # noqa: E402
from puppet.control.wiring import open_chain  # noqa: E402
from puppet.performance.keyframes import KeyframeStore  # noqa: E402
from puppet.performance.playback import trajectory_of  # noqa: E402
from puppet.performance.show import load_show  # noqa: E402
from puppet.performance.show_render import ShowRenderer  # noqa: E402

KEYFRAMES = ("wave_up", "wave_out", "wave_in", "wave_out", "rest")


def voice(path: Path, seconds: float, rate: int = 16_000) -> None:
    """Syllable-like bursts of a buzz, 0.2-0.4 s each, all through the clip."""
    rng = np.random.default_rng(3)
    t = np.arange(int(seconds * rate)) / rate
    loud = np.zeros_like(t)
    at = 0.3
    while at < seconds - 0.5:
        length = rng.uniform(0.2, 0.4)
        inside = (t >= at) & (t < at + length)
        loud[inside] = np.sin(np.pi * (t[inside] - at) / length)
        at += length + rng.uniform(0.1, 0.5)
    sound = 0.5 * loud * np.sign(np.sin(2 * np.pi * 140 * t)) * 0.5
    soundfile.write(path, sound.astype(np.float32), rate)


def show_file(folder: Path, seconds: float) -> Path:
    voice(folder / "voice.wav", seconds)
    lines = ['version = 1', 'puppet = "marionette"', 'audio = "voice.wav"', 'start = "rest"',
             "", "[lipsync]", 'joint = "jaw"', "closed = 0.0", "open = 0.4"]  # fmt: skip
    t, k = 1.5, 0
    while t < seconds - 0.5:
        lines += ["", "[[cue]]", f"time = {t:.1f}", f'keyframe = "{KEYFRAMES[k % 5]}"']
        t, k = t + 1.5, k + 1
    path = folder / "minute.show.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def jack() -> subprocess.Popen | None:
    if shutil.which("jackd") is None:
        return None
    server = subprocess.Popen(
        ["jackd", "--no-realtime", "-n", SERVER, "-d", "dummy", "-r", "48000", "-p", "256"],
        env=os.environ | {"JACK_NO_AUDIO_RESERVATION": "1"},
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    time.sleep(1.0)
    if server.poll() is not None:
        return None
    # stopped after PortAudio lets go of it at exit (atexit runs the last registered first)
    atexit.register(lambda: (server.terminate(), server.wait(10)))
    return server


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="the show's length")
    args = parser.parse_args()
    server = jack()
    with tempfile.TemporaryDirectory() as folder:
        path = show_file(Path(folder), args.seconds)
        description = puppet.load("marionette")
        show = load_show(path)
        recording = ShowRenderer(show, description, KeyframeStore(description)).render()
        chain, _ = open_chain(description, "sim")
        controller = Controller(description, chain, realtime=True)
        trajectory = trajectory_of(recording, controller.layout, "marionette")
        samples: list[tuple[float, float]] = []
        controller.start()
        try:
            drift = play_once(controller, trajectory, show.track, threading.Event(),
                              samples=samples)  # fmt: skip
        finally:
            controller.stop(torque_off=True)
            chain.close()
    output = "a JACK server (dummy driver)" if server is not None else "no sound output: host clock"
    print(f"show of {args.seconds:.0f} s through {output}, {len(samples)} ticks measured")
    print("| audio time (s) | largest difference (ms) |\n|---|---|")
    audio = np.array(samples)
    for start in np.arange(0.0, args.seconds, 10.0):
        inside = (audio[:, 0] >= start) & (audio[:, 0] < start + 10.0)
        if inside.any():
            worst = 1000 * np.max(np.abs(audio[inside, 1]))
            print(f"| {start:.0f}-{start + 10:.0f} | {worst:.1f} |")
    print(f"| all | {1000 * drift:.1f} |")


if __name__ == "__main__":
    main()
