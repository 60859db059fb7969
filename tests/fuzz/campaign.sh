#!/usr/bin/env bash
# tests/fuzz/campaign.sh BUILD_DIR SECONDS [FUZZER...]: a longer fuzzing
# campaign (see README.md). Runs each fuzzer (default: all) for SECONDS over
# its corpus and seeds in BUILD_DIR/tests/fuzz, OGSKEL_FUZZ_PARALLEL (default
# 2) at a time, logs to BUILD_DIR/tests/fuzz/campaign/NAME.log and prints one
# summary line per fuzzer from libFuzzer's final statistics. Exits non-zero
# when any fuzzer found something (the input is in BUILD_DIR/tests/fuzz/artifacts/).
set -euo pipefail
if (($# < 2)); then sed -n '2,7p' "$0" >&2; exit 2; fi
build="$(cd "$1" && pwd)"; seconds="$2"; shift 2
src="$(cd "$(dirname "$0")" && pwd)"
fuzz="$build/tests/fuzz"
fuzzers=("$@")
if ((${#fuzzers[@]} == 0)); then
  fuzzers=(ply_fuzzer xyz_fuzzer pcd_fuzzer las_fuzzer obj_fuzzer stl_fuzzer off_fuzzer
           cloud_auto_fuzzer lzf_fuzzer
           skeleton_json_fuzzer skeleton_ply_fuzzer skeleton_obj_fuzzer skeleton_swc_fuzzer
           job_fuzzer response_fuzzer)
fi
dict_of() {
  case "$1" in
    ply_fuzzer | xyz_fuzzer | pcd_fuzzer | las_fuzzer | obj_fuzzer | stl_fuzzer | off_fuzzer)
      echo "$src/dict/${1%_fuzzer}.dict" ;;
    cloud_auto_fuzzer) echo "$src/dict/cloud.dict" ;;
    skeleton_*_fuzzer) echo "$src/dict/${1%_fuzzer}.dict" ;;
  esac
}
mkdir -p "$fuzz/campaign" "$fuzz/artifacts"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS="suppressions=$src/../lsan.supp"

run_one() {
  local name="$1" dict
  dict="$(dict_of "$name")"
  mkdir -p "$fuzz/corpus/$name"
  "$build/bin/$name" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -error_exitcode=77 -timeout_exitcode=78 -print_final_stats=1 \
    -artifact_prefix="$fuzz/artifacts/$name-" ${dict:+-dict="$dict"} \
    "$fuzz/corpus/$name" "$fuzz/seeds/$name" >"$fuzz/campaign/$name.log" 2>&1
}

summary() {
  local name="$1" log="$fuzz/campaign/$1.log" rc="$2" last runs secs
  last="$(grep -E '^#[0-9]+' "$log" | tail -1 || true)"
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")"
  secs="$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log")"
  printf '%-22s rc=%s runs=%s seconds=%s exec/s=%s cov=%s ft=%s corpus=%s\n' "$name" "$rc" \
    "${runs:-?}" "${secs:-?}" "$( [ -n "$runs" ] && [ -n "$secs" ] && [ "$secs" -gt 0 ] && echo $((runs / secs)) || echo '?')" \
    "$(grep -o 'cov: [0-9]*' <<<"$last" | cut -d' ' -f2)" \
    "$(grep -o 'ft: [0-9]*' <<<"$last" | cut -d' ' -f2)" \
    "$(grep -o 'corp: [0-9]*/[0-9a-zA-Z]*' <<<"$last" | cut -d' ' -f2)"
}

parallel="${OGSKEL_FUZZ_PARALLEL:-2}"
failed=0
for ((i = 0; i < ${#fuzzers[@]}; i += parallel)); do
  pids=()
  batch=("${fuzzers[@]:i:parallel}")
  for name in "${batch[@]}"; do run_one "$name" & pids+=($!); done
  for j in "${!batch[@]}"; do
    rc=0; wait "${pids[$j]}" || rc=$?
    ((rc == 0)) || failed=1
    summary "${batch[$j]}" "$rc"
  done
done
exit "$failed"
