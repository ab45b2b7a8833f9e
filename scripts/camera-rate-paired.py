#!/usr/bin/env python3
"""Paired time-to-goal of two camera-clock rows (docs/camera-rate.md): on the trials both converged, the median
and 10th-90th percentile of how much later the first reaches the goal, the ratio of mean times, the floor
(t0 + cost) / t0 that a first tiled pass of that cost sets (0.72 s: every tile), the first row's tracking time per
frame and, when tile-scheduled, its mean tiles per tiled pass.
Usage: scripts/camera-rate-paired.py MULTIRATE.jsonl ZEROCOST.jsonl [FIRST_TILED_COST_S=0.72]"""
import json
import statistics as st
import sys


def load(path):
    with open(path) as f:
        return {r["index"]: r for r in map(json.loads, f)}


def main():
    a, b = load(sys.argv[1]), load(sys.argv[2])
    cost = float(sys.argv[3]) if len(sys.argv) > 3 else 0.72
    common = sorted(i for i in a if i in b)
    both = [i for i in common if a[i]["converged"] and b[i]["converged"]]
    print(f"{len(common)} trials in both: converged {sum(a[i]['converged'] for i in common)} "
          f"and {sum(b[i]['converged'] for i in common)}")
    if not both:
        return
    extra = sorted(a[i]["goal_time_s"] - b[i]["goal_time_s"] for i in both)
    ta, tb = st.mean(a[i]["goal_time_s"] for i in both), st.mean(b[i]["goal_time_s"] for i in both)
    print(f"{len(both)} converged in both: later by {st.median(extra):.2f} s (median; "
          f"{extra[len(extra) // 10]:.2f}-{extra[9 * len(extra) // 10]:.2f} s, 10th-90th percentile)")
    print(f"mean time-to-goal {ta:.2f} s against {tb:.2f} s: {ta / tb:.2f}x; floor with a first tiled pass of "
          f"{cost} s: (t0 + {cost}) / t0 = {(tb + cost) / tb:.2f}x")
    frames = [a[i] for i in common if a[i].get("frames")]
    if frames and "carry_s" in frames[0]:
        print(f"tracking {1000 * st.mean(r['carry_s'] / r['frames'] for r in frames):.1f} ms per frame")
    scheduled = [a[i]["mean_tiles"] for i in common if a[i].get("tile_schedule")]
    if scheduled:
        print(f"tile schedule: {st.mean(scheduled):.1f} tiles per tiled pass on average")


if __name__ == "__main__":
    main()
