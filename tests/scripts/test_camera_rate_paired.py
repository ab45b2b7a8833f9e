"""scripts/camera-rate-paired.py: the paired time-to-goal of two camera-clock rows, on the trials both converged,
as docs/camera-rate.md cites it. Run by ctest: test_camera_rate_paired.py SCRIPT."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = sys.argv[1]


def row(path, trials):
    with open(path, "w", encoding="utf-8") as f:
        for t in trials:
            f.write(json.dumps(t) + "\n")


class CameraRatePaired(unittest.TestCase):
    def run_script(self, *args):
        return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True, timeout=60)

    def test_pairs_by_index_over_the_trials_both_converged(self):
        with tempfile.TemporaryDirectory() as d:
            a, b = os.path.join(d, "a.jsonl"), os.path.join(d, "b.jsonl")
            # Trial 3 converged only in the first row: it is counted, not paired. Trial 9 is only in the first.
            row(a, [{"index": i, "converged": True, "goal_time_s": 1.0 + 0.1 * i + 0.2, "frames": 300,
                     "carry_s": 0.6, "tile_schedule": True, "mean_tiles": 18.0} for i in (0, 1, 2, 3, 9)])
            row(b, [{"index": i, "converged": i != 3, "goal_time_s": 1.0 + 0.1 * i if i != 3 else -1}
                    for i in (0, 1, 2, 3)])
            out = self.run_script(a, b, "0.24")
            self.assertEqual(out.returncode, 0, out.stderr)
            self.assertIn("4 trials in both: converged 4 and 3", out.stdout)
            self.assertIn("3 converged in both: later by 0.20 s", out.stdout)
            # mean 1.3 against 1.1; floor (1.1 + 0.24) / 1.1
            self.assertIn("mean time-to-goal 1.30 s against 1.10 s: 1.18x", out.stdout)
            self.assertIn("(t0 + 0.24) / t0 = 1.22x", out.stdout)
            self.assertIn("tracking 2.0 ms per frame", out.stdout)
            self.assertIn("18.0 tiles per tiled pass", out.stdout)

    def test_a_missing_file_fails(self):
        out = self.run_script("/nonexistent/a.jsonl", "/nonexistent/b.jsonl")
        self.assertNotEqual(out.returncode, 0)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
