#!/usr/bin/env python3
"""What a viewer of `saltation serve` costs: the simulation's steps per second with no viewer and
with one that reads every frame, and the frames per second that viewer gets.

  scripts/serve-bench.py BUILD/saltation [SCENE] [--size 1280x384] [--seconds 10] [--fps 25]
                         [--cycles 3] [--warmup 5] [--set KEY=VALUE ...]

The viewer is a minimal WebSocket client (standard library only) that reads and counts frames as
fast as they come; a browser would also decode and draw them. Without a viewer the rate comes from
two brief looks at the status (one status message each), `seconds` apart. The two alternate,
`cycles` times (no viewer, viewer, no viewer, ...): the run's own rate drifts as its grains settle
or take off, and each watched interval is compared with the unwatched ones on either side of it.
The slowdown is given as the mean over the cycles with its standard error.
"""
import argparse
import base64
import json
import os
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time


class Viewer:
    def __init__(self, port, target):
        self.s = socket.create_connection(("127.0.0.1", port), timeout=30)
        key = base64.b64encode(os.urandom(16)).decode()
        self.s.sendall((f"GET {target} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                        f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                        "Sec-WebSocket-Version: 13\r\n\r\n").encode())
        self.buf = b""
        while b"\r\n\r\n" not in self.buf:
            self.buf += self.s.recv(4096)
        head, self.buf = self.buf.split(b"\r\n\r\n", 1)
        if b" 101 " not in head.split(b"\r\n")[0]:
            raise RuntimeError(head.decode(errors="replace"))

    def _need(self, n):
        while len(self.buf) < n:
            chunk = self.s.recv(1 << 20)
            if not chunk:
                raise EOFError
            self.buf += chunk

    def message(self):
        """(opcode, payload) of the next message (unfragmented: the server sends whole ones)."""
        self._need(2)
        op, n = self.buf[0] & 0x0F, self.buf[1] & 0x7F
        at = 2
        if n == 126:
            self._need(4)
            n, at = struct.unpack(">H", self.buf[2:4])[0], 4
        elif n == 127:
            self._need(10)
            n, at = struct.unpack(">Q", self.buf[2:10])[0], 10
        self._need(at + n)
        payload, self.buf = self.buf[at:at + n], self.buf[at + n:]
        return op, payload

    def status(self):
        while True:
            op, payload = self.message()
            if op == 1:
                j = json.loads(payload)
                if "steps" in j:
                    return j

    def close(self):
        self.s.close()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("scene", nargs="?", default="assets/scenes/onset.toml")
    ap.add_argument("--size", default="1280x384")
    ap.add_argument("--seconds", type=float, default=10)
    ap.add_argument("--cycles", type=int, default=3)
    ap.add_argument("--warmup", type=float, default=5,
                    help="wall seconds before the first interval (the bed loaded, the run under way)")
    ap.add_argument("--set", action="append", default=[], help="a scene override, as for serve")
    ap.add_argument("--fps", default="25", help="frames per wall second to the page (serve --fps)")
    a = ap.parse_args()
    out = tempfile.mkdtemp(prefix="saltation-serve-bench-")
    log = open(os.path.join(out, "log"), "w+")
    p = subprocess.Popen([a.binary, "serve", a.scene, "--port", "0", "--size", a.size, "--fps", a.fps,
                          "--out", out] + [x for kv in a.set for x in ("--set", kv)],
                         stdout=log, stderr=subprocess.STDOUT)
    try:
        url = None
        for _ in range(3000):
            log.seek(0)
            m = re.search(r"http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]{32})", log.read())
            if m:
                url = m
                break
            time.sleep(0.1)
        if not url:
            sys.exit("no URL:\n" + open(os.path.join(out, "log")).read())
        port, target = int(url.group(1)), "/ws?token=" + url.group(2)

        def look():
            v = Viewer(port, target)
            s = v.status()
            v.close()
            return time.monotonic(), s["steps"]

        def unwatched():
            w0, n0 = look()
            time.sleep(a.seconds)
            w1, n1 = look()
            return (n1 - n0) / (w1 - w0)

        def watched():
            v = Viewer(port, target)
            v.status()
            frames, start = 0, time.monotonic()
            s0 = None
            while time.monotonic() - start < a.seconds:
                op, payload = v.message()
                if op == 2:
                    frames += 1
                elif op == 1 and s0 is None:
                    s0 = (time.monotonic(), json.loads(payload)["steps"])
            t1, n2 = time.monotonic(), v.status()["steps"]
            v.close()
            return (n2 - s0[1]) / (t1 - s0[0]), frames / (t1 - start)

        time.sleep(a.warmup)
        idle = [unwatched()]
        slow, fps = [], []
        for _ in range(a.cycles):
            rate, f = watched()
            idle.append(unwatched())
            slow.append(1 - rate / (0.5 * (idle[-2] + idle[-1])))
            fps.append(f)
        n = len(slow)
        mean = sum(slow) / n
        err = (sum((x - mean) ** 2 for x in slow) / (n - 1) / n) ** 0.5 if n > 1 else float("nan")
        print(f"scene {a.scene} {' '.join(a.set)}, frames {a.size} at --fps {a.fps}, {a.cycles} cycles of "
              f"{a.seconds:g} s unwatched and {a.seconds:g} s watched")
        print("no viewer:  " + " ".join(f"{r:.0f}" for r in idle) + " steps/s")
        print("slower:     " + " ".join(f"{100 * x:+.1f}" for x in slow) + " %")
        print(f"one viewer: {100 * mean:+.1f} ± {100 * err:.1f} % slower (mean ± standard error), "
              f"{sum(fps) / n:.1f} frames/s received")
    finally:
        p.send_signal(signal.SIGTERM)
        p.wait()
        log.close()
        shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
