"""Fixtures for the simulator tests: every test talks to it through dynamixel_sdk."""

from __future__ import annotations

import dynamixel_sdk as dxl
import pytest

import sim

X_MODELS = ("XL330-M288", "XL430-W250", "XM430-W350", "XC330-M288")
P1_MODELS = ("AX-12A", "MX-28")
OK = dxl.COMM_SUCCESS


def open_port(bus: sim.SimBus, baudrate: int = 1_000_000) -> dxl.PortHandler:
    port = bus.port_handler()
    assert port.openPort()
    assert port.setBaudRate(baudrate)
    return port


@pytest.fixture
def ph2() -> dxl.Protocol2PacketHandler:
    return dxl.PacketHandler(2.0)


@pytest.fixture
def ph1() -> dxl.Protocol1PacketHandler:
    return dxl.PacketHandler(1.0)


def signed(value: int, bits: int = 32) -> int:
    return value - (1 << bits) if value >= 1 << (bits - 1) else value
