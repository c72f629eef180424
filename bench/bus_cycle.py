"""CPU cost of hw's write_angles + read_angles against the bare SDK group calls.

    python bench/bus_cycle.py [--cycles 300] [--repeats 15]

For N = 6, 12 and 24 XL330 servos on the in-process simulated bus (1 Mbps,
virtual clock), it prints the median CPU time per cycle of
`ServoChain.write_angles` + `ServoChain.read_angles` next to dynamixel-sdk's own
`GroupSyncWrite.txPacket` + `GroupSyncRead.fastSyncRead` doing the same on the
same bus and port, interleaved, their ratio (issue 13: target <= 1.2, goal 1.1),
and the 1 Mbps wire time of the cycle's bytes (measured on the virtual clock;
Return Delay 0, as connect() sets).
"""

from __future__ import annotations

import argparse

import dynamixel_sdk as dxl
import numpy as np
from cpu_timing import interleaved_medians

import hw
import sim

GOAL, PRESENT = 116, 132


def cycles(n: int):
    """hw's cycle and the bare SDK's, both on one simulated bus (the servos connected
    by hw: Return Delay 0, Bus Watchdog armed, torque on) and on one port, writing
    the same goal ticks and reading the same item. Returns (bus, hw cycle, SDK cycle)."""
    bus = sim.SimBus([sim.SimServo(i) for i in range(1, n + 1)])
    specs = [hw.ServoSpec(f"j{i}", i, "XL330-M288") for i in range(1, n + 1)]
    chain = hw.ServoChain(hw.Bus(bus.port_handler()), specs, clock=bus.now)
    chain.connect()
    chain.torque(True)
    target = np.full(n, 0.1)
    chain.write_angles(target)
    ticks = [bus.servo(i).read(GOAL, 4) for i in range(1, n + 1)]

    def ours() -> None:
        chain.write_angles(target)
        chain.read_angles()
        bus.advance(0.01)

    port = chain.bus.port
    handler = dxl.PacketHandler(2.0)
    write = dxl.GroupSyncWrite(port, handler, GOAL, 4)
    read = dxl.GroupSyncRead(port, handler, PRESENT, 4)
    for i, tick in zip(range(1, n + 1), ticks, strict=True):
        write.addParam(i, list(tick.to_bytes(4, "little")))
        read.addParam(i)

    def bare() -> None:
        write.txPacket()
        if read.fastSyncRead() != dxl.COMM_SUCCESS:
            raise RuntimeError("fast sync read failed")
        [read.getData(i, PRESENT, 4) for i in range(1, n + 1)]
        bus.advance(0.01)

    return bus, ours, bare


def wire_time(bus: sim.SimBus, cycle) -> float:
    start = bus.now()
    cycle()
    return bus.now() - start - 0.01


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    print("N   hw ms   bare SDK ms  ratio  wire @1Mbps ms")
    for n in (6, 12, 24):
        bus, ours, bare = cycles(n)
        wire = wire_time(bus, ours)
        mine, sdk = interleaved_medians(ours, bare, args.cycles, args.repeats)
        print(f"{n:<3} {mine * 1e3:6.3f}  {sdk * 1e3:11.3f}  {mine / sdk:5.2f}  {wire * 1e3:14.2f}")


if __name__ == "__main__":
    main()
