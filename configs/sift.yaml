# Table I row: sift (unperturbed). Reproduce with
#   artvs sim --config configs/sift.yaml [--backbone <checkpoint folder>] --stride 5 --out results/sift.jsonl
# The clock runs at the paper's FPS for this row, which reproduces the step size of the wall-clock reference.
label: sift
method: sift
clock: fps:2.9
perturb: false
poster: ../shared/benchmark/hollywood/poster.png
