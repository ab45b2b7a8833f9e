#!/usr/bin/env bash
# Runs every Google Benchmark program once and keeps their JSON output. Usage: scripts/run-benchmarks.sh BUILD_DIR
set -euo pipefail
build=${1:-build}
out=${2:-reports/bench}
mkdir -p "$out"
for b in "$build"/bin/bench_*; do
  [ -x "$b" ] || continue
  name=$(basename "$b")
  echo "== $name"
  "$b" --benchmark_out="$out/$name.json" --benchmark_out_format=json
done
