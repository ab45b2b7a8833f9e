# Table I row: ART-VS DINOv3 6x6 (perturbed). Reproduce with
#   artvs sim --config configs/artvs-dinov3-6x6-perturbed.yaml [--backbone <checkpoint folder>] --stride 5 --out results/artvs-dinov3-6x6-perturbed.jsonl
# The clock runs at the paper's FPS for this row, which reproduces the step size of the wall-clock reference.
label: ART-VS DINOv3 6x6
method: artvs
clock: fps:11.9
perturb: true
overflow: wrap
poster: ../shared/benchmark/hollywood/poster.png
backbone: dinov3-vits16
grid: 6
tau: 0.2
# Rotation alignment: the paper's four quarter turns scored by the mean cosine of 48 sampled pairs.
alignment: paper
