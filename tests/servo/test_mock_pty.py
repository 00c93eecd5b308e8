#!/usr/bin/env python3
"""test_mock_pty.py: `cilium mock` seen by an outside client through a pty and unix sockets.

The client here shares nothing with the C codec: its own CRC-16/BUYPASS (checked against the
e-manual's ping vector) and byte stuffing (tests/pylib/dxlwire.py, shared with the firmware
tests' Python servo) and status parsing, written from docs/protocol.md section 1. Standard
library only. Usage: test_mock_pty.py PATH/TO/cilium. Prints "N passed, N failed".
"""
import os
import select
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import termios
import time
import fcntl

CILIUM = sys.argv[1]
passed = 0
failed = 0


def check(cond, what):
    global passed, failed
    if cond:
        passed += 1
    else:
        failed += 1
        print("FAILED:", what, file=sys.stderr)


# ---- Protocol 2.0, client side ----
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "pylib"))
from dxlwire import crc16, stuff, unstuff  # noqa: E402


def packet(dxl_id, inst, params=b""):
    body = stuff(bytes([inst]) + params)
    p = bytes([0xFF, 0xFF, 0xFD, 0x00, dxl_id]) + struct.pack("<H", len(body) + 2) + body
    c = crc16(p)
    return p + struct.pack("<H", c)


