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
# A short run: 2 of the 500 benchmark poses (every 250th) and a 600-iteration cap instead of the protocol's 1500.
sel=(--stride 250 --max-iterations 600)
echo "demo: ART-VS with the built-in backbone on poses 0 and 250 (600-iteration cap), pose 0 also as $out/run.mp4"
# One pose per call (--index overrides --stride; a trial replays alone, so the records are those of a single call):
# --video records one trial, and this way the video costs no extra run.
art=(sim --method artvs --backbone builtin "${sel[@]}" --trace "$out/traces" --out "$out/artvs.jsonl")
"$artvs" "${art[@]}" --index 0 --video "$out/run.mp4"
"$artvs" "${art[@]}" --index 250
echo "demo: the same poses with ground-truth correspondences (oracle) and ORB"
"$artvs" sim --method oracle "${sel[@]}" --out "$out/oracle.jsonl"
"$artvs" sim --method orb "${sel[@]}" --out "$out/orb.jsonl"
echo "demo: one offline servo step on a rendered pair -> $out/overlay.png"
"$artvs" render --pose-index 300 --trials 500 --out "$out/current.png" --depth-out "$out/current_depth.npy"
"$artvs" servo --desired "$out/desired.png" --current "$out/current.png" --depth "$out/current_depth.npy" \
  --intrinsics 1130.1736,1130.1736,720,540 --align --out "$out/overlay.png" > "$out/servo.txt"
# Figures (Debian's python3-matplotlib, from scripts/install-deps.sh).
figures=()
if /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
  plot="/usr/bin/python3 $(dirname "$0")/plot-results.py"
  $plot summary --artvs "$artvs" --out "$out/summary.png" --title "demo: 2 poses, default poster" "$out"/*.jsonl >/dev/null
  $plot trace --out "$out/trace.png" --title "demo: ART-VS (built-in backbone) per iteration" "$out"/traces/*.csv >/dev/null
  figures=(summary.png trace.png)
else
  echo "demo: no figures (python3-matplotlib missing: scripts/install-deps.sh installs it)"
fi
{
  echo "# ART-VS demo (built-in backbone, default poster)"
  echo
  echo "Built-in training-free backbone: these are not the paper's DINO numbers (see docs/weights.md)."
  echo
  "$artvs" report "$out"/*.jsonl --csv "$out/report.csv" --html "$out/report.html" --traces "$out/traces"
  echo
  echo "Poses 0 and 250 of the 500, fixed clock (dt = 1/15 s), 600-iteration cap (the benchmark uses 1500)."
  echo "Per-trial records: $out/*.jsonl; per-iteration traces: $out/traces/; one servo step: $out/servo.txt, $out/overlay.png."
  echo
  echo "The same table as one self-contained page, with the convergence figure and every trial's error curves:"
  echo "[report.html](report.html). The ART-VS run on pose 0, one frame per iteration (desired | current with the"
  echo "matches | the errors so far): [run.mp4](run.mp4)."
  for f in "${figures[@]}"; do printf '\n![%s](%s)\n' "${f%.png}" "$f"; done
} > "$out/report.md"
cat "$out/report.md"
echo "demo: report written to $out/report.md"
