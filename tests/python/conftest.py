"""Fixtures of the ogskel Python package's tests: an ogskel-server on a port of
its own choosing (read from its JSON start line), and test clouds."""
import json
import os
import subprocess
import time

import numpy as np
import pytest

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="session")
def server():
    """The address of a running ogskel-server (OGSKEL_SERVER_BIN), stopped at the end."""
    binary = os.environ.get("OGSKEL_SERVER_BIN")
    if not binary:
        pytest.skip("OGSKEL_SERVER_BIN not set (built without the service)")
    log = open(os.path.join(os.environ.get("TMPDIR", "/tmp"), "ogskel-pytest-server-%d.log"
                            % os.getpid()), "w+")
    proc = subprocess.Popen([binary, "--address=127.0.0.1:0", "--log-format=json", "--workers=2",
                             "--max-points=1000000"], stdout=log, stderr=subprocess.STDOUT)
    port = None
    deadline = time.monotonic() + 60
    while port is None and time.monotonic() < deadline and proc.poll() is None:
        log.seek(0)
        for line in log:
            try:
                entry = json.loads(line)
            except ValueError:
                continue
            if entry.get("event") == "start" and entry.get("port"):
                port = int(entry["port"])
        time.sleep(0.01)
    if port is None:
        proc.kill()
        pytest.fail("ogskel-server did not start")
    yield "127.0.0.1:%d" % port
    proc.terminate()
    proc.wait(timeout=60)
    log.close()


def tree_cloud(n=20000, seed=1):
    """A branching tube (a trunk and two branches) sampled with noise, float32."""
    rng = np.random.default_rng(seed)
    parts = []
    for start, end in (((0, 0, 0), (0, 0, 10)), ((0, 0, 6), (4, 0, 12)), ((0, 0, 6), (-4, 0, 12))):
        start, end = np.array(start, float), np.array(end, float)
        t = rng.random(n // 3)
        angle = rng.random(n // 3) * 2 * np.pi
        axis = (end - start) / np.linalg.norm(end - start)
        u = np.cross(axis, [0, 1, 0])
        u /= np.linalg.norm(u)
        v = np.cross(axis, u)
        r = 0.5 + rng.normal(0, 0.01, n // 3)
        parts.append(start + np.outer(t, end - start) + (np.cos(angle) * r)[:, None] * u
                     + (np.sin(angle) * r)[:, None] * v)
    pts = np.concatenate(parts)
    pts -= np.round((pts.min(0) + pts.max(0)) / 2)  # centred: its own origin is 0
    return (np.round(pts * 2**20) / 2**20).astype(np.float32)  # exact + any whole shift


@pytest.fixture
def tree():
    return tree_cloud()
