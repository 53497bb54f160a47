#!/usr/bin/env bash
# Fuzzing with libFuzzer: builds the harnesses of tests/fuzz/ with clang (ASan + UBSan) in
# build-fuzz/, runs each for a fixed number of executions from its committed seed corpus
# (tests/fuzz/corpus/NAME/, copied: new inputs go to build-fuzz/corpus/NAME/) and prints
# executions, executions per second, coverage (libFuzzer's cov: edges, ft: features) and
# findings (crash, leak, timeout and out-of-memory inputs, kept in build-fuzz/findings/).
#   scripts/fuzz.sh [--runs N | --seconds S] [--smoke] [gltf|solution|options|image]...
# --runs N: executions per harness (default 1000000). --seconds S: as many as fit in S
# seconds. --smoke (what .ci/run runs, through scripts/test.sh --sanitize): 15 s of each from the committed corpus (about a minute in all
# once built; building build-fuzz/ from nothing takes longer, see tests/fuzz/README.md).
# Exit 1 when anything was found.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=1000000
max_seconds=0
smoke=0
harnesses=()
while (($#)); do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --seconds) max_seconds="$2"; shift 2 ;;
    --smoke) smoke=1; shift ;;
    gltf | solution | options | image) harnesses+=("$1"); shift ;;
    *) echo "fuzz.sh: unknown argument '$1'" >&2; exit 1 ;;
  esac
done
if ((${#harnesses[@]} == 0)); then harnesses=(gltf solution options image); fi

scripts/setup.sh --fuzz
# -O1: the fuzzing documentation's advice for sanitizer builds; -g1 gives the reports file:line.
cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DTWOPASS_FUZZ=ON -DTWOPASS_BUILD_TESTS=OFF \
  -DTWOPASS_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" >/dev/null
cmake --build build-fuzz -j "$(nproc)" --target "${harnesses[@]/#/fuzz_}"

# A smoke run's length, seconds per harness.
smoke_seconds=15
# Each harness's largest input (bytes): the glTF seeds include scenes with their buffers.
max_len() {
  case "$1" in
    gltf) echo 65536 ;;
    solution) echo 65536 ;;
    options) echo 512 ;;
    image) echo 65536 ;;
  esac
}

# More resident memory than this (MB) is a finding. The image harness plateaus at 2.1 GB under
# ASan (OpenEXR's allocations per header held in ASan's quarantine; one input alone peaks at
# 137 MB in a release build): 2 GB stopped it after 300 executions.
rss_limit() {
  case "$1" in
    image) echo 4096 ;;
    *) echo 2048 ;;
  esac
}

status=0
summary=()
for name in "${harnesses[@]}"; do
  limit=(-runs="$runs")
  if ((max_seconds > 0)); then limit=(-max_total_time="$max_seconds"); fi
  if ((smoke)); then limit=(-max_total_time="$smoke_seconds"); fi
  work=build-fuzz/corpus/$name
  findings=build-fuzz/findings/$name
  rm -rf "$findings"
  mkdir -p "$work" "$findings"
  dict=()
  if [ -f "tests/fuzz/$name.dict" ]; then dict=(-dict="tests/fuzz/$name.dict"); fi
  log=build-fuzz/$name.log
  echo "fuzz: $name, ${limit[*]}" >&2
  # -timeout: an input taking longer than 10 s is a hang; -rss_limit_mb: rss_limit above.
  # -reload=0 with one job: the same inputs every run from the same corpus.
  set +e
  start=$(date +%s.%N)
  "build-fuzz/fuzz_$name" "${limit[@]}" -max_len="$(max_len "$name")" -timeout=10 -rss_limit_mb="$(rss_limit "$name")" \
    -print_final_stats=1 -artifact_prefix="$findings/" "${dict[@]}" "$work" "tests/fuzz/corpus/$name" >"$log" 2>&1
  code=$?
  seconds=$(awk -v a="$(date +%s.%N)" -v b="$start" 'BEGIN { printf "%.1f", a - b }')
  set -e
  done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1 || true)
  [ -n "$done_line" ] || done_line=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  # libFuzzer's own average is whole executions per whole second (0 for a run under a second).
  speed=$(awk -v n="${execs:-0}" -v s="$seconds" 'BEGIN { printf "%d", (s > 0 ? n / s : 0) }')
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$done_line")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$done_line")
  found=$(find "$findings" -type f | wc -l)
  line="$name: ${execs:-?} executions in $seconds s, $speed exec/s, cov ${cov:-?}, ft ${ft:-?}, findings $found"
  if ((code != 0 || found > 0)); then
    status=1
    line+=" (exit $code; see $log and $findings/)"
    grep -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error)' "$log" | head -5 >&2 || true
  fi
  summary+=("$line")
done
printf 'fuzz: %s\n' "${summary[@]}"
exit "$status"
