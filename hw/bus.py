"""The SDK wrapper: one port, one protocol, and the workarounds for dynamixel-sdk 4.1.0.

- Transmit: `Protocol2PacketHandler.txPacket` drops the result of byte
  stuffing, so a body containing FF FF FD went out unstuffed; our handler keeps it.
- Group reads: the SDK's `GroupSyncRead` stops at the first servo that does not
  answer and then reports every ID unavailable, and it drops each servo's ERR
  byte. `sync_read` sends the SDK's instruction but receives the status packets
  itself: every servo that answers is kept, with its ERR byte (the Alert bit),
  and the whole read waits for at most one timeout.
- A CRC-error status has no data; the SDK's `readNByteTxRx` would index it anyway.
- Protocol 1.0 has no sync read: `read_many` reads one by one, or bulk-reads an MX.
- Values come back unsigned: `Status.value(signed=True)` converts.
- Reply timeouts: the SDK waits 2 x LATENCY_TIMER (16 ms) + 2 ms past the bytes for
  every reply, 34 ms for each lost packet. Each port here gets a timeout from what
  the wire needs instead: the bytes at the baud rate; 0.6 ms a reply (0.05 ms once a
  chain has set every Return Delay Time to 0); twice the adapter's latency (see
  adapter_latency_ms). A Linux FTDI adapter whose latency timer is above 1 ms is
  warned about.
- Waiting: the SDK reads its port with timeout 0 in a loop; a device path opens a
  hw.port.WaitingPortHandler, whose empty reads wait in select() instead of spinning.

Every public method takes the bus lock, so another thread (an emergency stop)
can interleave whole transactions, never bytes.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import termios
import threading
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path

import dynamixel_sdk as dxl
import serial

from .errors import BusError
from .models import BY_NUMBER, MODELS, Item, ServoModel, model_name
from .port import PortInUse, WaitingPortHandler
from .protocol import Protocol, protocol_for
from .status import Status

SYSFS_USB_SERIAL = Path("/sys/bus/usb-serial/devices")
PORT_ERRORS = (serial.SerialException, OSError, termios.error)  # a port that went away
REPLY_DELAY_MS = 0.6  # the longest Return Delay Time (254 x 2 us), for each reply
SET_REPLY_DELAY_MS = 0.05  # once every servo's Return Delay Time is 0
UNKNOWN_LATENCY_MS = 16.0  # a USB adapter's latency timer when Linux does not say
PTY_LATENCY_MS = 8.0  # a program at the far end of a pty (`puppet sim`) is scheduled too
BROADCAST = dxl.BROADCAST_ID


class _Transaction:
    """Bus._transaction as a plain context manager: it runs twice a control cycle,
    and a generator-based one costs several microseconds more."""

    __slots__ = ("bus",)

    def __init__(self, bus: Bus) -> None:
        self.bus = bus

    def __enter__(self) -> None:
        self.bus.lock.acquire()

    def __exit__(self, kind: type | None, error: BaseException | None, trace: object) -> None:
        bus = self.bus
        try:
            if kind is not None and issubclass(kind, PORT_ERRORS):
                if bus.port is not None:
                    bus.port.is_using = False  # the SDK set it and never got to clear it
                raise BusError(
                    f"{bus.name} failed: {error} (is the adapter still plugged in?)"
                ) from None
        finally:
            bus.lock.release()


def latency_timer_ms(device: str) -> int | None:
    """The FTDI latency timer (ms) of a USB serial device path, or None if it has none."""
    name = os.path.basename(os.path.realpath(device))
    try:
        return int((SYSFS_USB_SERIAL / name / "latency_timer").read_text().strip())
    except (OSError, ValueError):
        return None


def adapter_latency_ms(device: str) -> float:
    """How late an adapter may hand a reply over (ms): its USB latency timer
    (UNKNOWN_LATENCY_MS for a USB adapter that does not say), PTY_LATENCY_MS for a
    pseudo-terminal, 1 ms for anything else (an in-process port, a native UART)."""
    timer = latency_timer_ms(device)
    if timer is not None:
        return float(max(timer, 1))
    real = os.path.realpath(device)
    if "/dev/ttyUSB" in real or "/dev/ttyACM" in real:
        return UNKNOWN_LATENCY_MS
    if real.startswith("/dev/pts/"):
        return PTY_LATENCY_MS
    return 1.0


def _check_latency(device: str) -> None:
    timer = latency_timer_ms(device)
    if timer is None:
        return
    if timer > 1:
        path = SYSFS_USB_SERIAL / os.path.basename(os.path.realpath(device)) / "latency_timer"
        warnings.warn(
            f"{device}: the USB latency timer is {timer} ms, so every reply waits that long; "
            f"set it to 1 ms with: echo 1 | sudo tee {path}",
            stacklevel=3,
        )


def not_a_serial_port(device: str) -> BusError | None:
    """A BusError when `device` exists but is no serial port (a regular file, a
    folder, /dev/null), else None."""
    try:
        mode = os.stat(device).st_mode
    except OSError:
        return None
    if stat.S_ISCHR(mode) and os.path.realpath(device) not in ("/dev/null", "/dev/zero"):
        return None
    what = "a folder" if stat.S_ISDIR(mode) else "a file" if stat.S_ISREG(mode) else "a device"
    return BusError(f"{device} is not a serial port (it is {what}); give the adapter's device")


def _model(name: str) -> ServoModel:
    if name not in MODELS:
        raise BusError(f"unknown servo model {name!r} (hw knows {', '.join(sorted(MODELS))})")
    return MODELS[name]


def open_error(device: str, error: Exception) -> BusError:
    code = getattr(error, "errno", None)
    text = str(error)
    wrong = not_a_serial_port(device)
    if wrong is not None:
        return wrong
    if "Inappropriate ioctl" in text:
        return BusError(f"{device} is not a serial port (it does not take serial settings)")
    if code == errno.EACCES or "Permission denied" in text:
        return BusError(
            f"no permission to open {device}: add yourself to the 'dialout' group "
            "(sudo usermod -aG dialout $USER) and log in again"
        )
    if isinstance(error, PortInUse):
        return BusError(f"cannot open {device}: {error.strerror}")
    if code == errno.ENOENT or "No such file" in text or "could not open port" in text:
        return BusError(f"cannot open {device}: no such port (is the adapter plugged in?)")
    return BusError(f"cannot open {device}: {text}")


class Bus:
    """One serial port speaking one protocol: a device path or a dynamixel_sdk.PortHandler."""

    def __init__(
        self,
        port: str | dxl.PortHandler,
        *,
        baudrate: int = 1_000_000,
        protocol: float | Protocol = 2.0,
        models: Mapping[int, ServoModel | str] | None = None,
    ) -> None:
        if not isinstance(baudrate, int) or baudrate <= 0:
            raise BusError(f"baud rate {baudrate!r} is not a positive integer")
        self.baudrate = baudrate
        self.protocol: Protocol = protocol_for(protocol)
        # the model of each ID, for items by name: given, or learnt by a ping at first use
        self.models: dict[int, ServoModel] = {}
        for id_, model in (models or {}).items():
            self.models[id_] = model if isinstance(model, ServoModel) else _model(model)
        self.lock = threading.RLock()
        if isinstance(port, dxl.PortHandler):
            self.port, self.name = port, port.getPortName()
        elif isinstance(port, str) and port:
            self.port, self.name = None, port
        else:
            raise BusError(f"port {port!r} is neither a device path nor a PortHandler")
        self.handler = self.protocol.handler()
        self.garbled = False  # the last ping got an answer that was not a status packet
        # ms allowed for each servo's Return Delay Time: the longest until a chain has set
        # them all to 0 (ServoChain.connect), then a small margin.
        self.reply_delay_ms = REPLY_DELAY_MS

    def __str__(self) -> str:
        return f"{self.name} at {self.baudrate} bps, Protocol {self.protocol}"

    # ---- the port -------------------------------------------------------------------

    @property
    def is_open(self) -> bool:
        return self.port is not None and self.port.is_open

    def open(self) -> None:
        """Open the port at the bus's baud rate (idempotent); BusError naming the port."""
        with self.lock:
            if self.is_open:
                return
            if self.port is None:
                port = WaitingPortHandler(self.name)
                try:
                    port.openPort()
                except (serial.SerialException, OSError) as error:
                    raise open_error(self.name, error) from None
                self.port = port
                _check_latency(self.name)
            elif not self.port.is_open:
                self.port.openPort()
            self.set_baudrate(self.baudrate)
            self._short_timeouts(self.port)

    def _short_timeouts(self, port: dxl.PortHandler) -> None:
        """Replace the port's packet timeout (ms) with one from the wire (module doc)."""
        latency = adapter_latency_ms(self.name)

        def set_packet_timeout(packet_length: int) -> None:
            replies = max(1, packet_length // 11)  # a status packet is at least 11 bytes
            port.packet_start_time = port.getCurrentTime()
            port.packet_timeout = (
                port.tx_time_per_byte * packet_length + self.reply_delay_ms * replies + 2 * latency
            )

        port.setPacketTimeout = set_packet_timeout

    def set_baudrate(self, baudrate: int) -> None:
        with self.lock:
            try:
                ok = self.port.setBaudRate(baudrate)
            except (serial.SerialException, OSError) as error:
                raise BusError(f"{self.name}: cannot set {baudrate} bps: {error}") from None
            if not ok:
                raise BusError(f"{self.name}: dynamixel-sdk cannot use {baudrate} bps")
            self.baudrate = baudrate

    def close(self) -> None:
        """Close the port once every byte written has left (the last may be torque off)."""
        with self.lock:
            if self.is_open:
                # closing anyway if the flush fails: the adapter may be gone
                with contextlib.suppress(*PORT_ERRORS, AttributeError):
                    self.port.ser.flush()
                with contextlib.suppress(*PORT_ERRORS):
                    self.port.closePort()

    def _transaction(self) -> _Transaction:
        """Hold the bus lock for one transaction; a port that fails under it (an adapter
        pulled out, a pty closed) becomes a BusError naming the port."""
        return _Transaction(self)

    def _port(self) -> dxl.PortHandler:
        if not self.is_open:
            raise BusError(f"{self.name} is not open")
        return self.port

    # ---- single-servo transactions ----------------------------------------------------

    def ping(self, id: int, attempts: int = 1) -> int | None:
        """The model number of the servo at `id`, or None if nobody answers."""
        for _ in range(attempts):
            with self._transaction():
                number = self._ping_once(id)
            if number is not None:
                return number
        return None

    def _ping_once(self, id: int) -> int | None:
        """The SDK's ping reads the model number out of any status packet, even a
        CRC-error one without parameters; this one checks the length first.
        `garbled` tells afterwards whether an answer came that was not a status packet
        (a CRC or checksum error: noise, or two servos answering to one ID)."""
        number, self.garbled = self.protocol.ping(self.handler, self._port(), id)
        return number

    def read_at(self, id: int, address: int, size: int, attempts: int = 1) -> Status | None:
        """One read instruction (tried up to `attempts` times); None if the servo did not
        answer with `size` bytes."""
        for _ in range(attempts):
            with self._transaction():
                status = self._read_once(id, address, size)
            if status is not None:
                return status
        return None

    def _read_once(self, id: int, address: int, size: int) -> Status | None:
        """One read, checking that the status packet really carries `size` bytes: the
        SDK's readTxRx slices a CRC-error status (which has no data) into its CRC."""
        return self.protocol.read(self.handler, self._port(), id, address, size)

    def write_at(
        self, id: int, address: int, size: int, value: int, attempts: int = 1
    ) -> Status | None:
        """One write instruction (value masked to `size` bytes), tried up to `attempts`
        times while unanswered or answered with a CRC error; None if never answered."""
        payload = list((value & ((1 << (8 * size)) - 1)).to_bytes(size, "little"))
        status = None
        for _ in range(attempts):
            with self._transaction():
                result, error = self.handler.writeTxRx(self._port(), id, address, size, payload)
            status = Status(error, b"") if result == dxl.COMM_SUCCESS else None
            if status is not None and not self._crc_error(status):
                return status
        return status

    def _crc_error(self, status: Status) -> bool:
        return self.protocol.crc_error(status.error)

    def factory_reset(self, id: int, option: int = 0xFF) -> Status | None:
        """The Factory Reset instruction: option 0xFF resets every item, 0x01 all but the
        ID, 0x02 all but the ID and Baud Rate (Protocol 2.0; 1.0 has no option and
        resets everything)."""
        with self._transaction():
            result, error = self.protocol.factory_reset(self.handler, self._port(), id, option)
            return Status(error, b"") if result == dxl.COMM_SUCCESS else None

    def reboot(self, id: int) -> Status | None:
        with self._transaction():
            result, error = self.handler.reboot(self._port(), id)
            return Status(error, b"") if result == dxl.COMM_SUCCESS else None

    # ---- items by name ----------------------------------------------------------------

    def model(self, id: int) -> ServoModel:
        """The model of the servo at `id`: as given to the Bus, else learnt by a ping
        and kept; BusError if none answers or hw does not know its table."""
        model = self.models.get(id)
        if model is None:
            number = self.ping(id, attempts=3)
            if number is None:
                raise BusError(f"no servo answers at ID {id} on {self}")
            model = BY_NUMBER.get(number)
            if model is None:
                raise BusError(f"ID {id} is a {model_name(number)}, whose table hw does not know")
            self.models[id] = model
        return model

    def _placed(self, name: str, ids: Iterable[int]) -> dict[Item, list[int]]:
        """The IDs grouped by where their tables place item `name`."""
        groups: dict[Item, list[int]] = {}
        for id_ in ids:
            model = self.model(id_)
            item = model.items.get(name)
            if item is None:
                raise BusError(f"ID {id_} ({model.name}) has no item {name!r}")
            groups.setdefault(item, []).append(id_)
        return groups

    def read(self, item: str, ids: Iterable[int] | int, *, attempts: int = 3) -> dict[int, int]:
        """Item `item` (its e-Manual name, snake case) of each servo, raw and signed as
        its table says, by ID; a servo that does not answer is left out. One Sync Read
        for each group of servos whose tables place the item alike (Protocol 1.0: one
        Read each), repeated up to `attempts` times for the servos still unanswered."""
        wanted = [ids] if isinstance(ids, int) else list(ids)
        values: dict[int, int] = {}
        for spot, group in self._placed(item, wanted).items():
            for _ in range(attempts):
                lacking = [id_ for id_ in group if id_ not in values]
                if not lacking:
                    break
                if len(lacking) == 1:  # a Read instruction: its status packet has the ERR byte
                    status = self.read_at(lacking[0], spot.address, spot.size)
                    got = {} if status is None else {lacking[0]: status}
                else:
                    got = self.sync_read(spot.address, spot.size, lacking)
                values.update((i, status.value(spot.signed)) for i, status in got.items())
        return {id_: values[id_] for id_ in wanted if id_ in values}

    def write(self, item: str, values: Mapping[int, int], *, attempts: int = 3) -> None:
        """Write item `item` (e-Manual name) of each servo: {ID: raw value}. Every value
        is checked against its item's access and range first, and nothing is sent if
        one fails (BusError naming the ID). One servo: a Write instruction, whose
        refusal or silence raises BusError; several: one Sync Write for each group."""
        groups = self._placed(item, values)
        for spot, group in groups.items():
            if not spot.writable:
                raise BusError(f"{item} is read-only (ID {group[0]})")
            low, high = spot.bounds
            for id_ in group:
                value = values[id_]
                if not isinstance(value, int) or not low <= value <= high:
                    raise BusError(f"ID {id_}: {item} = {value!r} is out of range {low}..{high}")
        if len(values) == 1:
            ((id_, value),) = values.items()
            spot = next(iter(groups))
            status = self.write_at(id_, spot.address, spot.size, value, attempts=attempts)
            if status is None:
                raise BusError(f"ID {id_} on {self} did not answer the write of {item} = {value}")
            refused = self.protocol.refusal(status.error)
            if refused:
                raise BusError(f"ID {id_} refused {item} = {value}: {refused}")
            if item == "id":  # the servo answers at its new ID from the next packet on
                self.models[value] = self.models.pop(id_)
            return
        for spot, group in groups.items():
            self.sync_write(spot.address, spot.size, {id_: values[id_] for id_ in group})

    # ---- group transactions -----------------------------------------------------------

    def sync_write(self, address: int, size: int, values: Mapping[int, int]) -> None:
        """One sync write (a broadcast: no status packets) of `values` by ID."""
        if not values:
            return
        mask = (1 << (8 * size)) - 1
        params: list[int] = []
        for id_, value in values.items():
            params.append(id_)
            params.extend((value & mask).to_bytes(size, "little"))
        with self._transaction():
            result = self.handler.syncWriteTxOnly(self._port(), address, size, params, len(params))
        if result != dxl.COMM_SUCCESS:
            raise BusError(f"{self.name}: sync write failed ({self.handler.getTxRxResult(result)})")

    def sync_write_time(self, size: int, count: int) -> float:
        """s that a sync write of `count` items of `size` bytes takes on the wire (10
        bits a byte: start, 8 data, stop)."""
        return (self.protocol.sync_overhead + count * (1 + size)) * 10.0 / self.baudrate

    def sync_read(
        self, address: int, size: int, ids: Iterable[int], *, fast: bool = False
    ) -> dict[int, Status]:
        """Sync (or fast sync) read; the status of every servo that answered."""
        wanted = list(ids)
        if not wanted:
            return {}
        if not self.protocol.sync_read:
            return self.read_many([(id_, address, size) for id_ in wanted])
        with self._transaction():
            port = self._port()
            result = self.handler.syncReadTx(port, address, size, wanted, len(wanted), fast)
            if result != dxl.COMM_SUCCESS:
                port.is_using = False
                return {}
            if fast:
                return self._receive_fast(port, size, wanted)
            return self._receive_each(port, size, set(wanted))

    def _receive_each(
        self, port: dxl.PortHandler, size: int, wanted: set[int]
    ) -> dict[int, Status]:
        got: dict[int, Status] = {}
        while len(got) < len(wanted):
            packet, result = self.handler.rxPacket(port, False)
            if result != dxl.COMM_SUCCESS:
                break
            answer = self.protocol.status_of(packet, size)
            if answer is not None and answer[0] in wanted:
                got[answer[0]] = answer[1]
        port.is_using = False
        return got

    def _receive_fast(
        self, port: dxl.PortHandler, size: int, wanted: list[int]
    ) -> dict[int, Status]:
        packet, result = self.handler.rxPacket(port, True)
        port.is_using = False
        if result != dxl.COMM_SUCCESS:
            return {}
        raw = bytes(packet)
        if b"\xff\xff\xfd\xfd" in raw:  # the SDK skips unstuffing for fast replies
            raw = bytes(self.handler.removeStuffing(packet))
        if len(raw) < 8 + len(wanted) * (size + 4):  # cut short (a late servo): none
            return {}
        got: dict[int, Status] = {}
        asked = set(wanted)  # (a list would cost n checks a servo)
        at = 8
        for _ in wanted:
            id_ = raw[at + 1]
            if id_ not in asked:
                return {}
            # tuple.__new__: a NamedTuple's own __new__ is a Python call, per servo a cycle
            got[id_] = tuple.__new__(Status, (raw[at], raw[at + 2 : at + 2 + size]))
            at += size + 4
        return got

    def read_many(self, requests: list[tuple[int, int, int]]) -> dict[int, Status]:
        """(id, address, size) reads one by one; the status of every servo that answered."""
        got: dict[int, Status] = {}
        for id_, address, size in requests:
            status = self.read_at(id_, address, size)
            if status is not None:
                got[id_] = status
        return got

    def bulk_read1(self, requests: list[tuple[int, int, int]]) -> dict[int, Status]:
        """Protocol 1.0 bulk read (MX only): one instruction, one status per servo."""
        params: list[int] = []
        for id_, address, size in requests:
            params += [size, id_, address]
        sizes = {id_: size for id_, _, size in requests}
        got: dict[int, Status] = {}
        with self._transaction():
            port = self._port()
            if self.handler.bulkReadTx(port, params, len(params)) != dxl.COMM_SUCCESS:
                port.is_using = False
                return got
            while len(got) < len(requests):
                packet, result = self.handler.rxPacket(port)
                if result != dxl.COMM_SUCCESS:
                    break
                answer = self.protocol.status_of(packet, sizes.get(packet[2], -1))
                if answer is not None:
                    got[answer[0]] = answer[1]
            port.is_using = False
        return got

    def broadcast_ping(self) -> dict[int, tuple[int, int]]:
        """Protocol 2.0: {id: (model number, firmware)} of everyone who answers."""
        with self._transaction():
            found, result = self.handler.broadcastPing(self._port())
        if result != dxl.COMM_SUCCESS:
            return {}
        return {id_: (number, firmware) for id_, (number, firmware) in found.items()}
