#!/usr/bin/python3
"""Stalled uploads and idle connections against one ogskel-server process
(bench/RESULTS.md, "Stalled uploads and idle connections").

    bench/hardening.py [--server-bin build/bin/ogskel-server] [--cli build/bin/ogskel]
                       [--connections 3000] [--observe 180] [--server-flag=--x=y ...]

(a) Five uploads each announce JobOptions.expected_points = 17895697 (5 x 214.7 MB:
    the whole default 1 GiB budget) and then send nothing. Reported: the budget they
    hold (ServerInfo.memory_used_bytes), the server's RSS, the time from the last
    announcement until the budget is free again (--observe bounds the wait), and a
    real 20,000-point job sent at the same time with the CLI's default options: its
    exit code and wall time.
(b) --connections TCP connections that open HTTP/2 (client preface and an empty
    SETTINGS frame, as a gRPC channel does) and then say nothing, then as many that
    send nothing at all. Reported: the server's RSS and open file descriptors before,
    with all of them open, and after; the time until the server has closed every one.

Loopback only; the server runs with its defaults apart from --server-flag. Python's
grpcio (Debian python3-grpcio) sends the raw messages; nothing is asserted.
"""
import argparse
import json
import os
import selectors
import socket
import subprocess
import tempfile
import threading
import time

import grpc

ANNOUNCED = 17895697


def varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        out.append(b | (0x80 if n else 0))
        if not n:
            return bytes(out)


def options_message(expected):
    """SkeletonizeRequest{options: JobOptions{expected_points}} on the wire."""
    job = b"\x28" + varint(expected)  # field 5, varint
    return b"\x0a" + varint(len(job)) + job  # field 1, length-delimited


def memory_used(channel):
    """ServerInfo.memory_used_bytes (field 7) from a raw GetServerInfo."""
    call = channel.unary_unary("/ogskel.v1.Skeletonizer/GetServerInfo")
    data = call(b"", timeout=10)
    i = 0
    while i < len(data):
        key, i = read_varint(data, i)
        field, wire = key >> 3, key & 7
        if wire == 0:
            value, i = read_varint(data, i)
            if field == 7:
                return value
        elif wire == 2:
            length, i = read_varint(data, i)
            i += length
        else:
            raise ValueError("unexpected wire type %d" % wire)
    return 0


def read_varint(data, i):
    shift = value = 0
    while True:
        b = data[i]
        i += 1
        value |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return value, i


def proc_status(pid, field):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    return 0


def open_fds(pid):
    return len(os.listdir("/proc/%d/fd" % pid))


def start_server(binary, flags):
    proc = subprocess.Popen([binary, "--address=127.0.0.1:0", "--log-format=json"] + flags,
                            stderr=subprocess.PIPE, text=True)
    for line in proc.stderr:
        try:
            event = json.loads(line)
        except ValueError:
            continue
        if event.get("event") == "start":
            threading.Thread(target=proc.stderr.read, daemon=True).start()
            return proc, event["port"]
    raise RuntimeError("the server did not start")


def mib(kb):
    return "%.1f MiB" % (kb / 1024.0)


