#!/usr/bin/python3
"""gen_stubs.py PROTO_ROOT OUT: writes the Python messages and gRPC stubs of
ogskel/v1/skeletonizer.proto into OUT/ogskel/v1/ (the `ogskel` package's own
`v1` subpackage, which is where protoc's `from ogskel.v1 import ...` looks).

Uses Debian's protoc (protobuf-compiler 3.21) with grpc_python_plugin
(protobuf-compiler-grpc): python3-grpc-tools bundles protoc 3.5, which
predates proto3 `optional`. Used by CMake (the build tree) and setup.py
(pip install)."""
import os
import shutil
import subprocess
import sys


def generate(proto_root, out):
    protoc = shutil.which("protoc") or "/usr/bin/protoc"
    plugin = shutil.which("grpc_python_plugin") or "/usr/bin/grpc_python_plugin"
    os.makedirs(os.path.join(out, "ogskel", "v1"), exist_ok=True)
    subprocess.run(
        [protoc, "-I" + proto_root, "--python_out=" + out, "--grpc_python_out=" + out,
         "--plugin=protoc-gen-grpc_python=" + plugin,
         os.path.join(proto_root, "ogskel", "v1", "skeletonizer.proto")],
        check=True)
    init = os.path.join(out, "ogskel", "v1", "__init__.py")
    with open(init, "w") as f:
        f.write('"""Generated from proto/ogskel/v1/skeletonizer.proto (gen_stubs.py)."""\n')


if __name__ == "__main__":
    generate(sys.argv[1], sys.argv[2])
