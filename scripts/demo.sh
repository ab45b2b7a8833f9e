#!/usr/bin/env bash
# `make demo`: a short simulated servoing run on the built-in defaults (default poster, built-in backbone),
# summarised as a report. Usage: scripts/demo.sh BUILD_DIR OUT_DIR
set -euo pipefail
build=${1:-build}
out=${2:-reports/demo}
artvs="$build/bin/artvs"
mkdir -p "$out"
rm -f "$out"/*.jsonl
echo "demo: desired view of the default poster -> $out/desired.png"
"$artvs" render --desired --out "$out/desired.png"
echo "demo: ART-VS with the built-in backbone on 5 of the 500 benchmark poses (every 100th)"
"$artvs" sim --method artvs --backbone builtin --stride 100 --trace "$out/traces" --out "$out/artvs.jsonl"
echo "demo: the same poses with ground-truth correspondences (oracle) and ORB"
"$artvs" sim --method oracle --stride 100 --out "$out/oracle.jsonl"
"$artvs" sim --method orb --stride 100 --out "$out/orb.jsonl"
{
  echo "# ART-VS demo (built-in backbone, default poster)"
  echo
  echo "Built-in training-free backbone: these are not the paper's DINO numbers (see docs/weights.md)."
  echo
  "$artvs" report "$out"/*.jsonl --csv "$out/report.csv"
  echo
  echo "Per-trial records: $out/*.jsonl; per-iteration traces: $out/traces/."
} > "$out/report.md"
cat "$out/report.md"
echo "demo: report written to $out/report.md"
