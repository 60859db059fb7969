#!/usr/bin/env bash
# bench/run.sh: build ogskel in Release and regenerate every benchmark figure.
#
#   bash bench/run.sh
#
# Writes (all git-ignored, under bench/out/):
#   results.jsonl     one ogskel_bench line per case
#   results.md        the Markdown tables (paste into bench/RESULTS.md)
#   cli_dragon.json   hyperfine export (when hyperfine is installed)
#   skeletons/*.json  skeletons of the real shapes written by `ogskel skeletonize`
#   pictures/*.png    `ogskel render` of each real shape with its skeleton
#   logs/             stderr of failed cases
#   service.md        service_bench tables (when the gRPC service is built)
#
# Environment (all optional):
#   BUILD_DIR      build tree (default: build)
#   CMAKE_ARGS     extra configure arguments, e.g. "-DOGSKEL_BUILD_SERVICE=OFF"
#   BUILD_TARGETS  build only these targets (default: everything, `cmake --build`)
#   OGSKEL_DATA    folder of real scans (default: ../shared/data); skipped if absent
#   REPEAT         repeats per case, medians reported (default 3)
#   SIZES          synthetic sizes (default "10000 100000 1000000 10000000")
#   SHAPES         synthetic shapes (default "tree tube")
#   CASE_TIMEOUT   seconds before a case is abandoned (default 900)
#   SKIP_BUILD=1   use the binaries already in BUILD_DIR
#   SKIP_SERVICE=1 skip service_bench (skipped anyway when it was not built,
#                  e.g. with -DOGSKEL_BUILD_SERVICE=OFF)
#   SERVICE_ARGS   extra service_bench arguments, e.g. "--jobs 40 --levels 1,8"
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
BUILD_DIR="${BUILD_DIR:-build}"
DATA_DIR="${OGSKEL_DATA:-$ROOT/../shared/data}"
REPEAT="${REPEAT:-3}"
SIZES="${SIZES:-10000 100000 1000000 10000000}"
SHAPES="${SHAPES:-tree tube}"
CASE_TIMEOUT="${CASE_TIMEOUT:-900}"
OUT="$ROOT/bench/out"
DRAGON="stanford_dragon_vrip_sampled_1M.ply"

log() { printf '[bench] %s\n' "$*" >&2; }

# --- build -------------------------------------------------------------------
if [[ "${SKIP_BUILD:-0}" != 1 ]]; then
  # shellcheck disable=SC2086
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-}
  if [[ -n "${BUILD_TARGETS:-}" ]]; then
    # shellcheck disable=SC2086
    cmake --build "$BUILD_DIR" --target ${BUILD_TARGETS}
  else
    cmake --build "$BUILD_DIR"
  fi
fi
BENCH="$BUILD_DIR/bin/ogskel_bench"
CLI="$BUILD_DIR/bin/ogskel"
for exe in "$BENCH" "$CLI"; do
  [[ -x "$exe" ]] || { log "missing $exe (build failed?)"; exit 1; }
done

LOAD_START="$(cut -d' ' -f1-3 /proc/loadavg)"
rm -rf "$OUT"
mkdir -p "$OUT/skeletons" "$OUT/pictures" "$OUT/logs"
JSONL="$OUT/results.jsonl"
: >"$JSONL"

# run_case GROUP NAME ARGS...: one ogskel_bench process; its JSON line gets a
# "group" field. A failure or timeout is recorded as a line with "error".
run_case() {
  local group="$1" name="$2"
  shift 2
  log "$group: $name"
  local line rc=0
  line="$(timeout "$CASE_TIMEOUT" "$BENCH" "$@" --repeat "$REPEAT" --name "$name" \
          2>"$OUT/logs/$name.err")" || rc=$?
  if [[ $rc -eq 0 && -n "$line" ]]; then
    printf '{"group": "%s", %s\n' "$group" "${line#\{}" >>"$JSONL"
    rm -f "$OUT/logs/$name.err"
  else
    local why="exit $rc"
    [[ $rc -eq 124 ]] && why="timeout after ${CASE_TIMEOUT} s"
    log "  FAILED ($why), see $OUT/logs/$name.err"
    printf '{"group": "%s", "case": "%s", "error": "%s"}\n' "$group" "$name" "$why" >>"$JSONL"
  fi
}

# --- synthetic scans (generated in-process) ----------------------------------
for shape in $SHAPES; do
  for n in $SIZES; do
    run_case synthetic "${shape}_${n}" synthetic --shape "$shape" --points "$n"
  done
done
for shape in $SHAPES; do
  run_case k10 "${shape}_1000000_k10" synthetic --shape "$shape" --points 1000000 --k 10
done

