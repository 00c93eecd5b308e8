"""dxlwire.py: the Protocol 2.0 wire primitives of the Python test peers and clients
(tests/firmware/xl430_peer.py, tests/servo/test_mock_pty.py), written from the e-manual
(docs/protocol.md section 1) and sharing nothing with the C codec, so the C side is checked by a
second implementation: CRC-16/BUYPASS (polynomial 0x8005, initial value 0, no reflection) and
the byte stuffing of FF FF FD in a packet's body. Standard library only."""


def _crc_table():
    table = []
    for i in range(256):
        crc = i << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) if crc & 0x8000 else (crc << 1)
        table.append(crc & 0xFFFF)
    return table


_CRC = _crc_table()


def crc16(data):
    """CRC-16/BUYPASS of data (bytes), as the packet's last two bytes carry it (little end)."""
    crc = 0
    for b in data:
        crc = ((crc << 8) ^ _CRC[((crc >> 8) ^ b) & 0xFF]) & 0xFFFF
    return crc


def stuff(body):
    """body with an FD inserted after every FF FF FD (instruction onwards)."""
    out = bytearray()
    for b in body:
        out.append(b)
        if len(out) >= 3 and out[-3:] == b"\xff\xff\xfd":
            out.append(0xFD)
    return bytes(out)


def unstuff(body):
    """The inverse of stuff: drop the FD that follows each FF FF FD."""
    out = bytearray()
    i = 0
    while i < len(body):
        out.append(body[i])
        if len(out) >= 3 and out[-3:] == b"\xff\xff\xfd" and i + 1 < len(body) and body[i + 1] == 0xFD:
            i += 1  # drop the stuffed FD
        i += 1
    return bytes(out)
