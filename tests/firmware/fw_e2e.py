#!/usr/bin/env python3
"""fw_e2e.py: end-to-end tests of the firmware images under qemu-system-arm (standard library only).

QEMU runs headless with two CMSDK UARTs on unix sockets (QEMU is the server, wait=on):
  UART0 = the Dynamixel bus: `-serial null` (no servo), this driver (loopback for the board
          self-test), or the mock servo (`cilium mock --connect SOCK`);
  UART1 = the host link, driven here line by line.
Every step has a timeout and the whole run has a deadline. QEMU must exit by itself through
semihosting with the expected code: if the driver has to kill it, that is a failure (SIGTERM
makes QEMU exit 0). Prints "N passed, N failed"; exit 0 only when all checks passed;
exit 77 (ctest SKIP_RETURN_CODE) when the image to test has not been built.

usage: fw_e2e.py --machine mps2-an500 --elf fw.elf --scenario NAME [--cilium PATH]
                 [--expect PATH] [--deadline S]
"""
import argparse
import math
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import xl430_peer  # noqa: E402

SKIP = 77


class Failure(Exception):
    pass


class Checks:
    def __init__(self):
        self.passed = 0
        self.failed = 0

    def check(self, ok, what):
        if ok:
            self.passed += 1
        else:
            self.failed += 1
            print(f"FAIL: {what}", flush=True)
        return ok

    def require(self, ok, what):
        if not self.check(ok, what):
            raise Failure(what)


def connect_unix(path, deadline):
    """Connect to QEMU's listening socket, waiting for it to appear."""
    while True:
        try:
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.connect(path)
            return s
        except OSError:
            s.close()
            if time.monotonic() > deadline:
                raise Failure(f"cannot connect to {path}")
            time.sleep(0.02)


class Link:
    """The host link: lines out, lines in, with a timeout per wait."""

    def __init__(self, sock, log):
        self.sock = sock
        self.buf = b""
        self.log = log
        self.lines = []  # every line received, in order

    def send(self, line):
        self.log.append(f">> {line}")
        self.sock.sendall(line.encode() + b"\n")

    def readline(self, timeout):
        end = time.monotonic() + timeout
        while b"\n" not in self.buf:
            left = end - time.monotonic()
            if left <= 0:
                raise Failure(f"timeout ({timeout} s) waiting for a line from the firmware")
            self.sock.settimeout(left)
            try:
                data = self.sock.recv(4096)
            except socket.timeout:
                continue
            if not data:
                raise Failure("host link closed by QEMU")
            self.buf += data
        line, self.buf = self.buf.split(b"\n", 1)
        text = line.decode(errors="replace")
        self.lines.append(text)
        self.log.append(f"<< {text}")
        return text

    def expect(self, pattern, timeout=5.0, skip=None):
        """Read lines until one matches pattern (a regex); lines matching skip are passed
        over, any other line before it is a failure. Returns the match."""
        while True:
            line = self.readline(timeout)
            m = re.match(pattern, line)
            if m:
                return m
            if skip and re.match(skip, line):
                continue
            raise Failure(f"expected /{pattern}/, got {line!r}")

    def command(self, line, pattern, timeout=5.0, skip=None):
        self.send(line)
        return self.expect(pattern, timeout, skip)


def kv(line):
    return dict(re.findall(r"(\w+)=(\S+)", line))


class Qemu:
    def __init__(self, machine, elf, bus, tmp):
        self.tmp = tmp
        self.bus_sock = os.path.join(tmp, "bus.sock")
        self.link_sock = os.path.join(tmp, "link.sock")
        bus_arg = "null" if bus == "null" else f"unix:{self.bus_sock},server=on,wait=on"
        self.cmd = [
            "qemu-system-arm", "-M", machine, "-kernel", elf, "-display", "none",
            "-monitor", "none", "-nodefaults", "-semihosting-config", "enable=on,target=native",
            "-serial", bus_arg, "-serial", f"unix:{self.link_sock},server=on,wait=on",
        ]
        self.out = open(os.path.join(tmp, "qemu.log"), "w+")
        self.proc = subprocess.Popen(self.cmd, stdin=subprocess.DEVNULL, stdout=self.out,
                                     stderr=subprocess.STDOUT, start_new_session=True)
        self.killed = False

    def wait_exit(self, timeout):
        """QEMU's own exit code, or None when it had to be killed (a failure)."""
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            return None

    def kill(self):
        if self.proc.poll() is None:
            self.killed = True
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()

    def log(self):
        self.out.seek(0)
        return self.out.read()


class Mock:
    """`cilium mock --connect BUS_SOCK [args]` on the bus side; its output is kept."""

    def __init__(self, cilium, sock, args, tmp):
        self.path = os.path.join(tmp, "mock.log")
        self.out = open(self.path, "w+")
        self.proc = subprocess.Popen([cilium, "mock", "--connect", sock] + args,
                                     stdin=subprocess.DEVNULL, stdout=self.out,
                                     stderr=subprocess.STDOUT, start_new_session=True)

    def stop(self):
        if self.proc.poll() is None:
            try:
                self.proc.wait(2)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()

    def log(self):
        self.out.seek(0)
        return self.out.read()


class Loopback(threading.Thread):
    """The bus side for the board self-test: echo every byte back."""

    def __init__(self, sock):
        super().__init__(daemon=True)
        self.sock = sock

    def run(self):
        try:
            while True:
                data = self.sock.recv(4096)
                if not data:
                    return
                self.sock.sendall(data)
        except OSError:
            return


def pattern(i):
    return (i * 7 + 3 + (i >> 8)) & 0xFF


# ---------------------------------------------------------------------------------------------
# Scenarios. Each gets (checks, link, ctx) after QEMU booted and the link is connected, and
# returns the exit code it expects QEMU to end with.


