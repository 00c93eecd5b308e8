"""xl430_peer.py: a minimal XL430-W250 on the bus side of the QEMU tests, written from the
e-manual (docs/protocol.md sections 1-3) independently of the C codec, so the firmware's packets are
checked by a second implementation: CRC-16/BUYPASS and byte stuffing (tests/pylib/dxlwire.py),
PING/READ/WRITE, a 662-byte
control table with the write rules the firmware's bring-up meets (EEPROM locked while torque is
on, position limits, read-only items), and a traffic log of every instruction in order.

Not a model of the motor: Present Position follows the last Goal Position at once (so the
expected telemetry is known exactly). Fault injection for the tests:
  model=N         report model number N
  corrupt_every=N corrupt the CRC of every Nth reply after bring-up (torque on)
  alert_after=N   after N goal writes: Hardware Error Status = overload (0x20), torque off
                  (as the Shutdown register makes a real servo do), alert bit on every reply
  vanish_after=N  after N goal writes, never answer again
"""
import os
import socket
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "pylib"))
from dxlwire import crc16, stuff, unstuff  # noqa: E402,F401 (fw_e2e.py uses them from here)

PING, READ, WRITE, STATUS = 0x01, 0x02, 0x03, 0x55
ERR_ACCESS, ERR_LENGTH, ERR_LIMIT, ERR_RANGE, ERR_CRC = 0x07, 0x05, 0x06, 0x04, 0x03

# (addr, size, writable, eeprom) for the items the firmware touches; the rest reads as 0 and
# is not writable.
ITEMS = {
    0: (2, False, True), 6: (1, False, True), 7: (1, True, True), 8: (1, True, True),
    9: (1, True, True), 10: (1, True, True), 11: (1, True, True), 48: (4, True, True),
    52: (4, True, True), 64: (1, True, False), 65: (1, True, False), 68: (1, True, False),
    70: (1, False, False), 108: (4, True, False), 112: (4, True, False), 116: (4, True, False),
    126: (2, False, False), 128: (4, False, False), 132: (4, False, False),
}