def stalled_uploads(args):
    server, port = start_server(args.server_bin, args.server_flag)
    address = "127.0.0.1:%d" % port
    channel = grpc.insecure_channel(address)
    grpc.channel_ready_future(channel).result(timeout=30)
    rss0 = proc_status(server.pid, "VmRSS")
    release = threading.Event()

    def stalled():
        yield options_message(ANNOUNCED)
        release.wait()  # nothing more: the upload stalls

    upload = channel.stream_unary("/ogskel.v1.Skeletonizer/Skeletonize")
    calls = [upload.future(stalled(), timeout=args.observe + 60) for _ in range(5)]
    while memory_used(channel) < 5 * 12 * ANNOUNCED:
        time.sleep(0.01)
    held_at = time.monotonic()
    held = memory_used(channel)
    rss_held = proc_status(server.pid, "VmRSS")

    # A real job beside them, with the CLI's defaults.
    work = tempfile.mkdtemp(prefix="ogskel_hardening_")
    subprocess.run([args.cli, "generate", "tree", "-o", os.path.join(work, "x.ply"), "--points",
                    "20000"], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    job = {}

    def real_job():
        t0 = time.monotonic()
        r = subprocess.run([args.cli, "skeletonize", os.path.join(work, "x.ply"), "-o",
                            os.path.join(work, "x.json"), "--server", address],
                           capture_output=True, text=True)
        job.update(code=r.returncode, seconds=time.monotonic() - t0, err=r.stderr.strip())

    runner = threading.Thread(target=real_job)
    runner.start()
    freed_after = None
    while time.monotonic() - held_at < args.observe:
        if memory_used(channel) == 0:
            freed_after = time.monotonic() - held_at
            break
        time.sleep(0.05)
    rss_after = proc_status(server.pid, "VmRSS")
    runner.join(timeout=args.observe + 600)
    codes = []
    for c in calls:
        try:
            c.result(timeout=5)
            codes.append("OK")
        except grpc.FutureTimeoutError:
            codes.append("still open")
        except grpc.RpcError as e:
            codes.append(e.code().name)
    release.set()
    channel.close()
    server.kill()
    server.wait()
    print("## (a) five stalled uploads, %s" % " ".join(args.server_flag or ["defaults"]))
    print("- budget held: %d bytes (of 1073741824)" % held)
    print("- server RSS: %s before, %s while held, %s after" % (mib(rss0), mib(rss_held),
                                                              mib(rss_after)))
    print("- budget free again after: %s" % ("%.2f s" % freed_after if freed_after is not None
                                             else "not within %d s" % args.observe))
    print("- the stalled calls ended with: %s" % ", ".join(codes))
    print("- a real 20,000-point job beside them, CLI defaults: exit %s after %.2f s%s" % (
        job.get("code"), job.get("seconds", -1),
        (" (%s)" % job["err"].splitlines()[-1]) if job.get("code") else ""))


def idle_connections(args):
    server, port = start_server(args.server_bin, args.server_flag)
    rss0, fds0 = proc_status(server.pid, "VmRSS"), open_fds(server.pid)
    print("## (b) %d idle connections, %s" % (args.connections,
                                                " ".join(args.server_flag or ["defaults"])))
    print("- server before: RSS %s, %d fds" % (mib(rss0), fds0))
    preface = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + b"\x00\x00\x00\x04\x00\x00\x00\x00\x00"
    for kind, hello in (("HTTP/2 opened (preface + SETTINGS)", preface), ("silent TCP", b"")):
        rss_before = proc_status(server.pid, "VmRSS")
        socks = []
        for _ in range(args.connections):
            s = socket.create_connection(("127.0.0.1", port))
            s.setblocking(False)
            if hello:
                s.sendall(hello)
            socks.append(s)
        opened = time.monotonic()
        time.sleep(1)  # let the server take them in before measuring
        rss_open, fds_open = proc_status(server.pid, "VmRSS"), open_fds(server.pid)
        sel = selectors.DefaultSelector()
        for s in socks:
            sel.register(s, selectors.EVENT_READ)
        open_count = len(socks)
        last_close = None
        while open_count and time.monotonic() - opened < args.observe:
            for key, _ in sel.select(timeout=0.5):
                try:
                    data = key.fileobj.recv(65536)
                except BlockingIOError:
                    continue
                except ConnectionResetError:
                    data = b""
                if data == b"":
                    sel.unregister(key.fileobj)
                    key.fileobj.close()
                    open_count -= 1
                    last_close = time.monotonic() - opened
        time.sleep(1)
        rss_after, fds_after = proc_status(server.pid, "VmRSS"), open_fds(server.pid)
        for s in socks:
            try:
                s.close()
            except OSError:
                pass
        print("- %s: RSS %s before, %s with all open (+%.1f KiB each), %d fds; %s; after: RSS %s, "
              "%d fds" % (
            kind, mib(rss_before), mib(rss_open), (rss_open - rss_before) / args.connections, fds_open,
            "all closed by the server after %.1f s" % last_close if open_count == 0
            else "%d still open after %d s" % (open_count, args.observe),
            mib(rss_after), fds_after))
    server.kill()
    server.wait()


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--server-bin", default="build/bin/ogskel-server")
    parser.add_argument("--cli", default="build/bin/ogskel")
    parser.add_argument("--connections", type=int, default=3000)
    parser.add_argument("--observe", type=int, default=180)
    parser.add_argument("--server-flag", action="append", default=[])
    parser.add_argument("--skip-uploads", action="store_true")
    parser.add_argument("--skip-connections", action="store_true")
    args = parser.parse_args()
    if not args.skip_uploads:
        stalled_uploads(args)
    if not args.skip_connections:
        idle_connections(args)


if __name__ == "__main__":
    main()
