#!/bin/bash
# install_test.sh BUILD_DIR SOURCE_DIR: installs the build tree into a temp
# prefix, builds client/examples against it with find_package(ogskel), starts
# the installed ogskel-server on a free port and runs the example against it.
set -euo pipefail
build="$1"
src="$2"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/ogskel_install.XXXXXX")"
server_pid=""
cleanup() {
  if [ -n "$server_pid" ]; then kill -9 "$server_pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT

cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
test -x "$tmp/prefix/bin/ogskel-server"
test -x "$tmp/prefix/bin/ogskel"
test -f "$tmp/prefix/include/ogskel/client/client.h"

cmake -S "$src/client/examples" -B "$tmp/example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/example" >/dev/null

port="$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')"
"$tmp/prefix/bin/ogskel-server" --address="127.0.0.1:$port" --workers=1 --log-level=warn &
server_pid=$!
# Poll (bounded) until the server answers SERVING.
deadline=$((SECONDS + 60))
until "$tmp/prefix/bin/ogskel" health --server "127.0.0.1:$port" --timeout 1 >/dev/null 2>&1; do
  if ((SECONDS > deadline)) || ! kill -0 "$server_pid" 2>/dev/null; then
    echo "the server never became healthy" >&2
    exit 1
  fi
done

out="$("$tmp/example/ogskel_example" "127.0.0.1:$port")"
# A here-string, not `echo | head`: head exits after 3 lines, and under
# pipefail an echo still writing then dies of SIGPIPE and fails the test.
head -n 3 <<<"$out"
nodes="$(echo "$out" | sed -n 's/^nodes \([0-9]*\) edges \([0-9]*\)$/\1/p')"
edges="$(echo "$out" | sed -n 's/^nodes \([0-9]*\) edges \([0-9]*\)$/\2/p')"
[ -n "$nodes" ] && [ "$nodes" -gt 1 ] || { echo "no nodes" >&2; exit 1; }
[ "$edges" -eq $((nodes - 1)) ] || { echo "a tube should give a path" >&2; exit 1; }

kill -TERM "$server_pid"
wait "$server_pid"
server_pid=""
echo "install test ok: $nodes nodes, $edges edges"
