"""sim.protocol against the e-Manual's check values and dynamixel-sdk's own packets."""

import random

import pytest
from dynamixel_sdk import protocol2_packet_handler

from sim.protocol import (
    STATUS,
    Packet,
    ProtocolError,
    crc16,
    decode1,
    decode2,
    encode1,
    encode2,
    stuff,
    unstuff,
)

SDK2 = protocol2_packet_handler.Protocol2PacketHandler()


def test_ping_check_value():
    assert encode2(Packet(1, 0x01)) == bytes.fromhex("FF FF FD 00 01 03 00 01 19 4E")


@pytest.mark.parametrize(
    "frame",
    [
        "FF FF FD 00 01 07 00 55 00 06 04 26 65 5D",  # ping status: model 1030, firmware 38
        "FF FF FD 00 01 07 00 02 84 00 04 00 1D 15",  # read Present Position, 4 bytes
        "FF FF FD 00 01 09 00 03 74 00 00 02 00 00 CA 89",  # write Goal Position 512
    ],
)
def test_crc_of_the_e_manual_example_packets(frame):
    data = bytes.fromhex(frame)
    assert crc16(data[:-2]) == data[-2] | data[-1] << 8


def test_crc_matches_the_sdk_on_random_frames():
    rng = random.Random(5)
    for _ in range(200):
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 80)))
        assert crc16(data) == SDK2.updateCRC(0, list(data), len(data))


def test_crc_carried_on_from_a_prefix_matches_the_sdk_over_the_whole():
    """The fast sync read's per-servo CRCs go on from the CRC so far."""
    rng = random.Random(7)
    for _ in range(200):
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(2, 80)))
        cut = rng.randrange(1, len(data))
        whole = SDK2.updateCRC(0, list(data), len(data))
        assert crc16(data[cut:], crc16(data[:cut])) == whole


def test_stuffing_round_trip_and_length():
    params = bytes.fromhex("74 00 FF FF FD 00 FF FF FD")  # two headers inside the payload
    frame = encode2(Packet(3, 0x03, params))
    assert frame.count(b"\xff\xff\xfd\xfd") == 2
    assert frame[5] | frame[6] << 8 == len(params) + 2 + 3  # LEN counts the stuffed bytes
    assert decode2(frame) == Packet(3, 0x03, params)
    assert unstuff(stuff(params)) == params


def test_status_packet_round_trip():
    status = Packet(7, STATUS, bytes.fromhex("00 08 00 00"), error=0x80)
    assert decode2(encode2(status), status=True) == status
    status1 = Packet(7, STATUS, bytes.fromhex("00 02"), error=0x20)
    assert decode1(encode1(status1), status=True) == status1


def test_protocol1_checksum_matches_the_e_manual():
    # e-Manual example: ping to ID 1 is FF FF 01 02 01 FB.
    assert encode1(Packet(1, 0x01)) == bytes.fromhex("FF FF 01 02 01 FB")
    assert decode1(bytes.fromhex("FF FF 01 02 01 FB")) == Packet(1, 0x01)


@pytest.mark.parametrize(
    ("frame", "message"),
    [
        (bytes.fromhex("FF FF FD 00 01 03 00 01 19 4F"), "bad CRC"),
        (bytes.fromhex("FF FF FD 00 01 04 00 01 19 4E"), "length field"),
        (bytes.fromhex("FF FF 01"), "not a Protocol 2.0"),
    ],
)
def test_corrupt_protocol2_frames_are_refused(frame, message):
    with pytest.raises(ProtocolError, match=message):
        decode2(frame)


def test_corrupt_protocol1_frame_is_refused():
    with pytest.raises(ProtocolError, match="bad checksum"):
        decode1(bytes.fromhex("FF FF 01 02 01 FA"))