class Port:
    def __init__(self, path):
        self.path = path
        self.open()

    def open(self):
        self.fd = os.open(self.path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        self.set_baud(termios.B57600)
        self.buf = b""

    def set_baud(self, speed):
        # The DynamixelSDK's settings (docs/protocol.md section 5.1): raw, 8N1, CLOCAL|CREAD.
        t = termios.tcgetattr(self.fd)
        t[0] = termios.IGNPAR
        t[1] = 0
        t[2] = speed | termios.CS8 | termios.CLOCAL | termios.CREAD
        t[3] = 0
        t[4] = t[5] = speed
        t[6][termios.VMIN] = 0
        t[6][termios.VTIME] = 0
        termios.tcflush(self.fd, termios.TCIFLUSH)
        termios.tcsetattr(self.fd, termios.TCSANOW, t)

    def close(self):
        os.close(self.fd)

    def send(self, data):
        termios.tcflush(self.fd, termios.TCIFLUSH)
        self.buf = b""
        os.write(self.fd, data)

    def read_for(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            r, _, _ = select.select([self.fd], [], [], max(0.0, end - time.monotonic()))
            if r:
                try:
                    self.buf += os.read(self.fd, 4096)
                except OSError:
                    break
        b, self.buf = self.buf, b""
        return b

    def status(self, timeout=0.5):
        """One status packet: (id, err, params), or None on timeout."""
        end = time.monotonic() + timeout
        while True:
            i = self.buf.find(b"\xff\xff\xfd\x00")
            if i >= 0 and len(self.buf) >= i + 7:
                n = self.buf[i + 5] | self.buf[i + 6] << 8
                if len(self.buf) >= i + 7 + n:
                    p = self.buf[i:i + 7 + n]
                    self.buf = self.buf[i + 7 + n:]
                    if crc16(p[:-2]) != (p[-2] | p[-1] << 8):
                        return ("crc", p)
                    if p[7] != 0x55:
                        continue  # an echo of our own instruction
                    body = unstuff(p[8:-2])
                    return (p[4], body[0], body[1:])
            left = end - time.monotonic()
            if left <= 0:
                return None
            r, _, _ = select.select([self.fd], [], [], left)
            if r:
                self.buf += os.read(self.fd, 4096)

    def txn(self, dxl_id, inst, params=b"", timeout=0.5):
        self.send(packet(dxl_id, inst, params))
        return self.status(timeout)

    def read(self, dxl_id, addr, n):
        return self.txn(dxl_id, 0x02, struct.pack("<HH", addr, n))

    def write(self, dxl_id, addr, data):
        return self.txn(dxl_id, 0x03, struct.pack("<H", addr) + data)


def start_mock(*args):
    p = subprocess.Popen([CILIUM, "mock"] + list(args), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    path = p.stdout.readline().strip()
    return p, path


def stop_mock(p):
    p.send_signal(signal.SIGTERM)
    try:
        rc = p.wait(5)
    except subprocess.TimeoutExpired:
        p.kill()
        rc = -1
    return rc


# ---- Tests ----
def test_vectors():
    check(crc16(b"123456789") == 0xFEE8, "crc check value")
    check(packet(1, 0x01).hex() == "fffffd0001030001194e", "e-manual ping packet")


def test_basic(port):
    st = port.txn(1, 0x01)
    check(st is not None and st[0] == 1 and st[1] == 0 and st[2] == struct.pack("<HB", 1060, 46),
          "ping 1: model 1060, firmware 46 (%r)" % (st,))
    port.send(packet(0xFE, 0x01))
    a, b = port.status(), port.status()
    check(a is not None and b is not None and (a[0], b[0]) == (1, 2), "broadcast ping: 1 then 2")
    check(port.txn(3, 0x01, timeout=0.05) is None, "absent ID: silence")
    # Widths 1, 2 and 4 (read back).
    check(port.write(1, 65, b"\x01") == (1, 0, b""), "write LED")
    check(port.read(1, 65, 1) == (1, 0, b"\x01"), "read LED")
    check(port.write(1, 84, struct.pack("<H", 1234)) == (1, 0, b""), "write 2 bytes")
    check(port.read(1, 84, 2) == (1, 0, struct.pack("<H", 1234)), "read 2 bytes")
    check(port.write(1, 116, struct.pack("<i", 3000)) == (1, 0, b""), "write 4 bytes")
    check(port.read(1, 116, 4) == (1, 0, struct.pack("<i", 3000)), "read 4 bytes")
    # A value with FF FF FD in it: stuffed both ways.
    v = struct.pack("<i", -131073)  # FF FF FD FF
    check(port.write(1, 20, v) == (1, 0, b""), "write homing offset -131073 (stuffed)")
    check(port.read(1, 20, 4) == (1, 0, v), "read it back (stuffed reply)")
    port.write(1, 20, struct.pack("<i", 0))
    # Error codes.
    check(port.write(1, 7, b"\xfd")[1] == 4, "ID 253: data range")
    check(port.write(1, 116, struct.pack("<i", 5000))[1] == 6, "goal beyond limit: data limit")
    check(port.write(1, 116, b"\x00\x01")[1] == 5, "half a goal: data length")
    check(port.write(1, 0, b"\x00\x00")[1] == 7, "model number: access")
    check(port.txn(1, 0x05)[1] == 2, "action with nothing registered: instruction error")
    bad = bytearray(packet(1, 0x01))
    bad[-1] ^= 0x55
    port.send(bytes(bad))
    check(port.status() == (1, 3, b""), "bad CRC: CRC error reply")
    # EEPROM lock.
    port.write(1, 64, b"\x01")
    check(port.write(1, 9, b"\x00")[1] == 7, "EEPROM write with torque on: access")
    port.write(1, 64, b"\x00")
    check(port.write(1, 9, b"\x00") == (1, 0, b""), "EEPROM write with torque off")


def test_groups(port):
    # Sync write goals, sync read them back in list order.
    params = struct.pack("<HH", 116, 4) + b"\x02" + struct.pack("<i", 1500) + b"\x01" + \
        struct.pack("<i", 2500)
    port.send(packet(0xFE, 0x83, params))
    check(port.status(0.05) is None, "sync write: no reply")
    port.send(packet(0xFE, 0x82, struct.pack("<HH", 116, 4) + b"\x02\x01"))
    a, b = port.status(), port.status()
    check(a == (2, 0, struct.pack("<i", 1500)) and b == (1, 0, struct.pack("<i", 2500)),
          "sync read in list order 2, 1 (%r %r)" % (a, b))
    # Bulk read: different items per servo.
    port.send(packet(0xFE, 0x92, b"\x01" + struct.pack("<HH", 144, 2) + b"\x02" +
                     struct.pack("<HH", 146, 1)))
    a, b = port.status(), port.status()
    check(a == (1, 0, struct.pack("<H", 120)) and b is not None and b[0] == 2 and len(b[2]) == 1,
          "bulk read: voltage 12.0 V, temperature (%r %r)" % (a, b))
    # Fast sync read: one combined packet; check every running CRC.
    port.send(packet(0xFE, 0x8A, struct.pack("<HH", 116, 4) + b"\x01\x02"))
    raw = port.read_for(0.3)
    # FF FF FD 00 FE LEN LEN 55 | ERR ID D D D D CRC CRC | ERR ID D D D D CRC CRC
    ok = len(raw) == 8 + 2 * 8 and raw[:5] == b"\xff\xff\xfd\x00\xfe" and raw[7] == 0x55
    if ok:
        ok = struct.unpack("<H", raw[5:7])[0] == 1 + 2 * (4 + 4)
        for k in range(2):
            blk = raw[8 + 8 * k: 16 + 8 * k]
            want_id = (1, 2)[k]
            want = (2500, 1500)[k]
            ok = ok and blk[0] == 0 and blk[1] == want_id and \
                struct.unpack("<i", blk[2:6])[0] == want and \
                crc16(raw[:14 + 8 * k]) == struct.unpack("<H", blk[6:8])[0]
    check(ok, "fast sync read: combined reply with running CRCs (%s)" % raw.hex(" "))
    # Fast bulk read: ID 2 goal (116/4), ID 1 voltage (144/2); LEN = 1 + (4 + 4) + (2 + 4).
    port.send(packet(0xFE, 0x9A, b"\x02" + struct.pack("<HH", 116, 4) + b"\x01" +
                     struct.pack("<HH", 144, 2)))
    raw = port.read_for(0.3)
    ok = len(raw) == 8 + 8 + 6 and struct.unpack("<H", raw[5:7])[0] == 15 and raw[7] == 0x55
    if ok:
        ok = raw[8:10] == b"\x00\x02" and struct.unpack("<i", raw[10:14])[0] == 1500 and \
            crc16(raw[:14]) == struct.unpack("<H", raw[14:16])[0] and \
            raw[16:18] == b"\x00\x01" and struct.unpack("<H", raw[18:20])[0] == 120 and \
            crc16(raw[:20]) == struct.unpack("<H", raw[20:22])[0]
    check(ok, "fast bulk read: combined reply with running CRCs (%s)" % raw.hex(" "))


def test_reboot_reset_reopen(port):
    port.write(1, 65, b"\x01")
    check(port.txn(1, 0x08) == (1, 0, b""), "reboot replies")
    time.sleep(0.01)
    check(port.read(1, 65, 1) == (1, 0, b"\x00"), "reboot reset RAM")
    port.write(1, 9, b"\x05")
    check(port.txn(1, 0x06, b"\x02") == (1, 0, b""), "factory reset (keep ID and baud)")
    check(port.read(1, 9, 1) == (1, 0, b"\xfa"), "factory reset restored Return Delay Time 250")
    check(port.read(1, 7, 1) == (1, 0, b"\x01"), "factory reset kept ID")
    # Close and reopen the port (the SDK does this in setBaudRate).
    port.close()
    port.open()
    check(port.txn(1, 0x01) is not None, "ping after reopen")
    port.close()
    port.open()
    port.close()
    port.open()
    check(port.txn(2, 0x01) is not None, "ping after two more reopens")


def test_baud_fault():
    p, path = start_mock("--id", "1", "--fault", "baud")
    port = Port(path)
    check(port.txn(1, 0x01) is not None, "baud fault: 57600 client answered")
    port.set_baud(termios.B1000000)
    check(port.txn(1, 0x01, timeout=0.05) is None, "baud fault: 1 Mbps client hears nothing")
    port.set_baud(termios.B57600)
    check(port.txn(1, 0x01) is not None, "baud fault: back at 57600, answered")
    port.close()
    check(stop_mock(p) == 0, "baud fault mock exits 0")


# struct termios2 (asm/termbits.h): 4 tcflag_t, c_line, c_cc[19], c_ispeed, c_ospeed = 44 bytes.
TCGETS2 = 0x802C542A
TCSETS2 = 0x402C542B
BOTHER = 0o010000
CBAUD = 0o010017


def set_custom_baud(fd, bps):
    buf = bytearray(fcntl.ioctl(fd, TCGETS2, bytes(44)))
    iflag, oflag, cflag, lflag = struct.unpack_from("<4I", buf, 0)
    cflag = (cflag & ~CBAUD) | BOTHER
    struct.pack_into("<4I", buf, 0, iflag, oflag, cflag, lflag)
    struct.pack_into("<2I", buf, 36, bps, bps)
    fcntl.ioctl(fd, TCSETS2, bytes(buf))


def test_custom_baud():
    """4.5 Mbaud is not a termios constant: the client sets it with TCSETS2 (as the SDK does),
    and the mock must see it (baud fault: silent on a mismatch)."""
    p, path = start_mock("--id", "1", "--baud", "4500000", "--fault", "baud")
    port = Port(path)
    check(port.txn(1, 0x01, timeout=0.05) is None, "4.5M servo, 57600 client: silent")
    set_custom_baud(port.fd, 4500000)
    check(port.txn(1, 0x01) is not None, "4.5M servo, 4.5M client (TCSETS2): answered")
    port.set_baud(termios.B4000000)
    check(port.txn(1, 0x01, timeout=0.05) is None, "4.5M servo, 4M client: silent")
    port.close()
    check(stop_mock(p) == 0, "custom baud mock exits 0")


def test_bench_runs():
    r = subprocess.run([CILIUM, "bench", "mock", "--n", "20"], capture_output=True, text=True,
                       timeout=60)
    check(r.returncode == 0 and "4500000" in r.stdout and "1000000" in r.stdout,
          "cilium bench mock runs (%s)" % r.stderr.strip())


def test_echo_and_disconnect():
    p, path = start_mock("--id", "1", "--fault", "echo")
    port = Port(path)
    ping = packet(1, 0x01)
    port.send(ping)
    raw = port.read_for(0.3)
    check(raw.startswith(ping) and len(raw) == len(ping) + 14, "echo: instruction, then reply")
    port.close()
    stop_mock(p)
    p, path = start_mock("--id", "1", "--fault", "disconnect=300")
    port = Port(path)
    check(port.txn(1, 0x01) is not None, "disconnect: answered before")
    time.sleep(0.4)
    gone = False
    try:
        port.send(packet(1, 0x01))
        r = port.read_for(0.1)
        gone = r == b""
    except (OSError, termios.error):
        gone = True
    check(gone, "disconnect: nothing after")
    try:
        rc = p.wait(3)
    except subprocess.TimeoutExpired:
        p.kill()
        rc = -1
    check(rc == 0, "disconnect: mock exits 0")
    try:
        port.close()
    except (OSError, termios.error):
        pass


def test_log_and_gap():
    """--log writes one line per chunk each way; --byte-gap-ms 0 keeps a packet whose bytes
    arrive far apart (a peer without line timing), the default 1.5 ms drops it."""
    d = tempfile.mkdtemp()
    log = os.path.join(d, "traffic.log")
    for gap, answered in (("0", True), ("1.5", False)):
        p, path = start_mock("--id", "1", "--byte-gap-ms", gap, "--log", log)
        port = Port(path)
        ping = packet(1, 0x01)
        port.send(ping[:4])
        time.sleep(0.02)
        os.write(port.fd, ping[4:])
        st = port.status(0.3 if answered else 0.1)
        check((st is not None) == answered, "byte gap %s ms: answered %s" % (gap, answered))
        port.close()
        stop_mock(p)
    lines = open(log).read().splitlines()
    check(len(lines) >= 2 and " rx 4: FF FF FD 00" in lines[0] and " rx 6: " in lines[1],
          "traffic log has the chunks in (%r)" % lines[:3])
    os.unlink(log)
    os.rmdir(d)


def test_link_and_sigterm():
    d = tempfile.mkdtemp()
    link = os.path.join(d, "ttyXL430")
    p, path = start_mock("--id", "4", "--link", link, "--baud", "1000000")
    check(os.path.realpath(link) == path, "--link points at the pty")
    port = Port(link)
    port.set_baud(termios.B1000000)
    check(port.txn(4, 0x01) is not None, "ping through the link at 1 Mbps")
    port.close()
    check(stop_mock(p) == 0, "SIGTERM: exit 0")
    check(not os.path.lexists(link), "SIGTERM: link removed")
    os.rmdir(d)


def sock_txn(s, pkt, n):
    s.sendall(pkt)
    s.settimeout(0.5)
    got = b""
    while len(got) < n:
        chunk = s.recv(4096)
        if not chunk:
            break
        got += chunk
    return got


def test_sockets():
    d = tempfile.mkdtemp()
    # --connect: we are the server (as QEMU's -serial unix:PATH,server=on would be).
    path = os.path.join(d, "qemu.sock")
    srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    srv.bind(path)
    srv.listen(1)
    p = subprocess.Popen([CILIUM, "mock", "--id", "1", "--connect", path],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    srv.settimeout(5)
    c, _ = srv.accept()
    got = sock_txn(c, packet(1, 0x01), 14)
    check(len(got) == 14 and crc16(got[:-2]) == struct.unpack("<H", got[-2:])[0],
          "--connect: ping answered")
    c.close()
    try:
        rc = p.wait(3)
    except subprocess.TimeoutExpired:
        p.kill()
        rc = -1
    check(rc == 0, "--connect: exits 0 when the server closes")
    srv.close()
    os.unlink(path)
    # --listen: we are the client; a second client after the first leaves.
    lpath = os.path.join(d, "mock.sock")
    p = subprocess.Popen([CILIUM, "mock", "--id", "1", "--listen", lpath],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    p.stdout.readline()
    for k in range(2):
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.connect(lpath)
        got = sock_txn(s, packet(1, 0x01), 14)
        check(len(got) == 14, "--listen: client %d answered" % k)
        s.close()
        time.sleep(0.05)
    check(stop_mock(p) == 0, "--listen: SIGTERM exit 0")
    check(not os.path.exists(lpath), "--listen: socket removed")
    # --stdio
    r = subprocess.run([CILIUM, "mock", "--stdio"], input=packet(1, 0x01), capture_output=True,
                       timeout=5)
    check(r.returncode == 0 and len(r.stdout) == 14, "--stdio: one ping, EOF, exit 0 (%r)" % (
        r.stdout,))
    os.rmdir(d)


def test_usage():
    r = subprocess.run([CILIUM, "mock", "--fault", "bogus"], capture_output=True, text=True)
    check(r.returncode == 2 and "bogus" in r.stderr, "bad fault: exit 2, named")
    r = subprocess.run([CILIUM, "mock", "--baud", "12345"], capture_output=True, text=True)
    check(r.returncode == 2 and "12345" in r.stderr, "bad baud: exit 2, named")
    r = subprocess.run([CILIUM, "mock", "--connect", "/nonexistent/dir/x.sock"],
                       capture_output=True, text=True, timeout=20)
    check(r.returncode == 1 and "x.sock" in r.stderr, "missing socket: exit 1, named")


def main():
    test_vectors()
    p, path = start_mock("--id", "1", "--id", "2")
    check(path.startswith("/dev/pts/"), "first line is the pty path (%r)" % path)
    port = Port(path)
    test_basic(port)
    test_groups(port)
    test_reboot_reset_reopen(port)
    port.close()
    check(stop_mock(p) == 0, "SIGTERM: exit 0")
    test_baud_fault()
    test_custom_baud()
    test_echo_and_disconnect()
    test_log_and_gap()
    test_link_and_sigterm()
    test_sockets()
    test_usage()
    test_bench_runs()
    print("%d passed, %d failed" % (passed, failed))
    return 0 if failed == 0 and passed > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
