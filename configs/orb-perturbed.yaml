# Table I row: orb (perturbed). Reproduce with
#   artvs sim --config configs/orb-perturbed.yaml [--backbone <checkpoint folder>] --stride 5 --out results/orb-perturbed.jsonl
# The clock runs at the paper's FPS for this row, which reproduces the step size of the wall-clock reference.
label: orb
method: orb
clock: fps:20.8
perturb: true
overflow: wrap
poster: ../shared/benchmark/hollywood/poster.png