# --- real shapes ---------------------------------------------------------------
shopt -s nullglob
REAL=()
if [[ -d "$DATA_DIR" ]]; then
  REAL=("$DATA_DIR"/*.ply)
  [[ ${#REAL[@]} -eq 0 ]] && log "no .ply files in $DATA_DIR: real shapes skipped"
else
  log "$DATA_DIR absent: real shapes skipped"
fi
for f in "${REAL[@]}"; do
  run_case real "$(basename "$f" .ply)" file "$f"
done
if [[ -f "$DATA_DIR/$DRAGON" ]]; then
  run_case k10 "$(basename "$DRAGON" .ply)_k10" file "$DATA_DIR/$DRAGON" --k 10
fi

# --- whole CLI run on the 1M dragon ------------------------------------------
CLI_TOOL="" CLI_MEDIAN="" CLI_MIN="" CLI_MAX="" CLI_RUNS="" CLI_CPU=""
if [[ -f "$DATA_DIR/$DRAGON" ]]; then
  runs=$(( REPEAT < 3 ? 3 : REPEAT ))
  cmd="$CLI skeletonize $DATA_DIR/$DRAGON -o /tmp/ogskel_bench_dragon.json -q"
  if command -v hyperfine >/dev/null; then
    log "CLI: hyperfine --runs $runs"
    hyperfine --warmup 1 --runs "$runs" --export-json "$OUT/cli_dragon.json" "$cmd" >&2
    read -r CLI_MEDIAN CLI_MIN CLI_MAX CLI_CPU < <(python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))["results"][0]
print(r["median"], r["min"], r["max"], r["user"] + r["system"])' "$OUT/cli_dragon.json")
    CLI_TOOL="hyperfine, 1 warm-up + $runs runs"
  else
    log "CLI: /usr/bin/time loop, $runs runs (hyperfine not installed)"
    $cmd  # warm-up (page cache)
    times=()
    for _ in $(seq "$runs"); do
      times+=("$( { /usr/bin/time -f %e $cmd; } 2>&1 >/dev/null | tail -n1)")
    done
    read -r CLI_MEDIAN CLI_MIN CLI_MAX < <(printf '%s\n' "${times[@]}" | sort -g |
      awk '{v[NR]=$1} END {m = NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2; print m, v[1], v[NR]}')
    CLI_TOOL="/usr/bin/time -f %e, 1 warm-up + $runs runs"
  fi
  CLI_RUNS="$runs"
  rm -f /tmp/ogskel_bench_dragon.json
fi

# --- skeletons and pictures of the real shapes --------------------------------
for f in "${REAL[@]}"; do
  name="$(basename "$f" .ply)"
  log "render: $name"
  if "$CLI" skeletonize "$f" -o "$OUT/skeletons/$name.skeleton.json" -q 2>"$OUT/logs/$name.cli.err" &&
     "$CLI" render "$f" "$OUT/skeletons/$name.skeleton.json" -o "$OUT/pictures/$name.png" \
       2>>"$OUT/logs/$name.cli.err"; then
    rm -f "$OUT/logs/$name.cli.err"
  else
    log "  render of $name FAILED, see $OUT/logs/$name.cli.err"
  fi
done

# --- the gRPC service: overhead, upload, throughput (bench/service_bench.cpp) --
SERVICE_BENCH="$BUILD_DIR/bin/service_bench"
if [[ "${SKIP_SERVICE:-0}" == 1 ]]; then
  log "service: skipped (SKIP_SERVICE=1)"
elif [[ ! -x "$SERVICE_BENCH" ]]; then
  log "service: $SERVICE_BENCH not built (OGSKEL_BUILD_SERVICE=OFF?): skipped"
else
  # The 1M dragon for the overhead part when present, else a synthetic 1M tree.
  SERVICE_CLOUD=()
  [[ -f "$DATA_DIR/$DRAGON" ]] && SERVICE_CLOUD=(--file "$DATA_DIR/$DRAGON")
  log "service: service_bench ${SERVICE_CLOUD[*]} ${SERVICE_ARGS:-}"
  # shellcheck disable=SC2086
  if ! timeout "$CASE_TIMEOUT" "$SERVICE_BENCH" "${SERVICE_CLOUD[@]}" ${SERVICE_ARGS:-} \
       >"$OUT/service.md" \
       2>"$OUT/logs/service.err"; then
    log "  service_bench FAILED, see $OUT/logs/service.err"
  else
    rm -f "$OUT/logs/service.err"
  fi
fi

# --- Markdown ---------------------------------------------------------------
GIT_REV="$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)"
if [[ -n "$(git -C "$ROOT" status --porcelain -- core client 2>/dev/null)" ]]; then
  GIT_REV="$GIT_REV (core/client modified)"
fi
LOAD_END="$(cut -d' ' -f1-3 /proc/loadavg)"
export JSONL GIT_REV CLI_TOOL CLI_MEDIAN CLI_MIN CLI_MAX CLI_RUNS CLI_CPU REPEAT DRAGON
export LOAD_START LOAD_END
export CPU="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
export NPROC="$(nproc)"
export MEM="$(awk '/MemTotal/ {printf "%.1f GiB", $2/1048576}' /proc/meminfo)"
python3 "$ROOT/bench/tables.py" >"$OUT/results.md"
if [[ -s "$OUT/service.md" ]]; then
  { printf '\n## Service (bench/service_bench.cpp)\n\n'; cat "$OUT/service.md"; } >>"$OUT/results.md"
fi
log "wrote $OUT/results.md"
cat "$OUT/results.md"
