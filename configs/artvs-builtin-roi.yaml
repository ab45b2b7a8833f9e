# Issue 26: ART-VS on the built-in backbone in ROI mode, among distractors (a cluttered scene per trial). Reproduce
# the servo table (results/README.md, issue 26: the paper's plain IBVS law, the default before the robust one, and
# no coarse fallback, the fine alignment at 512) with
#   artvs sim --config configs/artvs-builtin-roi.yaml --robust-control false --coarse-fallback-size 0 \
#     --alignment fine --stride 5 --out results/roi/artvs.builtin.roi-flow.cluttered.s5.jsonl
# and the full-image row beside it with --roi false --label artvs-builtin-full. Without those keys the built-in
# defaults steer: the robust law (its development rows: results/campaigns/roi.jobs), the coarse
# fallback to 512 and the alignment at 1024, rescored (its depth rectification leaves ROI crops as they are).
label: artvs-builtin-roi-flow
method: artvs
backbone: builtin
tiled_backbone: builtin-centred
scene: cluttered
clock: fixed
# The target's box and mask in the desired view are the scene's exact ones (the paper's segmenter); the current
# frames' boxes come from the pyramidal Lucas-Kanade tracker, started and re-started by the built-in detector.
roi: true
roi_tracker: flow
roi_detector: builtin
