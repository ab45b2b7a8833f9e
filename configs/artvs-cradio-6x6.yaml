# Table I row: ART-VS AM-Radio-6x6 (C-RADIOv3-B/16, unperturbed). Reproduce with
#   artvs sim --config configs/artvs-cradio-6x6.yaml [--backbone <checkpoint folder>] --stride 5 --out results/artvs-cradio-6x6.jsonl
# Weights: scripts/fetch-weights.sh cradiov3-b (nvidia/C-RADIOv3-B, NVIDIA Open Model License); docs/weights.md.
# The clock runs at the paper's FPS for this row, which reproduces the step size of the wall-clock reference.
label: ART-VS AM-Radio 6x6
method: artvs
clock: fps:15.8
perturb: false
poster: ../shared/benchmark/hollywood/poster.png
backbone: cradiov3-b
grid: 6
tau: 0.2
# Rotation alignment: the paper's four quarter turns scored by the mean cosine of 48 sampled pairs.
alignment: paper