def sc_selftest(c, link, ctx):
    """Board layer alone: both UARTs both ways, SysTick, counters, semihosting exit code."""
    m = link.expect(r"SELFTEST board=(\S+)")
    c.check(m.group(1) == ctx.board, f"board name {m.group(1)} == {ctx.board}")
    m = link.command("echo hello cilium", r"ECHO (.*)")
    c.check(m.group(1) == "hello cilium", "link echo")
    t0 = int(link.command("ms", r"MS (\d+)").group(1))
    for n in (1, 14, 1000, 4096):
        m = link.command(f"bus {n}", r"BUS (ok|fail)(.*)", timeout=5)
        c.check(m.group(1) == "ok", f"bus loopback of {n} bytes: {m.group(0)}")
    m = link.command("counters", r"COUNTERS (.*)")
    v = kv(m.group(0))
    c.check(v.get("bus_overruns") == "0" and v.get("link_overruns") == "0", f"no overruns: {v}")
    c.check(v.get("bus_tx") == str(1 + 14 + 1000 + 4096), "bus bytes sent counted")
    c.check(v.get("bus_rx") == str(1 + 14 + 1000 + 4096), "bus bytes received counted")
    time.sleep(0.3)
    t1 = int(link.command("ms", r"MS (\d+)").group(1))
    # Guest time advances (SysTick runs) and never faster than wall time; QEMU drops ticks
    # under load, so only a loose lower bound.
    c.check(t1 > t0, f"SysTick advances ({t0} -> {t1} ms)")
    link.send("exit 7")
    return 7


def sc_watchdog(c, link, ctx):
    """The software watchdog ends the emulation with BOARD_EXIT_WATCHDOG (3)."""
    if ctx.selftest:
        link.expect(r"SELFTEST board=")
        link.command("wd", r"OK wd")
    else:
        link.expect(r"BOOT cilium-fw ")
        link.command("hang", r"OK hang")
    return 3


def sc_boot(c, link, ctx):
    """Application without a servo: boot line, commands, input errors, bring-up reports
    'no servo' and retries, stop, quit (exit 0)."""
    m = link.expect(r"BOOT cilium-fw (\S+)(.*)")
    v = kv(m.group(0))
    c.check(v.get("board") == ctx.board, f"BOOT names the board: {m.group(0)}")
    link.command("ping", r"OK pong$")
    m = link.command("status", r"STATUS (.*)")
    c.check(kv(m.group(0)).get("state") == "idle", "idle after boot")
    link.expect(r"COUNTERS ")
    # Bad input: clear errors naming what is wrong.
    m = link.command("set amplitude 0.5x", r"ERR set: (.*)")
    c.check("amplitude" in m.group(1), f"bad number names the key: {m.group(0)}")
    m = link.command("set nosuchkey 1", r"ERR set: (.*)")
    c.check("nosuchkey" in m.group(1), f"unknown key named: {m.group(0)}")
    m = link.command("set dt_ms 0", r"ERR set: (.*)")
    c.check("dt_ms" in m.group(1), f"range error names the key: {m.group(0)}")
    m = link.command("set period -1", r"ERR set: (.*)")
    c.check("period" in m.group(1), f"invalid profile explained: {m.group(0)}")
    m = link.command("set max 3.2", r"ERR set: (.*)")
    c.check("max" in m.group(1), f"limit beyond the servo's range refused: {m.group(0)}")
    m = link.command("set baud 12345", r"ERR set: (.*)")
    c.check("baud" in m.group(1), f"baud not in the XL430 table refused: {m.group(0)}")
    m = link.command("frobnicate", r"ERR frobnicate: unknown command")
    link.send("x" * 300)
    link.expect(r"ERR line: too long")
    # Good input is echoed as understood.
    m = link.command("set amplitude 0.25", r"OK set amplitude (\S+)")
    c.check(m.group(1) == "0.250000", f"amplitude echoed: {m.group(0)}")
    m = link.command("set centre -0.1", r"OK set centre (\S+)")
    c.check(m.group(1) == "-0.100000", f"negative value echoed: {m.group(0)}")
    link.command("set attempts 0", r"OK set attempts 0")
    m = link.command("set return_delay 255", r"ERR set: (.*)")
    c.check("return_delay" in m.group(1), f"u8 range error names the key: {m.group(0)}")
    link.command("set id 7", r"OK set id 7$")
    link.send("get")
    params = {}
    while len(params) < 17:
        params.update(kv(link.expect(r"PARAMS .*").group(0)))
    c.check(params.get("amplitude") == "0.250000" and params.get("dt_ms") == "10"
            and params.get("id") == "7" and params.get("return_delay") == "0",
            f"get reports the parameters: {params}")
    # No servo: bring-up reports it and retries.
    link.command("start", r"OK start")
    for attempt in (1, 2):
        m = link.expect(r"BRINGUP fail (.*)", timeout=5)
        v = kv(m.group(0))
        c.check(v.get("step") == "ping" and v.get("reason") == "no_servo"
                and v.get("attempt") == str(attempt), f"bring-up attempt {attempt}: {m.group(0)}")
    m = link.command("status", r"STATUS (.*)", skip=r"BRINGUP fail")
    c.check(kv(m.group(0)).get("state") == "bringup", "still retrying")
    m = link.expect(r"COUNTERS (.*)", skip=r"BRINGUP fail")
    v = kv(m.group(0))
    # 2 attempts x (1 + retries) pings, each a timeout.
    c.check(int(v.get("timeouts", 0)) >= 6, f"bus timeouts counted: {v}")
    link.command("stop", r"OK stop", skip=r"BRINGUP fail")
    m = link.expect(r"STOPPED (.*)", skip=r"BRINGUP fail")
    c.check(kv(m.group(0)).get("reason") == "host", "stopped by the host")
    m = link.command("status", r"STATUS (.*)")
    c.check(kv(m.group(0)).get("state") == "idle", "idle after stop")
    link.expect(r"COUNTERS ")
    # A bounded number of attempts ends in a fault.
    link.command("set attempts 1", r"OK set attempts 1")
    link.command("start", r"OK start")
    link.expect(r"BRINGUP fail .*attempt=1", timeout=5)
    m = link.expect(r"FAULT (.*)", timeout=5)
    c.check(kv(m.group(0)).get("reason") == "bringup", f"fault after the last attempt: {m.group(0)}")
    link.command("quit", r"OK quit torque=off")
    return 0


# ---- streaming against a servo on the bus ----------------------------------------------------

RUN_PARAMS = {  # the profile the run scenarios stream (rad, s, ms)
    "amplitude": "0.6", "period": "0.5", "centre": "0.1", "phase": "0", "ramp": "1",
    "min": "-1.0", "max": "1.2", "dt_ms": "10", "baud": "1000000",
}
RAD_PER_TICK = 2 * math.pi / 4096


def ticks(rad):
    return int(math.floor(rad / RAD_PER_TICK + 2048 + 0.5))


