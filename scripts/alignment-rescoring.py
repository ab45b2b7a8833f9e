#!/usr/bin/env python3
"""What rescoring changed in rotation alignment records (align_rescore > 0): for each label, the trials whose chosen
roll is right (residual within half the spacing) with the rescored choice, and with the choice the same alignment
makes without rescoring (the best candidate's refined angle, which a rescored record also holds), and how many
choices differ.

Usage: alignment-rescoring.py FILE.jsonl..."""
import collections
import json
import math
import sys


def wrapped(a):
    """Degrees to (-180, 180]."""
    a = math.remainder(a, 360.0)
    return 180.0 if a == -180.0 else a


def main(paths):
    rows = collections.OrderedDict()
    for path in paths:
        with open(path) as f:
            for line in f:
                r = json.loads(line)
                if r.get("align_rescore", 0) > 0:
                    rows.setdefault((path, r["label"], r["perturbed"]), {})[r["index"]] = r
    print("| file | label | perturbed | trials | right, rescored | right, not rescored | choices changed |")
    print("|---|---|---|---|---|---|---|")
    for (path, label, perturbed), trials in rows.items():
        right = plain_right = changed = 0
        for r in trials.values():
            truth = r["rotation_deg"] - r["residual_roll_deg"]
            half = r["align_spacing_deg"] / 2
            c = r["align_candidates"]
            best = max(range(len(c)), key=lambda i: (c[i]["score"], -i))  # the first of equal scores, as in C++
            plain = c[best]["refined"]
            right += abs(r["residual_roll_deg"]) <= half
            plain_right += abs(wrapped(plain - truth)) <= half
            changed += abs(wrapped(plain - r["rotation_deg"])) > 1e-9
        n = len(trials)
        print(f"| {path} | {label} | {'yes' if perturbed else 'no'} | {n} | {right}/{n} | {plain_right}/{n} | {changed} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
