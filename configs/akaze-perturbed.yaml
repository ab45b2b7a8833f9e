# Table I row: akaze (perturbed). Reproduce with
#   artvs sim --config configs/akaze-perturbed.yaml [--backbone <checkpoint folder>] --stride 5 --out results/akaze-perturbed.jsonl
# The clock runs at the paper's FPS for this row, which reproduces the step size of the wall-clock reference.
label: akaze
method: akaze
clock: fps:1.7
perturb: true
overflow: wrap
poster: ../shared/benchmark/hollywood/poster.png
