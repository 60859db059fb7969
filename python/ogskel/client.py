"""Client: ogskel.skeletonize on an ogskel-server (gRPC, Debian's python3-grpcio).

The stubs in ogskel.v1 are generated from proto/ogskel/v1/skeletonizer.proto
when the package is built. Options are validated here first, by the same C++
code as local runs (ValueError before anything is sent), then sent as the
JobOptions fields of the same names; the points go relative to the origin
ogskel.skeletonize would use, and the server adds it back, so a remote result
is the local one.
"""
import random
import threading
import time

import grpc
import numpy as np

from . import _ogskel
from .errors import CancelledError, RemoteError
from .skeleton import Skeleton
from .v1 import skeletonizer_pb2 as pb
from .v1 import skeletonizer_pb2_grpc as pb_grpc

_RETRIED = (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.RESOURCE_EXHAUSTED)


def _read(path):
    with open(path, "rb") as f:
        return f.read()


def _error(err):
    """The Python exception for a failed call (grpc.RpcError)."""
    code, details = err.code(), err.details() or ""
    if code == grpc.StatusCode.INVALID_ARGUMENT:
        return ValueError(details)
    if code == grpc.StatusCode.DEADLINE_EXCEEDED:
        return TimeoutError(details or "deadline exceeded")
    if code == grpc.StatusCode.CANCELLED:
        return CancelledError(details or "cancelled")
    if code == grpc.StatusCode.UNAVAILABLE:
        return ConnectionError(details)
    if code == grpc.StatusCode.UNAUTHENTICATED:
        return PermissionError(details)
    return RemoteError(code.name, details)


class Client:
    """A connection to an ogskel service; thread-safe, one channel.

    target           "host:port", "dns:///name:port" or "ipv4:a:p,b:p" (round robin)
    tls              True for TLS with the system's roots (implied by tls_ca)
    tls_ca           PEM file of the CA(s) to trust instead
    tls_cert, tls_key  PEM client certificate and key, for mutual TLS
    tls_server_name  the name the server's certificate must carry, if not the host
    token_file       file holding the bearer token (trailing whitespace dropped)
    chunk_points     points per upload message (12 bytes each)
    """

    def __init__(self, target, tls=False, token_file=None, tls_ca=None, tls_cert=None,
                 tls_key=None, tls_server_name=None, chunk_points=65536):
        options = [("grpc.max_receive_message_length", 1 << 30),
                   ("grpc.max_send_message_length", 1 << 30),
                   ("grpc.lb_policy_name", "round_robin")]
        if tls_server_name:
            options.append(("grpc.ssl_target_name_override", tls_server_name))
        if tls or tls_ca or tls_cert or tls_key:
            creds = grpc.ssl_channel_credentials(
                root_certificates=_read(tls_ca) if tls_ca else None,
                private_key=_read(tls_key) if tls_key else None,
                certificate_chain=_read(tls_cert) if tls_cert else None)
            self._channel = grpc.secure_channel(target, creds, options=options)
        else:
            self._channel = grpc.insecure_channel(target, options=options)
        self._metadata = ()
        if token_file:
            token = _read(token_file).decode().rstrip()
            if not token:
                raise ValueError("%s: the token file is empty" % token_file)
            self._metadata = (("authorization", "Bearer " + token),)
        self._stub = pb_grpc.SkeletonizerStub(self._channel)
        self._chunk_points = max(1, int(chunk_points))
        self.target = target

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def server_info(self, timeout=10.0):
        """The server's ServerInfo (version, limits, load) as a dict."""
        try:
            info = self._stub.GetServerInfo(pb.GetServerInfoRequest(), timeout=timeout,
                                            metadata=self._metadata)
        except grpc.RpcError as e:
            raise _error(e) from None
        return {"version": info.version, "max_points": info.limits.max_points,
                "max_message_bytes": info.limits.max_message_bytes,
                "memory_budget_bytes": info.limits.memory_budget_bytes,
                "workers": info.workers, "queue_depth": info.queue_depth, "queued": info.queued,
                "running": info.running, "memory_used_bytes": info.memory_used_bytes}

    def skeletonize(self, points, timeout=60.0, cancel=None, job_id="", **options):
        """The Skeleton of `points` computed by the server: the same as
        ogskel.skeletonize(points, **options) gives locally.

        timeout  seconds for the whole call, retries of UNAVAILABLE and
                 RESOURCE_EXHAUSTED (with backoff, honouring the server's
                 grpc-retry-pushback-ms) included; TimeoutError after it
        cancel   a threading.Event: setting it cancels the call
                 (ogskel.CancelledError)
        job_id   free text naming the job in the server's log
        """
        fields = _ogskel.job_options(options)  # ValueError / TypeError before sending
        if not isinstance(points, np.ndarray):
            points = np.asarray(points, dtype=np.float64)
        local, origin = _ogskel.localize(points)
        message = pb.JobOptions(expected_points=len(local), client_job_id=job_id)
        for name, value in fields.items():
            field = pb.JobOptions.DESCRIPTOR.fields_by_name[name]
            if field.enum_type is not None:
                value = field.enum_type.values_by_name[
                    field.enum_type.name.upper() + "_" + value.upper()].number
            setattr(message, name, value)
        if any(origin):
            message.origin.x, message.origin.y, message.origin.z = origin
        data = np.ascontiguousarray(local, dtype="<f4").tobytes()
        step = 12 * self._chunk_points

        def requests():
            yield pb.SkeletonizeRequest(options=message)
            for start in range(0, len(data), step):
                yield pb.SkeletonizeRequest(points=data[start:start + step])

        deadline = time.monotonic() + timeout
        backoff = 0.1
        while True:
            if cancel is not None and cancel.is_set():
                raise CancelledError("cancelled")
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("deadline exceeded after retries")
            future = self._stub.Skeletonize.future(requests(), timeout=left,
                                                   metadata=self._metadata)
            try:
                response = self._wait(future, cancel)
                break
            except grpc.RpcError as e:
                if e.code() not in _RETRIED or time.monotonic() + backoff >= deadline:
                    raise _error(e) from None
                delay = backoff * random.uniform(0.8, 1.2)
                for key, value in e.trailing_metadata() or ():
                    if key == "grpc-retry-pushback-ms":
                        delay = min(int(value) / 1000.0, 10.0)
                if cancel is not None and cancel.wait(delay):
                    raise CancelledError("cancelled") from None
                if cancel is None:
                    time.sleep(delay)
                backoff = min(backoff * 2, 5.0)
        return self._to_skeleton(response)

    @staticmethod
    def _wait(future, cancel):
        if cancel is None:
            return future.result()
        done = threading.Event()
        future.add_done_callback(lambda _: done.set())
        while not done.is_set():
            if cancel.wait(0.02):
                future.cancel()
                raise CancelledError("cancelled")
        if future.cancelled():
            raise CancelledError("cancelled")
        return future.result()

    @staticmethod
    def _to_skeleton(r):
        n = len(r.weights)
        labels = None
        if len(r.labels):
            labels = np.asarray(r.labels, dtype=np.int64)
            labels[labels == 0xFFFFFFFF] = -1
        stats = {f.name: getattr(r.stats, f.name) for f in r.stats.DESCRIPTOR.fields
                 if not f.name.startswith("seconds_") or f.name == "seconds_total"}
        return Skeleton(np.asarray(r.positions, dtype=np.float64).reshape(n, 3),
                        np.asarray(r.edges, dtype=np.uint32).reshape(-1, 2),
                        np.asarray(r.radii, dtype=np.float64), np.asarray(r.weights, dtype=np.float64),
                        labels, stats)
