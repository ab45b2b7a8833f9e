# Issue 45: camera-rate servoing on a CPU (docs/camera-rate.md). ART-VS on the built-in backbone in the multi-rate
# loop: frames at 15 Hz, the method back to back on the newest frame with its result arriving after the DINOv3-S
# iteration's costs in bf16 measured on our 2-core machine (0.72 s tiled, 0.025 s coarse: bench_servo_cost
# --precision bf16; the built-in backbone gives the real features, the costs are the checkpoint's), its matches
# carried to every frame by pyramidal Lucas-Kanade tracking, the law on every frame at the reference robot's gains
# (ur_realsense.launch), and tile scheduling (its first tiled pass seeded by the coarse phase: the law waits for
# that pass at the switch) with a lean share: 13.6-13.9 tiles of 36 a pass, 2.6x cheaper, converging as often as
# every tile (docs/camera-rate.md). On a robot the cost is the method's own: drop method_cost and coarse_cost (measured).
label: artvs-builtin-multirate
method: artvs
backbone: builtin
clock: camera:15
method_cost: 0.72
coarse_cost: 0.025
loop: multirate
gain: 2.0
ema_alpha: 0.4
tile_schedule: true
tile_share: 0.08
tile_full_every: 20
