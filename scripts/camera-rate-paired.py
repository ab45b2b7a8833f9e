#!/usr/bin/env python3
"""Paired time-to-goal of two camera-clock rows (docs/camera-rate.md): on the trials both converged, the median
and 10th-90th percentile of how much later the first reaches the goal, the ratio of mean times, the floor
(t0 + cost) / t0, and the first row's tracking time per frame.
Usage: scripts/camera-rate-paired.py MULTIRATE.jsonl ZEROCOST.jsonl [TILED_COST_S=0.72]"""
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
    print(f"mean time-to-goal {ta:.2f} s against {tb:.2f} s: {ta / tb:.2f}x; floor (t0 + {cost}) / t0 = "
          f"{(tb + cost) / tb:.2f}x")
    frames = [a[i] for i in common if a[i].get("frames")]
    if frames and "carry_s" in frames[0]:
        print(f"tracking {1000 * st.mean(r['carry_s'] / r['frames'] for r in frames):.1f} ms per frame")


if __name__ == "__main__":
    main()
