#!/usr/bin/python3
"""An independent client of ogskel-server: Python stubs generated at test time
from skeletonizer.proto (python3 -m grpc_tools.protoc), the real server binary
on a free port, a generated cloud streamed in chunks; health and reflection
by raw calls (Debian's python3-grpcio has neither helper package).

Usage: python_client_test.py --server-bin BIN --proto-root DIR
Exit 77 (ctest: skipped) when grpc or grpc_tools is not importable.
"""
import argparse
import math
import os
import random
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import unittest

try:
    import grpc
    import grpc_tools.protoc  # noqa: F401  (checked here, run as a module below)
except ImportError as e:  # pragma: no cover
    print("skipping: %s (apt install python3-grpcio python3-grpc-tools)" % e)
    sys.exit(77)

ARGS = None
GEN = None  # temp dir holding the generated modules


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def generate_stubs(out):
    """Generates the Python modules of the three protos into `out`."""
    protos = os.path.join(out, "protos")
    # The paths of health.proto and reflection.proto would make a `grpc`
    # module shadowing grpcio: copy them to health/v1/ and reflection/v1alpha/
    # (their packages, and so the RPC paths, stay grpc.*).
    for name, version in (("health", "v1"), ("reflection", "v1alpha")):
        os.makedirs(os.path.join(protos, name, version))
        shutil.copy(os.path.join(ARGS.proto_root, "grpc", name, version, name + ".proto"),
                    os.path.join(protos, name, version, name + ".proto"))
    jobs = [
        (ARGS.proto_root, "ogskel/v1/skeletonizer.proto"),
        (protos, "health/v1/health.proto"),
        (protos, "reflection/v1alpha/reflection.proto"),
    ]
    # Debian's protoc 3.21 with grpc_python_plugin when there: grpc_tools
    # bundles protoc 3.5, which predates proto3 `optional` (JobOptions).
    protoc, plugin = shutil.which("protoc"), shutil.which("grpc_python_plugin")
    for root, proto in jobs:
        if protoc and plugin:
            cmd = [protoc, "--plugin=protoc-gen-grpc_python=" + plugin]
        else:
            cmd = [sys.executable, "-m", "grpc_tools.protoc"]
        cmd += ["-I" + root, "--python_out=" + out, "--grpc_python_out=" + out,
                os.path.join(root, proto)]
        subprocess.run(cmd, check=True)
    sys.path.insert(0, out)


def tube_cloud(n, seed=1):
    """n points on a noisy cylinder of radius 1 and length 20 along x, as
    little-endian float32 x, y, z (the wire format of SkeletonizeRequest.points)."""
    rng = random.Random(seed)
    xyz = []
    for _ in range(n):
        t = rng.uniform(0, 2 * math.pi)
        r = 1 + rng.gauss(0, 0.01)
        xyz += [rng.uniform(0, 20), r * math.cos(t), r * math.sin(t)]
    return struct.pack("<%df" % len(xyz), *xyz)


def components(n, edges):
    parent = list(range(n))

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for a, b in edges:
        parent[find(a)] = find(b)
    return len({find(i) for i in range(n)})


class PythonClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.port = free_port()
        cls.server = subprocess.Popen(
            [ARGS.server_bin, "--address=127.0.0.1:%d" % cls.port, "--workers=1",
             "--log-level=warn"])
        cls.channel = grpc.insecure_channel("127.0.0.1:%d" % cls.port)
        # Waits (bounded) for the connection: no sleeping.
        grpc.channel_ready_future(cls.channel).result(timeout=60)
        from ogskel.v1 import skeletonizer_pb2, skeletonizer_pb2_grpc
        cls.pb = skeletonizer_pb2
        cls.stub = skeletonizer_pb2_grpc.SkeletonizerStub(cls.channel)

    @classmethod
    def tearDownClass(cls):
        cls.channel.close()
        if cls.server.poll() is None:
            cls.server.kill()
            cls.server.wait()

    def requests(self, points, chunk_points=1000):
        pb = self.pb
        yield pb.SkeletonizeRequest(options=pb.JobOptions(
            client_job_id="python", expected_points=len(points) // 12, return_labels=True))
        step = 12 * chunk_points
        for i in range(0, len(points), step):
            yield pb.SkeletonizeRequest(points=points[i:i + step])

    def check_skeleton(self, r, n_points):
        n = len(r.weights)
        self.assertGreater(n, 0)
        self.assertEqual(len(r.positions), 3 * n)
        self.assertEqual(len(r.radii), n)
        self.assertEqual(len(r.edges) % 2, 0)
        edges = [(r.edges[i], r.edges[i + 1]) for i in range(0, len(r.edges), 2)]
        for a, b in edges:
            self.assertLess(a, b)
            self.assertLess(b, n)
        self.assertEqual(components(n, edges), 1)
        self.assertEqual(len(r.labels), n_points)
        self.assertTrue(all(l < n or l == 0xFFFFFFFF for l in r.labels))
        self.assertEqual(r.stats.points, n_points)
        self.assertIn("job-", r.job_id)

    def test_skeletonize(self):
        points = tube_cloud(4000)
        r = self.stub.Skeletonize(self.requests(points), timeout=120)
        self.check_skeleton(r, 4000)
        # A tube: one path.
        self.assertEqual(len(r.edges) // 2, len(r.weights) - 1)

    def test_skeletonize_stream_events(self):
        points = tube_cloud(3000, seed=2)
        events = list(self.stub.SkeletonizeStream(self.requests(points, 333), timeout=120))
        self.assertTrue(events[0].HasField("accepted"))
        self.assertTrue(events[-1].HasField("result"))
        for e in events[1:-1]:
            self.assertTrue(e.HasField("progress"))
        self.check_skeleton(events[-1].result, 3000)

    def test_invalid_stream(self):
        pb = self.pb
        with self.assertRaises(grpc.RpcError) as e:
            self.stub.Skeletonize(iter([pb.SkeletonizeRequest(points=b"\0" * 12)]), timeout=30)
        self.assertEqual(e.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)

    def test_server_info(self):
        info = self.stub.GetServerInfo(self.pb.GetServerInfoRequest(), timeout=30)
        self.assertTrue(info.version)
        self.assertEqual(info.workers, 1)
        self.assertGreater(info.limits.max_points, 0)

    def test_health(self):
        from health.v1 import health_pb2, health_pb2_grpc
        stub = health_pb2_grpc.HealthStub(self.channel)
        r = stub.Check(health_pb2.HealthCheckRequest(service=""), timeout=30)
        self.assertEqual(r.status, health_pb2.HealthCheckResponse.SERVING)

    def test_reflection_lists_the_service(self):
        from reflection.v1alpha import reflection_pb2, reflection_pb2_grpc
        stub = reflection_pb2_grpc.ServerReflectionStub(self.channel)
        responses = list(stub.ServerReflectionInfo(
            iter([reflection_pb2.ServerReflectionRequest(list_services="*")]), timeout=30))
        self.assertEqual(len(responses), 1)
        names = [s.name for s in responses[0].list_services_response.service]
        self.assertIn("ogskel.v1.Skeletonizer", names)

    def test_zz_sigterm_exits_zero(self):  # last (unittest sorts by name)
        self.server.send_signal(signal.SIGTERM)
        self.assertEqual(self.server.wait(timeout=120), 0)


class PythonTokenTest(unittest.TestCase):
    """A server with a bearer token: reflection needs it too (health does not)."""

    TOKEN = "py-T0ken.for.reflection"

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="ogskel_py_token_")
        token_file = os.path.join(cls.dir, "token")
        with open(token_file, "w") as f:
            f.write(cls.TOKEN + "\n")
        os.chmod(token_file, 0o600)
        # Port 0 and the port from the JSON start line: no free-port race.
        cls.server = subprocess.Popen(
            [ARGS.server_bin, "--address=127.0.0.1:0", "--workers=1", "--log-format=json",
             "--auth-token-file=" + token_file],
            stderr=subprocess.PIPE, text=True)
        port = None
        for line in cls.server.stderr:
            if '"event":"start"' in line:
                port = int(line.split('"port":')[1].split(",")[0])
                break
        if port is None:
            raise RuntimeError("the server did not start")
        # Keep reading its log, so that a full pipe never blocks it.
        threading.Thread(target=cls.server.stderr.read, daemon=True).start()
        cls.channel = grpc.insecure_channel("127.0.0.1:%d" % port)
        grpc.channel_ready_future(cls.channel).result(timeout=60)

    @classmethod
    def tearDownClass(cls):
        cls.channel.close()
        cls.server.kill()
        cls.server.wait()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def list_services(self, metadata):
        from reflection.v1alpha import reflection_pb2, reflection_pb2_grpc
        stub = reflection_pb2_grpc.ServerReflectionStub(self.channel)
        responses = list(stub.ServerReflectionInfo(
            iter([reflection_pb2.ServerReflectionRequest(list_services="*")]),
            timeout=30, metadata=metadata))
        return [s.name for r in responses for s in r.list_services_response.service]

    def test_reflection_needs_the_token(self):
        with self.assertRaises(grpc.RpcError) as e:
            self.list_services(())
        self.assertEqual(e.exception.code(), grpc.StatusCode.UNAUTHENTICATED)
        with self.assertRaises(grpc.RpcError) as e:
            self.list_services((("authorization", "Bearer wrong"),))
        self.assertEqual(e.exception.code(), grpc.StatusCode.UNAUTHENTICATED)
        names = self.list_services((("authorization", "Bearer " + self.TOKEN),))
        self.assertIn("ogskel.v1.Skeletonizer", names)

    def test_health_needs_no_token(self):
        from health.v1 import health_pb2, health_pb2_grpc
        r = health_pb2_grpc.HealthStub(self.channel).Check(
            health_pb2.HealthCheckRequest(service=""), timeout=30)
        self.assertEqual(r.status, health_pb2.HealthCheckResponse.SERVING)


def main():
    global ARGS
    parser = argparse.ArgumentParser()
    parser.add_argument("--server-bin", required=True)
    parser.add_argument("--proto-root", required=True)
    ARGS, rest = parser.parse_known_args()
    with tempfile.TemporaryDirectory(prefix="ogskel_py_") as gen:
        generate_stubs(gen)
        result = unittest.main(argv=[sys.argv[0]] + rest, exit=False).result
    sys.exit(0 if result.wasSuccessful() else 1)


if __name__ == "__main__":
    main()
