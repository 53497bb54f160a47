#!/usr/bin/env bash
# Quick start 2 (what .ci/run runs, with --sanitize): set up what is missing, build, run the
# whole test suite through ctest.
#   scripts/test.sh [--sanitize] [CTEST ARGS...]
# --sanitize: then the same suite again, built with AddressSanitizer
# (leaks included) and UndefinedBehaviorSanitizer in build-sanitize/; any finding fails its
# test; then a 15-second smoke of each libFuzzer harness from its committed corpus
# (scripts/fuzz.sh --smoke: clang, build-fuzz/). The remaining arguments go to both ctest
# runs (e.g. -R Cli); with any, the fuzzing smoke is left out.
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=0
if [ "${1:-}" = "--sanitize" ]; then
  sanitize=1
  shift
fi
scripts/setup.sh
status=0
(cd build && ctest --output-on-failure -j "$(nproc)" "$@") || status=$?
if ((sanitize)); then
  # -O2 keeps the instrumented suite fast; -g1 (line tables only) gives the reports file:line
  # and compiles a quarter faster than -g. No benchmarks: they are not part of the suite.
  cmake -S . -B build-sanitize -G Ninja -DTWOPASS_SANITIZE=ON -DTWOPASS_BUILD_BENCH=OFF \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG"
  cmake --build build-sanitize -j "$(nproc)"
  (cd build-sanitize && ctest --output-on-failure -j "$(nproc)" "$@") || status=$?
  if (($# == 0)); then scripts/fuzz.sh --smoke || status=$?; fi
fi
exit "$status"
