"""CPU cost of hw's write_angles + read_angles against the bare SDK group calls.

    python bench/bus_cycle.py [--cycles 300] [--repeats 15]

For N = 6, 12 and 24 XL330 servos on the in-process simulated bus (1 Mbps,
virtual clock), it prints the median CPU time per cycle of
`ServoChain.write_angles` + `ServoChain.read_angles` next to dynamixel-sdk's own
`GroupSyncWrite.txPacket` + `GroupSyncRead.fastSyncRead` doing the same on the
same bus, their ratio (target <= 1.5, goal 1.2), and the 1 Mbps wire time of
the cycle's bytes (measured on the virtual clock; Return Delay 0, as connect() sets).
"""

from __future__ import annotations

import argparse

import dynamixel_sdk as dxl
import numpy as np
from cpu_timing import interleaved_medians

import hw
import sim


def chain_cycle(n: int):
    bus = sim.SimBus([sim.SimServo(i) for i in range(1, n + 1)])
    specs = [hw.ServoSpec(f"j{i}", i, "XL330-M288") for i in range(1, n + 1)]
    chain = hw.ServoChain(hw.Bus(bus.port_handler()), specs, clock=bus.now)
    chain.connect()
    chain.torque(True)
    target = np.full(n, 0.1)

    def cycle() -> None:
        chain.write_angles(target)
        chain.read_angles()
        bus.advance(0.01)

    return bus, cycle


def sdk_cycle(n: int):
    bus = sim.SimBus([sim.SimServo(i, return_delay_time=0) for i in range(1, n + 1)])
    port = bus.port_handler()
    port.openPort()
    handler = dxl.PacketHandler(2.0)
    write = dxl.GroupSyncWrite(port, handler, 116, 4)
    read = dxl.GroupSyncRead(port, handler, 132, 4)
    for i in range(1, n + 1):
        handler.write1ByteTxRx(port, i, 64, 1)
        write.addParam(i, list((2100).to_bytes(4, "little")))
        read.addParam(i)

    def cycle() -> None:
        write.txPacket()
        if read.fastSyncRead() != dxl.COMM_SUCCESS:
            raise RuntimeError("fast sync read failed")
        [read.getData(i, 132, 4) for i in range(1, n + 1)]
        bus.advance(0.01)

    return bus, cycle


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
        bus, ours = chain_cycle(n)
        _, bare = sdk_cycle(n)
        wire = wire_time(bus, ours)
        mine, sdk = interleaved_medians(ours, bare, args.cycles, args.repeats)
        print(f"{n:<3} {mine * 1e3:6.3f}  {sdk * 1e3:11.3f}  {mine / sdk:5.2f}  {wire * 1e3:14.2f}")


if __name__ == "__main__":
    main()
