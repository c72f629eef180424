"""The simulator served on a pty never stalls for as long as a client's packet timeout:
a real servo answers on time whatever its host process is doing."""

from __future__ import annotations

import gc
import threading

import dynamixel_sdk as dxl

import sim

OK = dxl.COMM_SUCCESS


def test_the_serving_thread_never_stalls_near_a_packet_timeout():
    """Hundreds of sync reads while the process holds as many objects as numba and the
    UI libraries leave (ballast) and full collections run meanwhile: the serving
    thread's longest pass stays far below the SDK's sync-read timeout (about 35 ms)."""
    ballast = [(k, [k]) for k in range(600_000)]  # alive before serving, as imports are
    bus = sim.SimBus([sim.SimServo(i) for i in range(1, 13)], clock="real")
    collecting = threading.Event()

    def collect() -> None:  # full collections, as a busy host process has them
        while not collecting.wait(0.05):
            gc.collect()

    try:
        with bus.serve_pty() as path:
            port = dxl.PortHandler(path)
            assert port.openPort() and port.setBaudRate(1_000_000)
            ph = dxl.PacketHandler(2.0)
            group = dxl.GroupSyncRead(port, ph, 132, 4)
            for i in range(1, 13):
                group.addParam(i)
            collector = threading.Thread(target=collect, daemon=True)
            collector.start()
            failed = sum(group.txRxPacket() != OK for _ in range(800))
            collecting.set()
            collector.join()
            port.closePort()
    finally:
        gc.unfreeze()
    assert len(ballast) == 600_000
    assert failed == 0
    stalled = bus.serving_stall * 1e3
    assert stalled < 25, f"the serving thread stalled {stalled:.1f} ms"  # a timeout is 35 ms
