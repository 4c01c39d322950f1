#!/usr/bin/env bash
# Runs every benchmark binary (bench_*) of a build and prints its figures.
set -euo pipefail
build=${1:-build}
shopt -s nullglob
benches=("$build"/bin/bench_*)
if [[ ${#benches[@]} -eq 0 ]]; then
  echo "no benchmarks built in $build/bin" >&2
  exit 1
fi
for b in "${benches[@]}"; do
  echo "== $(basename "$b")"
  "$b"
done
