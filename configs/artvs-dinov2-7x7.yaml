# Table I row: ART-VS DINOv2 7x7 (unperturbed). Reproduce with
#   artvs sim --config configs/artvs-dinov2-7x7.yaml [--backbone <checkpoint folder>] --stride 5 --out results/artvs-dinov2-7x7.jsonl
# The clock runs at the paper's FPS for this row, which reproduces the step size of the wall-clock reference.
label: ART-VS DINOv2 7x7
method: artvs
clock: fps:15.9
perturb: false
poster: ../shared/benchmark/hollywood/poster.png
backbone: dinov2-small
grid: 7
tau: 0.2
# Rotation alignment: the paper's four quarter turns scored by the mean cosine of 48 sampled pairs.
alignment: paper
