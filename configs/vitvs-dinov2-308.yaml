# Table I row: ViT-VS DINOv2-308 (unperturbed). Reproduce with
#   artvs sim --config configs/vitvs-dinov2-308.yaml [--backbone <checkpoint folder>] --stride 5 --out results/vitvs-dinov2-308.jsonl
# The clock runs at the paper's FPS for this row, which reproduces the step size of the wall-clock reference.
label: ViT-VS DINOv2-308
method: vitvs
clock: fps:15.1
perturb: false
poster: ../shared/benchmark/hollywood/poster.png
backbone: dinov2-small
size: 308
pos_interp: official
# Rotation alignment: the paper's four quarter turns scored by the mean cosine of 48 sampled pairs.
alignment: paper
