#!/bin/bash
# pip_install_test.sh SOURCE_DIR: `pip install --no-build-isolation ./python`
# as the README says (offline: setuptools, pybind11, protoc from Debian), into
# a temporary target, then the installed package skeletonizes a cloud and has
# its gRPC stubs.
set -euo pipefail
src="$1"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/ogskel_pip.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
# A copy, so the build's files stay out of the source tree.
cp -r "$src/python" "$src/core" "$src/client" "$src/proto" "$src/cmake" "$src/CMakeLists.txt" "$tmp/"
PIP_NO_INDEX=1 /usr/bin/python3 -m pip install --no-build-isolation --no-deps --quiet \
  --target "$tmp/site" "$tmp/python"
cd "$tmp"
PYTHONPATH="$tmp/site" /usr/bin/python3 - <<'PY'
import numpy as np
import ogskel
from ogskel.v1 import skeletonizer_pb2
assert "reeb_slab_width" in skeletonizer_pb2.JobOptions.DESCRIPTOR.fields_by_name
t = np.linspace(0, 10, 3000)
pts = np.stack([np.cos(t * 40) * 0.5, np.sin(t * 40) * 0.5, t], 1)
sk = ogskel.skeletonize(pts)
assert len(sk.nodes) > 1, sk
print("pip install test ok:", sk, ogskel.__file__)
PY
