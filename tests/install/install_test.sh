#!/bin/bash
# install_test.sh BUILD_DIR SOURCE_DIR: the installed package without the
# service's development packages:
#  1. BUILD_DIR installed into a prefix; a core-only consumer built with
#     find_package(ogskel COMPONENTS core) while gRPC and protobuf cannot be
#     found, and with pkg-config (ogskel.pc);
#  2. a BUILD_SHARED_LIBS=ON build (no service) installed into another
#     prefix: shared libraries, the consumer linked to them, the installed CLI
#     running from its RPATH.
set -euo pipefail
build="$1"
src="$2"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/ogskel_core_install.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
jobs="${OGSKEL_JOBS:-2}"
no_grpc=(-DCMAKE_DISABLE_FIND_PACKAGE_gRPC=ON -DCMAKE_DISABLE_FIND_PACKAGE_Protobuf=ON)

"$build/bin/ogskel" generate tree -o "$tmp/tree.ply" --points 20000 --quiet

cmake --install "$build" --prefix "$tmp/static" >/dev/null
for f in include/ogskel/formats/point_cloud_io.h include/ogskel/options/option_table.h \
         share/doc/ogskel/LICENSE; do
  test -f "$tmp/static/$f" || { echo "not installed: $f" >&2; exit 1; }
done
cmake -S "$src/tests/install/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/static" "${no_grpc[@]}" >/dev/null
cmake --build "$tmp/consumer" >/dev/null
"$tmp/consumer/consumer" "$tmp/tree.ply" "$tmp/a.json"

# pkg-config, relocated: the file finds its prefix from where it is.
export PKG_CONFIG_PATH="$tmp/static/lib/pkgconfig"
# shellcheck disable=SC2046
c++ -std=c++20 -O1 "$src/tests/install/consumer/main.cpp" -o "$tmp/pc_consumer" \
  $(pkg-config --cflags --libs ogskel)
"$tmp/pc_consumer" "$tmp/tree.ply" "$tmp/b.json"
cmp "$tmp/a.json" "$tmp/b.json"

cmake -S "$src" -B "$tmp/shared-build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON \
  -DOGSKEL_BUILD_SERVICE=OFF -DOGSKEL_BUILD_TESTS=OFF -DOGSKEL_BUILD_BENCH=OFF \
  -DOGSKEL_BUILD_PYTHON=OFF "${no_grpc[@]}" >/dev/null
cmake --build "$tmp/shared-build" -j "$jobs" >/dev/null
cmake --install "$tmp/shared-build" --prefix "$tmp/shared" >/dev/null
for lib in core formats options synthetic; do
  test -f "$tmp/shared/lib/libogskel_$lib.so" || { echo "no shared libogskel_$lib.so" >&2; exit 1; }
done
"$tmp/shared/bin/ogskel" skeletonize "$tmp/tree.ply" -o "$tmp/c.json" --quiet
cmp "$tmp/a.json" "$tmp/c.json"
cmake -S "$src/tests/install/consumer" -B "$tmp/shared-consumer" -G Ninja \
  -DCMAKE_PREFIX_PATH="$tmp/shared" "${no_grpc[@]}" >/dev/null
cmake --build "$tmp/shared-consumer" >/dev/null
# ldd's output is read whole first: under pipefail, `ldd | grep -q` fails at
# random when grep exits at the first match and ldd gets SIGPIPE.
consumer_libs="$(ldd "$tmp/shared-consumer/consumer")"
grep -q "libogskel_core.so" <<<"$consumer_libs" \
  || { echo "the consumer did not link the shared core" >&2; exit 1; }
LD_LIBRARY_PATH="$tmp/shared/lib" "$tmp/shared-consumer/consumer" "$tmp/tree.ply" "$tmp/d.json"
cmp "$tmp/a.json" "$tmp/d.json"
echo "core install test ok: find_package COMPONENTS core without gRPC, pkg-config, shared libraries"
