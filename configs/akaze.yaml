# Table I row: akaze (unperturbed). Reproduce with
#   artvs sim --config configs/akaze.yaml [--backbone <checkpoint folder>] --stride 5 --out results/akaze.jsonl
# The clock runs at the paper's FPS for this row, which reproduces the step size of the wall-clock reference.
label: akaze
method: akaze
clock: fps:2.1
perturb: false
poster: ../shared/benchmark/hollywood/poster.png