class Peer(threading.Thread):
    def __init__(self, sock_path, deadline, faults=None, servo_id=1):
        super().__init__(daemon=True)
        self.faults = faults or {}
        self.id = servo_id
        self.t = bytearray(662)
        self._set(0, 2, int(self.faults.get("model", 1060)))
        self._set(6, 1, 46)
        self._set(7, 1, servo_id)
        self._set(8, 1, 1)
        self._set(9, 1, 250)
        self._set(11, 1, 3)
        self._set(48, 4, 4095)
        self._set(52, 4, 0)
        self._set(68, 1, 2)
        self._set(132, 4, 2048)
        self._set(116, 4, 2048)
        # (time, inst, addr, value or length, error, retry) for every instruction to us; retry:
        # byte-identical to the instruction just before it (the controller's bus layer sent it
        # again after a lost or corrupt reply), as opposed to a new one
        self.log = []
        self.last_pkt = None
        self.retry = False
        self.alert_index = None  # log index of the goal write that raised the alert
        self.replies = []  # (time, inst, params) of every reply sent
        self.goal_writes = 0
        self.replies_after_bringup = 0
        self.vanished = False
        self.crc_rejects = 0  # instruction packets with a bad CRC
        self.lock = threading.Lock()
        self.sock = None
        self.sock_path = sock_path
        self.deadline = deadline

    def _get(self, addr, size, signed=False):
        return int.from_bytes(self.t[addr:addr + size], "little", signed=signed)

    def _set(self, addr, size, value):
        self.t[addr:addr + size] = (value & ((1 << (8 * size)) - 1)).to_bytes(size, "little")

    def connect(self):
        while True:
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            try:
                s.connect(self.sock_path)
                self.sock = s
                return
            except OSError:
                s.close()
                if time.monotonic() > self.deadline:
                    raise
                time.sleep(0.02)

    # -- replies --
    def _status(self, err, params=b""):
        if self.vanished:
            return
        if self._get(70, 1):
            err |= 0x80
        body = stuff(bytes([STATUS, err]) + params)
        head = bytes([0xFF, 0xFF, 0xFD, 0x00, self.id]) + (len(body) + 2).to_bytes(2, "little")
        pkt = head + body
        crc = crc16(pkt)
        if self._get(64, 1) or self.goal_writes:
            self.replies_after_bringup += 1
            n = int(self.faults.get("corrupt_every", 0))
            if n and self.replies_after_bringup % n == 0:
                crc ^= 0x5A5A
        self.replies.append((time.monotonic(), err, params))
        self.sock.sendall(pkt + crc.to_bytes(2, "little"))

    # -- instructions --
    def _write(self, addr, data):
        size_item = ITEMS.get(addr)
        if not size_item or not size_item[1]:
            return ERR_ACCESS
        size, _, eeprom = size_item
        if len(data) != size:
            return ERR_LENGTH
        if eeprom and self._get(64, 1):
            return ERR_ACCESS  # EEPROM locked while torque is on
        value = int.from_bytes(data, "little", signed=(addr == 116))
        if addr == 116:
            lo, hi = self._get(52, 4), self._get(48, 4)
            if not lo <= value <= hi:
                return ERR_LIMIT
        if addr == 64 and value not in (0, 1):
            return ERR_RANGE
        if addr == 11 and value not in (1, 3, 4, 16):
            return ERR_RANGE
        self._set(addr, size, value)
        if addr == 116:
            self._set(132, 4, value)  # the plant: position follows the goal at once
            if self.retry:
                return 0
            self.goal_writes += 1
            if self.goal_writes == int(self.faults.get("alert_after", 0)):
                self._set(70, 1, 0x20)  # overload: Shutdown turns torque off
                self._set(64, 1, 0)
                self.alert_index = len(self.log)
            if self.goal_writes == int(self.faults.get("vanish_after", 0)):
                self.vanished = True
        return 0

    def _handle(self, inst, params):
        now = time.monotonic()
        if inst == PING:
            self.log.append((now, "ping", None, None, 0, self.retry))
            self._status(0, self.t[0:2] + self.t[6:7])
        elif inst == READ and len(params) == 4:
            addr = int.from_bytes(params[0:2], "little")
            n = int.from_bytes(params[2:4], "little")
            if addr + n > len(self.t) or n == 0:
                self.log.append((now, "read", addr, n, ERR_ACCESS, self.retry))
                self._status(ERR_ACCESS)
            else:
                self.log.append((now, "read", addr, n, 0, self.retry))
                self._status(0, bytes(self.t[addr:addr + n]))
        elif inst == WRITE and len(params) >= 3:
            addr = int.from_bytes(params[0:2], "little")
            data = params[2:]
            err = self._write(addr, data)
            value = int.from_bytes(data, "little", signed=True)
            self.log.append((now, "write", addr, value, err, self.retry))
            self._status(err)
        else:
            self.log.append((now, f"inst{inst:#x}", None, None, 0x02, self.retry))
            self._status(0x02)

    def run(self):
        buf = bytearray()
        try:
            while True:
                data = self.sock.recv(4096)
                if not data:
                    return
                buf += data
                while True:
                    i = buf.find(b"\xff\xff\xfd\x00")
                    if i < 0:
                        del buf[:max(0, len(buf) - 3)]
                        break
                    del buf[:i]
                    if len(buf) < 7:
                        break
                    length = int.from_bytes(buf[5:7], "little")
                    if len(buf) < 7 + length:
                        break
                    pkt = bytes(buf[:7 + length])
                    del buf[:7 + length]
                    with self.lock:
                        if crc16(pkt[:-2]) != int.from_bytes(pkt[-2:], "little"):
                            self.crc_rejects += 1
                            if pkt[4] == self.id:
                                self._status(ERR_CRC)
                            continue
                        if pkt[4] != self.id:
                            continue
                        self.retry = pkt == self.last_pkt
                        self.last_pkt = pkt
                        body = unstuff(pkt[7:-2])
                        self._handle(body[0], body[1:])
        except OSError:
            return

    def snapshot(self):
        with self.lock:
            return list(self.log), bytes(self.t)
