"""Helpers of the ROS 2 tests: a loopback-only Cyclone DDS domain, the node as a process, a probe.

Every test gets its own random ``ROS_DOMAIN_ID`` and a ``CYCLONEDDS_URI`` that
binds Cyclone to the loopback interface (``lo``), multicast off, with
127.0.0.1 as the only peer: nothing leaves the machine.  Loops are bounded and
every wait has a generous hang guard (no wall-clock assertion).
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time

from conftest import ROOT

LOOPBACK_URI = (
    "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/>"
    "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
    "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>40"
    "</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
    "</Domain></CycloneDDS>")
HANG_GUARD = 600.0      # seconds: only to end a hung test, never a speed requirement


def loopback_env(monkeypatch=None) -> dict:
    """The environment of a fresh loopback-only domain (also set in this process)."""
    env = {"CYCLONEDDS_URI": LOOPBACK_URI, "ROS_DOMAIN_ID": str(random.randint(1, 230)),
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    if monkeypatch is not None:
        for key in ("CYCLONEDDS_URI", "ROS_DOMAIN_ID"):
            monkeypatch.setenv(key, env[key])
    return env


def lfcs_process(env, *args, stdout=subprocess.DEVNULL) -> subprocess.Popen:
    """``lfcs ARGS`` started in the background, stderr piped."""
    return subprocess.Popen([sys.executable, "-m", "lfcs.cli.main", *map(str, args)],
                            env={**os.environ, **env}, stdin=subprocess.DEVNULL,
                            stdout=stdout, stderr=subprocess.PIPE, text=True)


def wait_ready(proc: subprocess.Popen, needle: str = "ready") -> list[str]:
    """Read ``proc``'s stderr until a line holds ``needle``; the lines read so far."""
    lines, end = [], time.monotonic() + HANG_GUARD
    while time.monotonic() < end:
        line = proc.stderr.readline()
        if not line:
            raise AssertionError(f"process ended before {needle!r}: {''.join(lines)}")
        lines.append(line)
        if needle in line:
            return lines
    raise AssertionError(f"no {needle!r} within the hang guard: {''.join(lines)}")


def interrupt(proc: subprocess.Popen, sig=signal.SIGINT) -> tuple[int, str]:
    """Send ``sig``; the exit code and the rest of stderr."""
    proc.send_signal(sig)
    err = proc.communicate(timeout=HANG_GUARD)[1]
    return proc.returncode, err


def wait_until(condition, poll=None, guard: float = HANG_GUARD) -> bool:
    """Call ``poll()`` until ``condition()`` holds (bounded by the hang guard)."""
    end = time.monotonic() + guard
    while time.monotonic() < end:
        if poll is not None:
            poll()
        if condition():
            return True
        time.sleep(0.05)
    return False


class Probe:
    """An in-process ROS 2 client: takes /lfcs/pose, /lfcs/status and /map, sends /initialpose."""

    def __init__(self):
        from lfcs.io.ros2 import msgs
        from lfcs.io.ros2.dds import DEFAULT, Participant

        self.msgs = msgs
        self.p = Participant()
        self.pose = self.p.reader("/lfcs/pose", msgs.PoseWithCovarianceStamped, 5000)
        self.status = self.p.reader("/lfcs/status", msgs.String, 5000)
        self.tf = self.p.reader("/tf", msgs.TFMessage, 5000)
        self.grid = self.p.reader("/map", msgs.OccupancyGrid, 1, latched=True)
        self.initial = self.p.writer("/initialpose", msgs.PoseWithCovarianceStamped, DEFAULT)
        self.poses, self.statuses, self.transforms, self.maps = [], [], [], []

    def poll(self) -> None:
        m = self.msgs
        self.poses += [s for s in self.pose.take(N=5000) if isinstance(s, m.PoseWithCovarianceStamped)]
        self.statuses += [s for s in self.status.take(N=5000) if isinstance(s, m.String)]
        self.transforms += [s for s in self.tf.take(N=5000) if isinstance(s, m.TFMessage)]
        self.maps += [s for s in self.grid.take(N=1) if isinstance(s, m.OccupancyGrid)]

    def close(self) -> None:
        self.p.close()


def websocket_text_frames(port: int, subprotocol: str = "foxglove.sdk.v1", seconds=5.0):
    """The JSON text frames a WebSocket server on 127.0.0.1:``port`` sends in ``seconds``."""
    import base64
    import json
    import socket

    sock = socket.create_connection(("127.0.0.1", port), timeout=1.0)
    key = base64.b64encode(os.urandom(16)).decode()
    sock.sendall((f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                  f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                  f"Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: {subprotocol}\r\n\r\n"
                  ).encode())
    data, end = b"", time.monotonic() + seconds
    while time.monotonic() < end:
        try:
            chunk = sock.recv(1 << 16)
        except socket.timeout:
            continue
        if not chunk:
            break
        data += chunk
    sock.close()
    head, _, data = data.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 101"), head
    frames, i = [], 0
    while i + 2 <= len(data):                  # server frames: unmasked
        opcode, n = data[i] & 0x0F, data[i + 1] & 0x7F
        i += 2
        if n == 126:
            n, i = int.from_bytes(data[i:i + 2], "big"), i + 2
        elif n == 127:
            n, i = int.from_bytes(data[i:i + 8], "big"), i + 8
        if i + n > len(data):
            break
        if opcode == 1:
            frames.append(json.loads(data[i:i + n]))
        i += n
    return frames