def expected_goals(ctx, n):
    """goal(k) for k < n from the fw_expect helper (the same common/ code on the host)."""
    p = ctx.params
    if p.get("kind", "sine") == "sweep":
        args = ["sweep", p["from"], p["to"], p["speed"], p["blend"], p["half_sweeps"]]
    else:
        args = ["sine", p["amplitude"], p["period"], p["centre"], p["phase"], p["ramp"]]
    args += [p["min"], p["max"], p["dt_ms"], str(n)]
    out = subprocess.run([ctx.args.expect] + args, capture_output=True, text=True, timeout=10)
    if out.returncode != 0:
        raise Failure(f"fw_expect failed: {out.stderr}")
    return [int(line.split()[1]) for line in out.stdout.splitlines()]


def formula_goal(ctx, k):
    """An independent evaluation of the same profile (the profile.h formula, in Python): agrees
    with the C one to within a tick (rounding at a half tick may differ by an ulp)."""
    p = {key: float(v) for key, v in ctx.params.items() if key != "kind"}
    t = k * p["dt_ms"] / 1000.0
    if ctx.params.get("kind") == "sweep":
        return sweep_goal(p, t)
    s = t / (p["ramp"] * p["period"])
    w = 1.0 if s >= 1 else (0.0 if s <= 0 else s * s * s * (s * (6 * s - 15) + 10))
    a = p["centre"] + p["amplitude"] * w * math.sin(2 * math.pi * t / p["period"] + p["phase"])
    a = min(max(a, p["min"]), p["max"])
    return min(max(ticks(a), ticks(p["min"])), ticks(p["max"]))


def sweep_goal(p, t):
    """The first one-way sweep from `from` to `to` (profile.h): at rest at `from` at t = 0 in the
    middle of a parabolic blend (acceleration 2 speed / blend), cruise at `speed`, a blend into
    rest at `to` at T_h = |to - from| / speed + blend / 2; None beyond T_h."""
    f, to, v, b = p["from"], p["to"], p["speed"], p["blend"]
    sign = 1.0 if to > f else -1.0
    th = abs(to - f) / v + b / 2
    if t <= b / 2:
        a = f + sign * v * t * t / b
    elif t <= th - b / 2:
        a = f + sign * v * (t - b / 4)
    elif t <= th:
        a = to - sign * v * (th - t) ** 2 / b
    else:
        return None
    a = min(max(a, p["min"]), p["max"])
    return min(max(ticks(a), ticks(p["min"])), ticks(p["max"]))


def configure(link, ctx, cycles, stop_ms=200):
    for key, value in ctx.params.items():
        link.command(f"set {key} {value}", rf"OK set {key} {re.escape(value) if key == 'kind' else ''}")
    link.command(f"set cycles {cycles}", r"OK set cycles")
    link.command(f"set stop_ms {stop_ms}", r"OK set stop_ms")


T_FIELDS = ("k", "t_ms", "now_ms", "angle_urad", "goal", "position", "velocity", "load",
            "timeouts", "crc", "late")


def read_telemetry(link, until, timeout=10.0):
    """T lines (as dicts) until a line matching `until`; returns (records, final line)."""
    recs = []
    while True:
        line = link.readline(timeout)
        if line.startswith("T ") or line.startswith("R "):
            rec = dict(zip(T_FIELDS, map(int, line.split()[1:])))
            rec["kind"] = line[0]
            recs.append(rec)
            continue
        if re.match(until, line):
            return recs, line
        if line.startswith("ALERT") or line.startswith("COUNTERS"):
            continue
        raise Failure(f"unexpected line during streaming: {line!r}")


def bringup_sequence(lo, hi):
    return [("ping", None, None), ("read", 0, 2), ("read", 6, 1), ("write", 64, 0),
            ("write", 11, 3), ("write", 10, 0), ("write", 112, 0), ("write", 108, 0),
            ("write", 48, hi), ("write", 52, lo), ("write", 9, 0), ("write", 64, 1)]


def check_stream_goals(c, recs, ctx, n_expected=None):
    """The checks of streamed telemetry that need no view of the servo: line count, tick order,
    the late counter, every goal against the profile sample of its tick."""
    if n_expected is not None:
        c.check(len(recs) == n_expected, f"{len(recs)} telemetry lines == {n_expected}")
    ks = [r["k"] for r in recs]
    c.check(all(b > a for a, b in zip(ks, ks[1:])), "tick index strictly increasing")
    skipped = (ks[-1] + 1 - len(ks)) if ks else 0
    c.check(not recs or recs[-1]["late"] == skipped, f"late counter == skipped slots ({skipped})")
    exp = expected_goals(ctx, (ks[-1] + 1) if ks else 0)
    bad = [r["k"] for r in recs if r["goal"] != exp[r["k"]]]
    c.check(not bad, f"every goal equals the profile sample of its tick (bad k: {bad[:5]})")


def check_stream(c, recs, ctx, peer_goals, n_expected=None, tail_max=1):
    """Content checks of streamed telemetry: order, goals against the profile, what the servo
    received (retries excluded), positions. Returns the goals the servo got after the streamed
    ones."""
    check_stream_goals(c, recs, ctx, n_expected)
    formula = [(r["k"], formula_goal(ctx, r["k"])) for r in recs]
    far = [k for (k, f), r in zip(formula, recs) if f is not None and abs(r["goal"] - f) > 1]
    c.check(not far, f"goals agree with an independent evaluation (bad k: {far[:5]})")
    c.check(all(r["t_ms"] == r["k"] * 10 for r in recs), "t_ms = k dt")
    sent = [r["goal"] for r in recs]
    got = peer_goals
    c.check(got[:len(sent)] == sent, "the servo received exactly the streamed goals, in order")
    tail = got[len(sent):]
    c.check(len(tail) <= tail_max, f"at most {tail_max} goals after the last reported: {tail}")
    # The peer's position follows the goal at once, so each read returns the goal just written.
    c.check(all(r["position"] == r["goal"] for r in recs), "telemetry position = servo's")
    return tail


def peer_writes(log, addr):
    """Values written to addr, in order, without the bus layer's retries."""
    return [e[3] for e in log if e[1] == "write" and e[2] == addr and not e[5]]


def boot_with_peer(c, link, ctx):
    link.expect(r"BOOT cilium-fw ")
    return ctx.peer


