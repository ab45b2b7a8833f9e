# Table I row: ViT-VS DINOv3-1440 (perturbed). Reproduce with
#   artvs sim --config configs/vitvs-dinov3-1440-perturbed.yaml [--backbone <checkpoint folder>] --stride 5 --out results/vitvs-dinov3-1440-perturbed.jsonl
# The clock runs at the paper's FPS for this row, which reproduces the step size of the wall-clock reference.
label: ViT-VS DINOv3-1440
method: vitvs
clock: fps:0.9
perturb: true
overflow: wrap
poster: ../shared/benchmark/hollywood/poster.png
backbone: dinov3-vits16
size: 1440x1072
max_iterations: 500
# Rotation alignment: the paper's four quarter turns scored by the mean cosine of 48 sampled pairs.
alignment: paper
