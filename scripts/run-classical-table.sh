#!/usr/bin/env bash
# The classical rows of Table I (foundation issue): ORB, AKAZE, SIFT on the Hollywood poster and on the default
# poster, each at the paper's FPS for that row. Usage: scripts/run-classical-table.sh BUILD OUT STRIDE_ORB STRIDE_SLOW
set -euo pipefail
build=${1:-build}; out=${2:-results/classical}; s_orb=${3:-5}; s_slow=${4:-10}
artvs="$build/bin/artvs"
hollywood=../shared/benchmark/hollywood/poster.png
mkdir -p "$out"
run() { # preset stride poster tag
  local preset=$1 stride=$2 poster=$3 tag=$4
  nice -n 10 "$artvs" sim --config "configs/$preset.yaml" --poster "$poster" --stride "$stride" \
    --out "$out/$preset.$tag.jsonl"
}
for p in orb orb-perturbed; do run $p "$s_orb" "$hollywood" hollywood; done
for p in akaze akaze-perturbed sift sift-perturbed; do run $p "$s_slow" "$hollywood" hollywood; done
default=/usr/share/visp-images-data/ViSP-images/Solvay/Solvay_conference_1927_Version2_2126x1463.png
for p in orb orb-perturbed; do run $p "$s_orb" "$default" solvay; done
for p in akaze akaze-perturbed sift sift-perturbed; do run $p "$s_slow" "$default" solvay; done
