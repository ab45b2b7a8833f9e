"""Helpers shared by the script tests: trial records as `artvs sim` writes them, an independent Wilson interval,
and the rule that skips a figure test (visibly) without matplotlib except in CI."""
import json
import math
import os
import unittest

try:
    import matplotlib  # noqa: F401

    HAVE_MATPLOTLIB = True
except ImportError:
    HAVE_MATPLOTLIB = False

HOLLYWOOD = "../shared/benchmark/hollywood/poster.png"


def wilson(k, n, z=1.959963984540054):
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return 100 * (centre - half), 100 * (centre + half)


def record(index, label, converged, et_cm, perturbed=False, poster=HOLLYWOOD):
    return {"index": index, "label": label, "method": label.split("-")[0], "perturbed": perturbed,
            "converged": converged, "stop_reason": "converged_pose" if converged else "diverged",
            "iterations": 300, "et0_cm": 40.0, "er0_deg": 60.0, "et_cm": et_cm, "er_deg": et_cm,
            "compute_s": 1.0, "seed": 0, "poster": poster, "clock": "fps:22.4", "peak_rss_mb": 100.0}


def jsonl(records):
    return "".join(json.dumps(r) + "\n" for r in records)


# The figures need matplotlib: without it a test skips visibly, except in CI, where it must run.
needs_matplotlib = unittest.skipUnless(
    HAVE_MATPLOTLIB or os.environ.get("CI") == "true",
    "SKIPPED: /usr/bin/python3 has no matplotlib (scripts/install-deps.sh installs it)")
