"""CPU cost of one sync write + one sync read through dynamixel-sdk on the simulated bus.

    python bench/sim_cycle.py [--cycles 300] [--repeats 15]

For N = 6, 12 and 24 XL330 servos (torque on, Return Delay 0, 1 Mbps,
virtual clock), whose goals change every cycle so that they move, it prints
the median CPU time of a write+read cycle on the SimBus, the same cycle with
the SDK alone (the status packets replayed from memory, so only the SDK's own
packet building, CRC and parsing is left), their ratio, and the wire time the
cycle would take on a real 1 Mbps bus (measured on the virtual clock).
Target (issue 13): ratio <= 2.0 for N = 12, goal 1.5.
"""

from __future__ import annotations

import argparse
import itertools
import math

import dynamixel_sdk as dxl
from cpu_timing import interleaved_medians

import sim

TORQUE_ENABLE, GOAL, PRESENT = 64, 116, 132


class ReplaySerial:
    """A serial port that answers every sync read with bytes recorded from the SimBus."""

    def __init__(self, reply: bytes) -> None:
        self.reply, self.buffer, self.is_open = reply, b"", True

    def write(self, data) -> int:
        if data[7] == 0x82:  # sync read
            self.buffer = self.reply
        return len(data)

    def read(self, size: int = 1) -> bytes:
        data, self.buffer = self.buffer[:size], self.buffer[size:]
        return data

    @property
    def in_waiting(self) -> int:
        return len(self.buffer)

    def reset_input_buffer(self) -> None:
        self.buffer = b""

    def close(self) -> None:
        self.is_open = False


class ReplayPortHandler(dxl.PortHandler):
    def __init__(self, reply: bytes) -> None:
        super().__init__("replay")
        self.reply = reply

    def setupPort(self, cflag_baud: int) -> bool:  # noqa: N802 (the SDK's name)
        self.ser, self.is_open = ReplaySerial(self.reply), True
        self.tx_time_per_byte = (1000.0 / self.baudrate) * 10.0
        return True


def groups(port: dxl.PortHandler, n: int):
    handler = dxl.PacketHandler(2.0)
    write = dxl.GroupSyncWrite(port, handler, GOAL, 4)
    read = dxl.GroupSyncRead(port, handler, PRESENT, 4)
    for id_ in range(1, n + 1):
        write.addParam(id_, list((2048 + id_).to_bytes(4, "little")))
        read.addParam(id_)
    return write, read


def cycle(port: dxl.PortHandler, n: int):
    """One sync write + one sync read through the SDK, as a function. The goals
    change every cycle (a sweep of +-400 ticks), so the servos move, as in teleop."""
    write, read = groups(port, n)
    goals = [
        [
            list((2048 + round(400 * math.sin(0.05 * k + id_))).to_bytes(4, "little"))
            for k in range(64)
        ]
        for id_ in range(1, n + 1)
    ]
    step = itertools.count()

    def run() -> None:
        k = next(step) % 64
        for id_ in range(1, n + 1):
            write.changeParam(id_, goals[id_ - 1][k])
        write.txPacket()
        if read.txRxPacket() != dxl.COMM_SUCCESS:
            raise RuntimeError("sync read failed")

    return run


def recorded_reply(bus: sim.SimBus, port: dxl.PortHandler, n: int) -> bytes:
    write, read = groups(port, n)
    write.txPacket()
    read.txPacket()
    bus.jump_to(bus.now() + 1.0)
    reply = port.readPort(1 << 16)
    port.is_using = False  # txPacket holds the port until a reception, done by hand here
    return reply


def moving_cycles(n: int):
    """The SimBus cycle and the SDK-alone cycle for n torque-on servos, and the
    cycle's wire time (s) on the virtual clock."""
    bus = sim.SimBus([sim.SimServo(i, return_delay_time=0) for i in range(1, n + 1)])
    port = bus.port_handler()
    port.openPort()
    handler = dxl.PacketHandler(2.0)
    for id_ in range(1, n + 1):
        handler.write1ByteTxRx(port, id_, TORQUE_ENABLE, 1)
    write, read = groups(port, n)
    start = bus.now()
    write.txPacket()
    read.txRxPacket()
    wire = bus.now() - start
    replay = ReplayPortHandler(recorded_reply(bus, port, n))
    replay.openPort()
    return cycle(port, n), cycle(replay, n), wire


def measure(n: int, cycles: int, repeats: int) -> dict[str, float]:
    ours, sdk, wire = moving_cycles(n)
    ours, sdk = interleaved_medians(ours, sdk, cycles, repeats)
    return {"sim": ours, "sdk": sdk, "wire": wire}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=300, help="cycles per sample")
    parser.add_argument("--repeats", type=int, default=15, help="samples per median")
    args = parser.parse_args()
    print("N   SimBus ms  SDK alone ms  ratio  wire @1Mbps ms")
    for n in (6, 12, 24):
        m = measure(n, args.cycles, args.repeats)
        print(
            f"{n:<3} {m['sim'] * 1e3:9.3f}  {m['sdk'] * 1e3:12.3f}  {m['sim'] / m['sdk']:5.2f}"
            f"  {m['wire'] * 1e3:14.2f}"
        )


if __name__ == "__main__":
    main()
