# Table I row: sift (perturbed). Reproduce with
#   artvs sim --config configs/sift-perturbed.yaml [--backbone <checkpoint folder>] --stride 5 --out results/sift-perturbed.jsonl
# The clock runs at the paper's FPS for this row, which reproduces the step size of the wall-clock reference.
label: sift
method: sift
clock: fps:2.8
perturb: true
overflow: wrap
poster: ../shared/benchmark/hollywood/poster.png
