#!/usr/bin/env python3
"""test_handoff.py: the firmware still comes up when entered the way the OpenCR bootloader
enters it (docs/flashing.md section 6), under qemu-system-arm's mps2-an500.

QEMU starts a first stage (fw_handoff_<variant>_mps2_an500.elf, firmware/boards/handoff/) that
leaves SysTick running, interrupts enabled, SysTick and the UART0 interrupt pending, RAM full of
0xA5 and VTOR at the application, then jumps to the application's reset vector; the application
(fw_handoff_app_mps2_an500.elf, linked at 0x40000) is loaded beside it. Over the host link
(UART1) the application must print its BOOT line, answer ping, keep time (board_millis advances
with the wall clock: SysTick is its own again) and exit 0 on quit.

Usage: test_handoff.py FIRMWARE_DIR VARIANT   (VARIANT live or masked). Exit 77 when the images
or qemu-system-arm are missing. Prints "N passed, N failed".
"""
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time

FW = sys.argv[1]
VARIANT = sys.argv[2]
STAGE1 = os.path.join(FW, "fw_handoff_%s_mps2_an500.elf" % VARIANT)
APP = os.path.join(FW, "fw_handoff_app_mps2_an500.elf")
passed = failed = 0


def check(cond, what, detail=""):
    global passed, failed
    if cond:
        passed += 1
    else:
        failed += 1
        print("FAILED:", what, detail, file=sys.stderr)
    return cond


if not (os.path.exists(STAGE1) and os.path.exists(APP)) or not shutil.which("qemu-system-arm"):
    print("hand-off images or qemu-system-arm missing: skipped")
    sys.exit(77)

tmp = tempfile.mkdtemp(prefix="cilium-handoff-")
sock_path = os.path.join(tmp, "link.sock")
log = open(os.path.join(tmp, "qemu.log"), "w+")
qemu = subprocess.Popen(
    ["qemu-system-arm", "-M", "mps2-an500", "-kernel", STAGE1,
     "-device", "loader,file=" + APP, "-display", "none", "-monitor", "none", "-nodefaults",
     "-semihosting-config", "enable=on,target=native", "-serial", "null",
     "-serial", "unix:%s,server=on,wait=on" % sock_path],
    stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT)
deadline = time.monotonic() + 20
s = None
while time.monotonic() < deadline:
    try:
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.connect(sock_path)
        break
    except OSError:
        s.close()
        s = None
        time.sleep(0.02)
buf = b""


def expect(pattern, timeout=5.0):
    global buf
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        while b"\n" in buf:
            line, buf = buf.split(b"\n", 1)
            text = line.decode(errors="replace").strip()
            m = re.search(pattern, text)
            if m:
                return m
        s.settimeout(max(0.01, end - time.monotonic()))
        try:
            chunk = s.recv(4096)
        except socket.timeout:
            break
        if not chunk:
            break
        buf += chunk
    return None


def command(line, pattern):
    s.sendall(line.encode() + b"\n")
    return expect(pattern)


rc = None
try:
    check(s is not None, "connected to the host link")
    if s:
        check(expect(r"BOOT cilium-fw \S+ board=mps2_an500") is not None, "BOOT line")
        check(command("ping", r"^OK pong$") is not None, "ping answered")
        m1 = command("status", r"^STATUS .*\bms=(\d+)")
        t1 = time.monotonic()
        time.sleep(0.5)
        m2 = command("status", r"^STATUS .*\bms=(\d+)")
        t2 = time.monotonic()
        if check(m1 is not None and m2 is not None, "status answered"):
            dms = int(m2.group(1)) - int(m1.group(1))
            # QEMU drops ticks on a loaded host but never runs ahead: at least a fifth of the
            # wall time, at most the wall time plus the command latency.
            wall = (t2 - t1) * 1000.0
            check(0.2 * wall <= dms <= wall + 50, "board_millis keeps time",
                  "%d ms on the board in %.0f ms" % (dms, wall))
        check(command("quit", r"^OK quit") is not None, "quit answered")
    rc = qemu.wait(timeout=5)
except subprocess.TimeoutExpired:
    qemu.kill()
    qemu.wait()
finally:
    if s:
        s.close()
check(rc == 0, "QEMU exits 0 through semihosting", "rc=%s" % rc)
if failed:
    log.seek(0)
    print(log.read()[-2000:], file=sys.stderr)
print("%s: %d passed, %d failed" % (VARIANT, passed, failed))
sys.exit(0 if failed == 0 and passed > 0 else 1)
