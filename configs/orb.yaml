# Table I row: orb (unperturbed). Reproduce with
#   artvs sim --config configs/orb.yaml [--backbone <checkpoint folder>] --stride 5 --out results/orb.jsonl
# The clock runs at the paper's FPS for this row, which reproduces the step size of the wall-clock reference.
label: orb
method: orb
clock: fps:22.4
perturb: false
poster: ../shared/benchmark/hollywood/poster.png
