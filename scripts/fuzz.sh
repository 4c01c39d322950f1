#!/usr/bin/env bash
# Builds the libFuzzer targets with clang under BUILD_DIR/fuzz and runs each
# for SECONDS. Exit status is non-zero when a target crashes, leaks or
# trips a sanitizer; the reproducer lands in BUILD_DIR/fuzz/artifacts/.
#
#   scripts/fuzz.sh BUILD_DIR SECONDS
set -euo pipefail

if [[ $# -ne 2 ]]; then
  echo "usage: $0 BUILD_DIR SECONDS" >&2
  exit 64
fi
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(mkdir -p "$1" && cd "$1" && pwd)/fuzz"
seconds="$2"
cxx="${FUZZ_CXX:-$(command -v clang++ || command -v clang++-14 || true)}"
if [[ -z "$cxx" ]]; then
  echo "fuzz: clang++ not found (libFuzzer needs clang)" >&2
  exit 1
fi

cmake -S "$here/services/constellation/fuzz" -B "$build" -G Ninja \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j "${FUZZ_JOBS:-2}"

mkdir -p "$build/corpus/constellation" "$build/artifacts"
echo "fuzz: constellation_request_fuzzer for ${seconds}s"
"$build/constellation_request_fuzzer" \
  -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 -max_len=512 \
  -print_final_stats=1 -artifact_prefix="$build/artifacts/" \
  "$build/corpus/constellation"
