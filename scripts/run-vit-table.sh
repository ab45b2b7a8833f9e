#!/usr/bin/env bash
# ART-VS (two-phase) beside the single-pass ViT-VS with the same backbone on the Hollywood poster, unperturbed and
# perturbed. Usage: scripts/run-vit-table.sh BUILD OUT STRIDE BACKBONE CLOCK [conditions...]
#   conditions: any of clean perturbed (default both). Rows run one after another; start several for parallelism.
set -euo pipefail
build=${1:-build}; out=${2:-results/vit}; stride=${3:-5}; backbone=${4:-builtin}; clock=${5:-fixed}
shift $(( $# < 5 ? $# : 5 )) || true
conditions=("$@"); [ ${#conditions[@]} -eq 0 ] && conditions=(clean perturbed)
artvs="$build/bin/artvs"
poster=../shared/benchmark/hollywood/poster.png
mkdir -p "$out"
tag=$(echo "$clock" | tr ':' '-')
for c in "${conditions[@]}"; do
  flags=(); [ "$c" = perturbed ] && flags=(--perturb --overflow wrap)
  for m in artvs vitvs; do
    "$artvs" sim --method "$m" --backbone "$backbone" --label "$m-$backbone-$tag" --poster "$poster" \
      --stride "$stride" --clock "$clock" "${flags[@]}" --out "$out/$m.$backbone.$c.$tag.jsonl"
  done
done
