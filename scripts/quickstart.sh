#!/usr/bin/env bash
# ogskel developer entry point. Usage:
#   scripts/quickstart.sh demo   set up, build, make a sample scan, skeletonize it,
#                                write the skeleton (JSON) and a picture (PNG) to out/demo/
#   scripts/quickstart.sh test   set up, build, run the whole test suite, then run it
#                                again under AddressSanitizer + UndefinedBehaviorSanitizer,
#                                the server tests under ThreadSanitizer, and each
#                                fuzzer (tests/fuzz) for a few seconds
#   scripts/quickstart.sh setup  only install the Debian 12 packages that are missing
#                                and the npm test tools (tests/deploy/node_modules)
#   scripts/quickstart.sh build  set up (Debian packages) and build build/ (Release)
# Environment: OGSKEL_JOBS (parallel build/test jobs, default: nproc);
# OGSKEL_CMAKE_ARGS (extra CMake arguments for build/, e.g. -DOGSKEL_BUILD_TESTS=OFF,
# as the Dockerfile passes).
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(build-essential cmake ninja-build ccache pkg-config zlib1g-dev nlohmann-json3-dev liblzf-dev python3-grpcio python3-grpc-tools
  libabsl-dev libspdlog-dev libgtest-dev libgmock-dev
  libprotobuf-dev protobuf-compiler libgrpc++-dev protobuf-compiler-grpc libssl-dev
  prometheus-cpp-dev python3-dev pybind11-dev python3-numpy python3-protobuf)
# Only the tests need these (test certificates, the fuzzers, the deploy checks,
# pytest and `pip install ./python`):
# `build` and `demo`, and so the image's build stage, do without them.
TEST_PACKAGES=(openssl clang libclang-rt-14-dev nodejs python3-pytest python3-networkx python3-pip
  python3-setuptools python3-wheel)
JOBS="${OGSKEL_JOBS:-$(nproc)}"

log() { printf '\033[1m==> %s\033[0m\n' "$*" >&2; }

# install_missing PACKAGE...: apt-get install those not installed yet.
install_missing() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]} == 0)); then log "setup: all packages present"; return; fi
  log "setup: installing ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

setup() { install_missing "${PACKAGES[@]}"; }

# setup_test_tools: TEST_PACKAGES, and the npm tools the deploy tests use
# (tests/deploy/package.json, exact versions from its package-lock.json). Not
# part of `build`, so the image build needs neither npm nor the npm registry. Debian's `npm` package only when
# there is no npm at all: nodejs from nodesource ships its own and conflicts with it.
setup_test_tools() {
  install_missing "${TEST_PACKAGES[@]}"
  command -v npm >/dev/null || install_missing npm
  # npm ci writes node_modules/.package-lock.json; newer than the lock = up to date.
  if [ tests/deploy/node_modules/.package-lock.json -nt tests/deploy/package-lock.json ]; then
    return
  fi
  log "setup: npm ci --prefix tests/deploy"
  npm ci --prefix tests/deploy --no-audit --no-fund --loglevel=error >/dev/null
}

# build DIR [cmake args...]; BUILD_TARGET=name builds one target only.
build() {
  local dir="$1"; shift
  log "build: $dir"
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DOGSKEL_WERROR=ON "$@" >/dev/null
  cmake --build "$dir" -j "$JOBS" ${BUILD_TARGET:+--target "$BUILD_TARGET"}
}

# run_tests DIR [ctest args...]
run_tests() {
  local dir="$1"; shift
  log "test: $dir"
  ctest --test-dir "$dir" --output-on-failure -j "$JOBS" "$@"
}

# fuzz_findings DIR: what a failed fuzz stage found, last in the log (a long
# fuzzer log puts its report in the middle): the report lines and each
# input libFuzzer kept, in base64 (replay: base64 -d > x; build-fuzz/bin/NAME x).
fuzz_findings() {
  local dir="$1" f
  log "fuzz findings"
  grep -hE 'check failed|ERROR: |SUMMARY: |runtime error|Test unit written' \
    "$dir/Testing/Temporary/LastTest.log" | tail -n 20 || true
  for f in "$dir"/tests/fuzz/artifacts/*; do
    [[ -f "$f" ]] || continue
    echo "$(basename "$f") ($(stat -c %s "$f") bytes):"
    head -c 8192 "$f" | base64 -w 0
    echo
  done
}

demo() {
  setup
  build build
  local out=out/demo
  mkdir -p "$out"
  log "demo: generating a noisy scan of a branching tree with stray points"
  build/bin/ogskel generate tree -o "$out/tree.ply" --points 200000 --noise 0.02 --outliers 0.01 --seed 1
  log "demo: skeletonizing"
  build/bin/ogskel skeletonize "$out/tree.ply" -o "$out/tree.skeleton.json"
  build/bin/ogskel render "$out/tree.ply" "$out/tree.skeleton.json" -o "$out/tree.png"
  log "demo: wrote $out/tree.skeleton.json and $out/tree.png"
}

test_all() {
  setup
  setup_test_tools
  # Tests ON explicitly: a cached OGSKEL_CMAKE_ARGS=-DOGSKEL_BUILD_TESTS=OFF
  # build (the image's) must not leave build/ without tests.
  build build -DOGSKEL_BUILD_TESTS=ON
  run_tests build
  # The same suite under ASan + UBSan (Debug-free: -O2 keeps it quick, -g for traces).
  build build-asan -DOGSKEL_SANITIZE=ON -DOGSKEL_BUILD_BENCH=OFF
  # A failing test is run once more (--repeat until-pass:2): Debian's gRPC 1.51
  # has shown a rare double free inside its own completion-queue teardown
  # (grpc_cq_internal_unref, gRPC threads only) under ASan; a real bug fails
  # twice.
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp" \
    run_tests build-asan --repeat until-pass:2
  # The server tests under ThreadSanitizer. Debian's gRPC/protobuf/Abseil are
  # not instrumented; tests/server/tsan.supp hides reports inside them only.
  BUILD_TARGET=server_tests build build-tsan -DOGSKEL_TSAN=ON -DOGSKEL_BUILD_BENCH=OFF
  TSAN_OPTIONS="suppressions=$PWD/tests/server/tsan.supp halt_on_error=1" \
    run_tests build-tsan -R '^server_tests[.]'
  # The libFuzzer harnesses (tests/fuzz, clang + ASan + UBSan): a short run of
  # each over its seed corpus; any crash, leak or sanitizer report fails.
  CC=clang CXX=clang++ BUILD_TARGET=ogskel_fuzzers build build-fuzz -DOGSKEL_FUZZ=ON -DOGSKEL_BUILD_BENCH=OFF
  run_tests build-fuzz -L fuzz || { fuzz_findings build-fuzz; return 1; }
  log "test: all suites passed"
}

case "${1:-}" in
  setup) setup; setup_test_tools ;;
  build)
    setup
    # OGSKEL_CMAKE_ARGS is split on spaces on purpose: several -D arguments.
    # shellcheck disable=SC2086
    build build ${OGSKEL_CMAKE_ARGS:-}
    ;;
  demo) demo ;;
  test) test_all ;;
  *) sed -n '2,13p' "$0" >&2; exit 2 ;;
esac
