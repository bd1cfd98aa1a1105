#!/usr/bin/env bash
# Runs every Google Benchmark executable of the build and prints its results (`make bench`).
# The figures in BENCHMARKS.md were produced by the commands named there, on the machine named there.
set -euo pipefail
build=${1:-build}
out="$build/benchmark-results"
mkdir -p "$out"
shopt -s nullglob
found=0
for exe in "$build"/benchmarks/bench_*; do
  [ -x "$exe" ] || continue
  found=1
  name=$(basename "$exe")
  echo "== $name"
  env -u DISPLAY "$exe" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
    --benchmark_out="$out/$name.json" --benchmark_out_format=json
done
[ "$found" = 1 ] || { echo "no benchmark executables under $build/benchmarks" >&2; exit 1; }
echo "results (JSON) in $out"