def sc_run(c, link, ctx):
    """Bring-up as the servo sees it, 150 cycles streamed and checked, stop ramps to the
    centre and leaves torque off."""
    peer = boot_with_peer(c, link, ctx)
    configure(link, ctx, 150)
    link.command("start", r"OK start")
    m = link.expect(r"BRINGUP ok (.*)", timeout=5)
    v = kv(m.group(0))
    c.check(v.get("model") == "1060" and v.get("firmware") == "46", f"identified: {v}")
    run = kv(link.expect(r"RUN .*").group(0))
    c.check(run.get("wire_us") == "620", f"cycle wire time at 1 Mbit/s: {run}")
    allrecs, stopped = read_telemetry(link, r"STOPPED ")
    recs = [r for r in allrecs if r["kind"] == "T"]
    ramp_recs = [r for r in allrecs if r["kind"] == "R"]
    log, table = peer.snapshot()
    lo, hi = ticks(float(ctx.params["min"])), ticks(float(ctx.params["max"]))
    seq = bringup_sequence(lo, hi)
    got = [(e[1], e[2], e[3]) for e in log if not e[5]][:len(seq)]
    c.check(got == seq, f"bring-up sequence seen by the servo: {got}")
    c.check(all(e[4] == 0 for e in log), "the servo accepted every instruction")
    goals = peer_writes(log, 116)
    # Stop: a linear ramp (C integer division) from the last goal to the centre in
    # stop_ms / dt = 20 steps, then torque off.
    last = recs[-1]["goal"] if recs else 0
    centre = ticks(float(ctx.params["centre"]))
    span = centre - last
    ramp_expected = [last + int(span * i / 20) for i in range(1, 21)]
    tail = check_stream(c, recs, ctx, goals, n_expected=150, tail_max=20)
    c.check(tail == ramp_expected, f"stop ramps to the centre: {tail}")
    c.check([r["goal"] for r in ramp_recs] == ramp_expected and
            [r["k"] for r in ramp_recs] == list(range(1, 21)), "ramp reported step by step")
    c.check(all(r["position"] == r["goal"] for r in ramp_recs), "ramp positions = servo's")
    c.check([e[1:4] for e in log[-2:]] == [("write", 64, 0), ("read", 64, 1)],
            f"torque off, then read back: {log[-2:]}")
    c.check(table[64] == 0, "servo's torque is off at the end")
    sv = kv(stopped)
    c.check(sv.get("reason") == "done" and "torque=off" in stopped, f"stopped: {stopped}")
    c.check(sv.get("crc") == "0" and sv.get("rx_overruns") == "0", f"clean counters: {sv}")
    # A timeout here means the host stalled for 100 ms (QEMU or this driver descheduled); the
    # bus layer retries it. Tolerate a few, report them.
    c.check(int(sv.get("timeouts", 99)) <= 2, f"at most 2 timeouts recovered by retry: {sv}")
    c.check(sv.get("faults") == "0" and not stopped.endswith("~"), f"whole STOPPED line: {stopped}")
    # Every goal within the limits written at bring-up.
    c.check(all(lo <= g <= hi for g in goals), "no goal outside the position limits")
    # Timing: only the median interval between goal writes, with wide slack (QEMU drops ticks).
    times = [e[0] for e in log if e[1] == "write" and e[2] == 116 and not e[5]][:len(recs)]
    gaps = sorted(b - a for a, b in zip(times, times[1:]))
    med = gaps[len(gaps) // 2] if gaps else 0
    c.check(0.005 <= med <= 0.020, f"median goal interval {med * 1000:.2f} ms ~ 10 ms")
    link.command("quit", r"OK quit torque=off")
    return 0


def sc_crc(c, link, ctx):
    """A bus corrupting the CRC of every 5th reply: the bus layer retries (the stream stays
    exact) until the CRC budget (8 per run) is spent; then stop and torque off."""
    peer = boot_with_peer(c, link, ctx)
    configure(link, ctx, 0)
    link.command("start", r"OK start")
    link.expect(r"BRINGUP ok", timeout=5)
    link.expect(r"RUN ")
    recs, fault = read_telemetry(link, r"FAULT ")
    fv = kv(fault)
    c.check(fv.get("reason") == "crc_budget" and fv.get("torque") == "off", f"fault: {fault}")
    m = link.expect(r"COUNTERS (.*)")
    cv = kv(m.group(0))
    c.check(int(cv.get("crc", -1)) == 9, f"CRC errors counted: 9 > budget 8: {cv}")
    log, table = peer.snapshot()
    check_stream(c, recs, ctx, peer_writes(log, 116))
    c.check(len(recs) > 5, f"streamed {len(recs)} cycles before the budget ran out")
    c.check(table[64] == 0 and log[-1][1:4] == ("write", 64, 0), "torque turned off")
    link.command("status", r"STATUS .*state=fault")
    link.expect(r"COUNTERS ")
    link.command("quit", r"OK quit torque=off")
    return 0


def sc_alert(c, link, ctx):
    """The servo raises the alert bit at the 40th goal: streaming stops, the hardware error is
    read and reported, torque off is written."""
    peer = boot_with_peer(c, link, ctx)
    configure(link, ctx, 0)
    link.command("start", r"OK start")
    link.expect(r"BRINGUP ok", timeout=5)
    link.expect(r"RUN ")
    recs = []
    alert = None
    while True:
        line = link.readline(10)
        if line.startswith("T "):
            recs.append(dict(zip(T_FIELDS, map(int, line.split()[1:]))))
        elif line.startswith("ALERT"):
            alert = line
        elif line.startswith("FAULT"):
            fault = line
            break
        else:
            raise Failure(f"unexpected: {line}")
    c.check(alert is not None and kv(alert).get("hardware_error") == "32",
            f"hardware error status reported: {alert}")
    fv = kv(fault)
    c.check(fv.get("reason") == "alert" and fv.get("torque") == "off", f"fault: {fault}")
    c.check(len(recs) == 39, f"39 cycles before the alert ({len(recs)})")
    link.expect(r"COUNTERS ")
    log, table = peer.snapshot()
    goals = peer_writes(log, 116)
    check_stream(c, recs, ctx, goals)
    after = [e for e in log[peer.alert_index + 1:] if e[1] == "write" and e[2] == 116]
    c.check(peer.alert_index is not None and not after, f"no goal written after the alert: {after}")
    c.check(log[-1][1:4] == ("write", 64, 0) and table[64] == 0, "torque off written")
    link.command("quit", r"OK quit torque=off")
    return 0


def sc_model(c, link, ctx):
    """A servo that is not an XL430-W250 (model 1030): refused, never configured or moved."""
    peer = boot_with_peer(c, link, ctx)
    link.command("start", r"OK start")
    m = link.expect(r"BRINGUP refused (.*)", timeout=5)
    v = kv(m.group(0))
    c.check(v.get("reason") == "wrong_model" and v.get("model") == "1030", f"refused: {v}")
    link.command("status", r"STATUS .*state=fault")
    link.expect(r"COUNTERS ")
    log, table = peer.snapshot()
    c.check([e[1] for e in log] == ["ping", "read"], f"only identified, never written: {log}")
    c.check(table[64] == 0, "torque never on")
    link.command("quit", r"OK quit torque=off")
    return 0


def sc_vanish(c, link, ctx):
    """The servo stops answering mid-run: timeout after retries, streaming stops, torque off
    is tried and reported as unknown; quit then exits 1 (servo state unknown)."""
    peer = boot_with_peer(c, link, ctx)
    configure(link, ctx, 0)
    link.command("start", r"OK start")
    link.expect(r"BRINGUP ok", timeout=5)
    link.expect(r"RUN ")
    recs, fault = read_telemetry(link, r"FAULT ")
    fv = kv(fault)
    c.check(fv.get("reason") == "timeout" and fv.get("torque") == "unknown", f"fault: {fault}")
    c.check(len(recs) == 29, f"29 cycles before the servo vanished ({len(recs)})")
    m = link.expect(r"COUNTERS (.*)")
    c.check(int(kv(m.group(0)).get("timeouts", 0)) >= 3, "timeouts counted")
    log, _ = peer.snapshot()
    check_stream(c, recs, ctx, peer_writes(log, 116))
    c.check(peer_writes(log, 64)[-1] == 0, "torque off was attempted")
    link.command("quit", r"OK quit torque=unknown")
    return 1


# ---- against the team's mock servo (cilium mock --connect) --------------------------------------
# cilium mock has no traffic log yet, so what the servo received is seen only through what it
# answers (present position, errors); the Python peer above covers the servo-side view.


def check_stream_only(c, recs, ctx, n_expected=None):
    check_stream_goals(c, recs, ctx, n_expected)
    lo, hi = ticks(float(ctx.params["min"])), ticks(float(ctx.params["max"]))
    c.check(all(lo <= r["goal"] <= hi for r in recs), "no goal outside the position limits")


def mock_start(c, link, ctx, cycles):
    link.expect(r"BOOT cilium-fw ")
    configure(link, ctx, cycles)
    link.command("start", r"OK start")
    m = link.expect(r"BRINGUP ok (.*)", timeout=5)
    v = kv(m.group(0))
    c.check(v.get("model") == "1060" and v.get("firmware") == "46", f"identified: {v}")
    run = kv(link.expect(r"RUN .*").group(0))
    # 62 bytes of 10 bits per cycle: 620 us at 1 Mbit/s, 10763 us at 57600 (> dt: warned).
    wire = 62 * 10 * 1000000 // int(ctx.params["baud"])
    c.check(run.get("wire_us") == str(wire), f"cycle wire time {run} == {wire} us")
    if wire > 10000:
        link.expect(r"WARN cycle_too_long")


def parse_traffic(path):
    """cilium mock --log: lines "TIME rx|tx N: HEX ..." (rx = bytes the mock received). Frames
    both directions with the test's own Protocol 2.0 decoder (xl430_peer) and returns
    (instructions, replies): instructions as peer-style log entries (time, kind, addr, value or
    length, 0, retry), replies as (time, err, params)."""
    streams = {"rx": [], "tx": []}
    with open(path) as f:
        for line in f:
            m = re.match(r"([\d.]+) (rx|tx) \d+: (.*)", line.strip())
            if m:
                t = float(m.group(1))
                streams[m.group(2)] += [(t, int(b, 16)) for b in m.group(3).split()]

    def frames(seq):
        data = bytes(b for _, b in seq)
        out, i = [], 0
        while True:
            i = data.find(b"\xff\xff\xfd\x00", i)
            if i < 0 or i + 7 > len(data):
                return out
            n = int.from_bytes(data[i + 5:i + 7], "little")
            pkt = data[i:i + 7 + n]
            if len(pkt) < 7 + n:
                return out
            if xl430_peer.crc16(pkt[:-2]) == int.from_bytes(pkt[-2:], "little"):
                out.append((seq[i][0], pkt, xl430_peer.unstuff(pkt[7:-2])))
                i += 7 + n
            else:
                i += 1

    instructions, last = [], None
    for t, pkt, body in frames(streams["rx"]):
        inst, prm = body[0], body[1:]
        retry = pkt == last
        last = pkt
        if inst == 0x01:
            instructions.append((t, "ping", None, None, 0, retry))
        elif inst == 0x02:
            instructions.append((t, "read", int.from_bytes(prm[0:2], "little"),
                                 int.from_bytes(prm[2:4], "little"), 0, retry))
        elif inst == 0x03:
            instructions.append((t, "write", int.from_bytes(prm[0:2], "little"),
                                 int.from_bytes(prm[2:], "little", signed=True), 0, retry))
        else:
            instructions.append((t, f"inst{inst:#x}", None, None, 0, retry))
    replies = [(t, body[1], body[2:]) for t, _, body in frames(streams["tx"]) if body[0] == 0x55]
    return instructions, replies


def sc_mock_run(c, link, ctx):
    """cilium mock --ideal: bring-up accepted by the mock's control-table rules (EEPROM lock,
    limits, ranges), 150 cycles, the present position read back follows the goals, stop."""
    mock_start(c, link, ctx, 150)
    allrecs, stopped = read_telemetry(link, r"STOPPED ")
    recs = [r for r in allrecs if r["kind"] == "T"]
    ramp = [r for r in allrecs if r["kind"] == "R"]
    check_stream_only(c, recs, ctx, n_expected=150)
    # Ideal plant: the shaft is on the trajectory; with Profile Velocity 0 the trajectory steps
    # to the goal at the servo's next 1 ms tick, so a read right after the write returns the
    # goal or the previous one.
    # (The first read may still see the shaft where torque-on left it: no previous goal.)
    prev = [r["goal"] for r in recs[:-1]]
    off = [r["k"] for r, p in zip(recs[1:], prev) if r["position"] not in (r["goal"], p)]
    c.check(not off, f"present position = this goal or the previous one (bad k: {off[:5]})")
    c.check(len(ramp) == 20 and ramp[-1]["goal"] == ticks(float(ctx.params["centre"])),
            "stop ramps to the centre")
    sv = kv(stopped)
    c.check(sv.get("reason") == "done" and "torque=off" in stopped, f"stopped: {stopped}")
    c.check(sv.get("crc") == "0" and sv.get("rx_overruns") == "0" and sv.get("faults") == "0",
            f"clean counters: {sv}")
    c.check(int(sv.get("timeouts", 99)) <= 2, f"at most 2 timeouts recovered by retry: {sv}")
    link.command("quit", r"OK quit torque=off")
    ctx.mock.stop()
    # What the mock saw (its traffic log, decoded here independently of the C codec).
    ins, reps = parse_traffic(ctx.mock_log)
    lo, hi = ticks(float(ctx.params["min"])), ticks(float(ctx.params["max"]))
    seq = bringup_sequence(lo, hi)
    got = [(e[1], e[2], e[3]) for e in ins if not e[5]][:len(seq)]
    c.check(got == seq, f"bring-up sequence seen by the mock: {got}")
    goals = peer_writes(ins, 116)
    sent = [r["goal"] for r in recs] + [r["goal"] for r in ramp]
    c.check(goals == sent, "the mock received exactly the streamed and ramp goals, in order")
    c.check([e[1:4] for e in ins[-2:]] == [("write", 64, 0), ("read", 64, 1)],
            f"the mock's last instructions: torque off, read back: {ins[-2:]}")
    c.check(all(r[1] == 0 for r in reps), "the mock reported no error")
    # Each state read's reply, in order, against the telemetry's position/velocity/load.
    if len(ins) == len(reps):
        pairs = [(i, r) for i, r in zip(ins, reps) if i[1] == "read" and i[2] == 126 and not i[5]]
        seen = [(int.from_bytes(r[2][6:10], "little", signed=True),
                 int.from_bytes(r[2][2:6], "little", signed=True),
                 int.from_bytes(r[2][0:2], "little", signed=True)) for _, r in pairs]
        told = [(r["position"], r["velocity"], r["load"]) for r in recs + ramp]
        c.check(seen == told, "telemetry = the mock's present position, velocity, load")
    else:
        c.check(False, f"one reply per instruction ({len(ins)} vs {len(reps)})")
    return 0


PLANT_PARAMS = dict(RUN_PARAMS, period="2.0", ramp="0.5", baud="57600")


def sc_mock_plant(c, link, ctx):
    """cilium mock with its PID + DC-motor plant, on a profile it can follow (peak 1.9 rad/s,
    within the XL430's no-load speed): the shaft lags but tracks the goals. At the factory
    57600 bit/s, where a cycle's bytes need more than 10 ms on a real line (warned)."""
    ctx.params = PLANT_PARAMS
    mock_start(c, link, ctx, 200)
    allrecs, stopped = read_telemetry(link, r"STOPPED ")
    recs = [r for r in allrecs if r["kind"] == "T"]
    check_stream_only(c, recs, ctx, n_expected=200)
    after = [r for r in recs if r["k"] * 10 >= 1000]  # past the 1 s ramp-in
    g = [r["goal"] for r in after]
    x = [r["position"] for r in after]

    def corr(a, b):
        ma, mb = sum(a) / len(a), sum(b) / len(b)
        cov = sum((p - ma) * (q - mb) for p, q in zip(a, b))
        var = math.sqrt(sum((p - ma) ** 2 for p in a) * sum((q - mb) ** 2 for q in b))
        return cov / var if var else 0.0

    # The shaft lags the goal: best correlation over lags up to 200 ms. (A bus timeout stalls
    # the stream for 100 ms and costs some correlation; see sc_mock_run.)
    best = max(corr(g[:len(g) - lag], x[lag:]) for lag in range(0, 21))
    c.check(best > 0.8, f"present position tracks the goal (best lagged correlation {best:.3f})")
    ratio = (max(x) - min(x)) / (max(g) - min(g))
    # Same order as the goal's swing (the PID plant may overshoot; it runs on wall time, so
    # host load changes it: no tighter bound is justified).
    c.check(0.5 < ratio < 2.0, f"position swing / goal swing = {ratio:.2f}")
    c.check(any(r["velocity"] != 0 for r in recs) and any(r["load"] != 0 for r in recs),
            "velocity and load read back")
    c.check("torque=off" in stopped, f"stopped: {stopped}")
    link.command("quit", r"OK quit torque=off")
    return 0


def sc_mock_drop(c, link, ctx):
    """Every 7th reply dropped: each is a timeout recovered by the bus layer's retry; the stream
    stays exact and complete."""
    mock_start(c, link, ctx, 100)
    allrecs, stopped = read_telemetry(link, r"STOPPED ")
    recs = [r for r in allrecs if r["kind"] == "T"]
    check_stream_only(c, recs, ctx, n_expected=100)
    sv = kv(stopped)
    # 12 bring-up + 200 run + 40 ramp + 1 torque off transactions, one reply in 7 lost.
    c.check(int(sv.get("timeouts", 0)) >= 30 and sv.get("faults") == "0",
            f"dropped replies retried: {sv}")
    c.check("torque=off" in stopped, f"stopped: {stopped}")
    link.command("quit", r"OK quit torque=off")
    ctx.mock.stop()
    ins, _ = parse_traffic(ctx.mock_log)
    sent = [r["goal"] for r in allrecs]
    c.check(peer_writes(ins, 116) == sent, "the mock got every goal once (retries aside), in order")
    retries = sum(1 for e in ins if e[5])
    c.check(retries == int(sv.get("retries", -1)), f"retries seen by the mock ({retries}) = "
            f"counted by the firmware ({sv.get('retries')})")
    return 0


def sc_mock_corrupt(c, link, ctx):
    """Every reply corrupted: bring-up fails with CRC errors each attempt and never turns torque
    on; a bounded number of attempts ends in a fault."""
    link.expect(r"BOOT cilium-fw ")
    link.command("set attempts 2", r"OK set attempts 2")
    link.command("start", r"OK start")
    for attempt in (1, 2):
        m = link.expect(r"BRINGUP fail (.*)", timeout=5)
        v = kv(m.group(0))
        # (an attempt's last try may instead time out: the mock's gap drop, see sc_mock_run)
        c.check(v.get("step") == "ping" and v.get("bus") in ("crc", "timeout"),
                f"CRC errors reported: {v}")
    m = link.expect(r"FAULT (.*)", timeout=5)
    c.check(kv(m.group(0)).get("reason") == "bringup", "fault after the attempts")
    link.command("status", r"STATUS .*torque=off")
    m = link.expect(r"COUNTERS (.*)")
    cv = kv(m.group(0))
    crc, to = int(cv.get("crc", 0)), int(cv.get("timeouts", 0))
    c.check(crc >= 3 and crc + to == 6, f"2 attempts x 3 tries, each a CRC error: {m.group(0)}")
    link.command("quit", r"OK quit torque=off")
    return 0


def sc_mock_overload(c, link, ctx):
    """The mock raises overload (alert bit, torque off) 1.5 s after it started, mid-run: the
    firmware stops streaming, reports the hardware error, writes torque off."""
    mock_start(c, link, ctx, 0)
    recs, alert, fault = [], None, None
    while fault is None:
        line = link.readline(10)
        if line.startswith("T "):
            recs.append(dict(zip(T_FIELDS, map(int, line.split()[1:]))))
        elif line.startswith("ALERT"):
            alert = line
        elif line.startswith("FAULT"):
            fault = line
        else:
            raise Failure(f"unexpected: {line}")
    c.check(alert is not None and int(kv(alert).get("hardware_error", 0)) & 0x20,
            f"overload reported: {alert}")
    fv = kv(fault)
    c.check(fv.get("reason") == "alert" and fv.get("torque") == "off", f"fault: {fault}")
    c.check(len(recs) > 10, f"streamed {len(recs)} cycles first")
    for r in recs:
        r["kind"] = "T"
    check_stream_only(c, recs, ctx)
    link.expect(r"COUNTERS ")
    c.check(link.command("status", r"STATUS (.*)").group(0).count("state=fault") == 1, "fault")
    link.expect(r"COUNTERS ")
    link.command("quit", r"OK quit torque=off")
    ctx.mock.stop()
    ins, reps = parse_traffic(ctx.mock_log)
    first = next((n for n, r in enumerate(reps) if r[1] & 0x80), None)
    c.check(first is not None and len(ins) == len(reps), "the mock's alert reply is in its log")
    if first is not None and len(ins) == len(reps):
        after = [e[1:4] for e in ins[first + 1:]]
        c.check(after[:2] == [("read", 70, 1), ("write", 64, 0)],
                f"after the alert: hardware error read, torque off: {after}")
        c.check(not any(e[1] == "write" and e[2] == 116 for e in ins[first + 1:]),
                "no goal after the alert")
    return 0


def sc_mock_disconnect(c, link, ctx):
    """The bus goes dead 1.5 s after the mock started: timeout after retries, streaming stops,
    torque off cannot be confirmed (quit exits 1)."""
    mock_start(c, link, ctx, 0)
    recs, fault = read_telemetry(link, r"FAULT ")
    fv = kv(fault)
    c.check(fv.get("reason") == "timeout" and fv.get("torque") == "unknown", f"fault: {fault}")
    c.check(len(recs) > 10, f"streamed {len(recs)} cycles first")
    check_stream_only(c, recs, ctx)
    link.expect(r"COUNTERS ")
    link.command("quit", r"OK quit torque=unknown")
    return 1


def sc_mock_echo(c, link, ctx):
    """A half-duplex adapter's echo (the mock sends each instruction back before its reply):
    the bus layer skips it; the stream is exact, nothing is counted as an error."""
    mock_start(c, link, ctx, 60)
    allrecs, stopped = read_telemetry(link, r"STOPPED ")
    recs = [r for r in allrecs if r["kind"] == "T"]
    check_stream_only(c, recs, ctx, n_expected=60)
    sv = kv(stopped)
    c.check(sv.get("crc") == "0" and sv.get("status_errors") == "0" and sv.get("faults") == "0"
            and "torque=off" in stopped, f"echo skipped: {sv}")
    # Every instruction echoed: 12 bring-up + 2 per cycle + 2 per ramp step + torque off/read.
    c.check(int(sv.get("echoes", 0)) == 12 + 2 * 60 + 2 * 20 + 2,
            f"echoes counted by the bus layer: {sv.get('echoes')}")
    c.check(all(r["position"] in (r["goal"], p["goal"]) for r, p in zip(recs[1:], recs)),
            "positions read back through the echo")
    link.command("quit", r"OK quit torque=off")
    return 0


def sc_mock_late(c, link, ctx):
    """A slow servo (every reply 40 ms late): each cycle takes two replies, so slots are missed;
    the firmware counts them as late and each goal is still the profile's at its own slot."""
    mock_start(c, link, ctx, 15)
    allrecs, stopped = read_telemetry(link, r"STOPPED ", timeout=15)
    recs = [r for r in allrecs if r["kind"] == "T"]
    check_stream_only(c, recs, ctx, n_expected=15)
    gaps = [b["k"] - a["k"] for a, b in zip(recs, recs[1:])]
    # 80 ms of wall time per cycle; guest time runs slower than wall time when the host is
    # loaded (0.72..1 in docs/firmware.md section 4.2), so only "at least one slot skipped" is certain.
    c.check(all(g >= 2 for g in gaps), f"every cycle overran its slot: gaps {gaps}")
    sv = kv(stopped)
    c.check(int(sv.get("late", 0)) == recs[-1]["k"] + 1 - len(recs), f"late slots counted: {sv}")
    c.check(sv.get("timeouts") == "0", f"40 ms is inside the 100 ms margin: {sv}")
    link.command("quit", r"OK quit torque=off")
    return 0


SWEEP_PARAMS = {
    "kind": "sweep", "from": "-0.3", "to": "0.3", "speed": "0.5", "blend": "0.2",
    "half_sweeps": "0", "min": "-1.0", "max": "1.2", "dt_ms": "10", "baud": "1000000",
}


def sc_sweep(c, link, ctx):
    """The rig's other profile, a blended constant-speed sweep, back and forth: 200 cycles (one
    one-way sweep is 1.3 s) against the C profile and an independent evaluation of the first
    sweep; stop parks at the middle of the sweep."""
    ctx.params = SWEEP_PARAMS
    peer = boot_with_peer(c, link, ctx)
    configure(link, ctx, 200)
    link.command("start", r"OK start")
    link.expect(r"BRINGUP ok", timeout=5)
    link.expect(r"RUN ")
    allrecs, stopped = read_telemetry(link, r"STOPPED ")
    recs = [r for r in allrecs if r["kind"] == "T"]
    log, table = peer.snapshot()
    tail = check_stream(c, recs, ctx, peer_writes(log, 116), n_expected=200, tail_max=20)
    checked = sum(1 for r in recs if formula_goal(ctx, r["k"]) is not None)
    c.check(checked >= 120, f"{checked} samples checked against the independent sweep formula")
    g = [r["goal"] for r in recs]
    c.check(max(g) == ticks(0.3) and min(g) == ticks(-0.3), "turns exactly at from and to")
    c.check(tail and tail[-1] == ticks(0.0), f"stop parks at the middle: {tail[-1:]}")
    c.check("torque=off" in stopped and table[64] == 0, "torque off")
    link.command("quit", r"OK quit torque=off")
    return 0


SCENARIOS = {
    "selftest": (sc_selftest, "loopback", True),
    "watchdog_selftest": (sc_watchdog, "null", True),
    "boot": (sc_boot, "null", False),
    "watchdog": (sc_watchdog, "null", False),
    "run": (sc_run, "peer", False),
    "sweep": (sc_sweep, "peer", False),
    "crc": (sc_crc, "peer:corrupt_every=5", False),
    "alert": (sc_alert, "peer:alert_after=40", False),
    "model": (sc_model, "peer:model=1030", False),
    "vanish": (sc_vanish, "peer:vanish_after=30", False),
    "mock_run": (sc_mock_run, "mock:--baud:1000000:--ideal", False),
    "mock_plant": (sc_mock_plant, "mock", False),
    "mock_drop": (sc_mock_drop, "mock:--baud:1000000:--ideal:--fault:drop=7", False),
    "mock_corrupt": (sc_mock_corrupt, "mock:--fault:corrupt", False),
    "mock_echo": (sc_mock_echo, "mock:--baud:1000000:--ideal:--fault:echo", False),
    "mock_late": (sc_mock_late, "mock:--baud:1000000:--ideal:--fault:late=40", False),
    "mock_overload": (sc_mock_overload, "mock:--baud:1000000:--ideal:--fault:overload=1500", False),
    "mock_disconnect": (sc_mock_disconnect, "mock:--baud:1000000:--ideal:--fault:disconnect=1500",
                        False),
}


class Ctx:
    pass


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--machine", required=True)
    ap.add_argument("--elf", required=True)
    ap.add_argument("--scenario", required=True, choices=sorted(SCENARIOS))
    ap.add_argument("--cilium", help="the cilium tool (for the mock servo)")
    ap.add_argument("--expect", help="fw_expect helper (profile samples from common/)")
    ap.add_argument("--deadline", type=float, default=25.0, help="seconds for the whole run")
    ap.add_argument("--verbose", action="store_true", help="print the host-link log")
    a = ap.parse_args()

    if not os.path.exists(a.elf):
        print(f"SKIP: {a.elf} not built (cmake --preset firmware && cmake --build --preset "
              "firmware)")
        return SKIP
    if shutil.which("qemu-system-arm") is None:
        print("SKIP: qemu-system-arm not installed")
        return SKIP

    fn, bus, selftest = SCENARIOS[a.scenario]
    ctx = Ctx()
    ctx.board = a.machine.replace("-", "_")
    ctx.selftest = selftest
    ctx.args = a
    ctx.params = RUN_PARAMS
    c = Checks()
    log = []
    # Unix socket paths must stay under 108 bytes: /tmp rather than a long $TMPDIR.
    tmp = tempfile.mkdtemp(prefix="cilium-fw-", dir="/tmp" if os.path.isdir("/tmp") else None)
    qemu = None
    loop = None
    deadline = time.monotonic() + a.deadline
    # Hard deadline for everything, whatever blocks.
    timer = threading.Timer(a.deadline, lambda: qemu and qemu.kill())
    timer.daemon = True
    timer.start()
    try:
        qemu = Qemu(a.machine, a.elf, bus, tmp)
        if bus == "loopback":
            bsock = connect_unix(qemu.bus_sock, deadline)
            loop = Loopback(bsock)
            loop.start()
        elif bus.startswith("mock"):
            if not a.cilium or not os.path.exists(a.cilium):
                print(f"SKIP: cilium tool not built ({a.cilium})")
                return SKIP
            args = [x for x in bus.split(":")[1:] if x]
            # No inter-byte timeout: QEMU has no line timing (see docs/protocol.md section 8.3);
            # the traffic log is what the servo saw.
            ctx.mock_log = os.path.join(tmp, "traffic.log")
            args += ["--byte-gap-ms", "0", "--log", ctx.mock_log]
            ctx.mock = Mock(a.cilium, qemu.bus_sock, args, tmp)
        elif bus.startswith("peer"):
            faults = dict(f.split("=") for f in bus.split(":")[1:])
            ctx.peer = xl430_peer.Peer(qemu.bus_sock, deadline, faults)
            ctx.peer.connect()
            ctx.peer.start()
        lsock = connect_unix(qemu.link_sock, deadline)
        link = Link(lsock, log)
        expected_rc = fn(c, link, ctx)
        rc = qemu.wait_exit(max(1.0, min(5.0, deadline - time.monotonic())))
        c.check(rc is not None, "QEMU exited by itself (not killed)")
        if rc is not None:
            c.check(rc == expected_rc, f"QEMU exit code {rc} == {expected_rc}")
    except Failure as e:
        print(f"aborted: {e}", flush=True)
        c.failed += 1
    finally:
        timer.cancel()
        if getattr(ctx, "mock", None):
            ctx.mock.stop()
            if c.failed or a.verbose:
                print("---- mock ----")
                print(ctx.mock.log()[-2000:])
        if qemu:
            qemu.kill()
            if qemu.killed:
                c.check(False, "QEMU had to be killed")
    if c.failed or a.verbose:
        print("---- host link ----")
        print("\n".join(log if a.verbose else log[-60:]))
        if qemu:
            print("---- qemu ----")
            print(qemu.log()[-3000:])
    if os.environ.get("FW_E2E_KEEP"):
        print(f"kept {tmp}")
    else:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{c.passed} passed, {c.failed} failed")
    return 0 if c.failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
