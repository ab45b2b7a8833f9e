"""scripts/plot-results.py: the figures exist, show the rows `artvs report` computes (checked here against an
independent Wilson interval) and the paper's rate only where it applies, and bad input ends in a clear error.

Run by ctest: test_plot_results.py ARTVS_PROGRAM PLOT_SCRIPT. Skips (visibly) without matplotlib unless CI=true."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

from trial_records import needs_matplotlib, record, wilson

ARTVS, SCRIPT = sys.argv[1], sys.argv[2]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@needs_matplotlib
class PlotResults(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.addCleanup(self.dir.cleanup)

    def path(self, name):
        return os.path.join(self.dir.name, name)

    def write(self, name, text):
        with open(self.path(name), "w", encoding="utf-8") as f:
            f.write(text)
        return self.path(name)

    def run_script(self, *args):
        return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True, timeout=120)

    def assert_png(self, path):
        with open(path, "rb") as f:
            self.assertEqual(f.read(8), PNG_SIGNATURE)
        self.assertGreater(os.path.getsize(path), 5000)

    def test_summary_shows_the_report_rows_and_the_paper_rate_only_for_classical_hollywood_rows(self):
        orb = [record(i, "orb", i < 7, 0.1 + 0.01 * i) for i in range(9)]
        other = [record(i, "artvs-builtin", i < 2, 0.5) for i in range(4)]
        trials = self.write("trials.jsonl", "".join(json.dumps(r) + "\n" for r in orb + other))
        out = self.path("summary.png")
        done = self.run_script("summary", "--artvs", ARTVS, "--out", out, trials)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assert_png(out)
        lines = {line.split(":")[0]: line for line in done.stdout.splitlines()}
        self.assertEqual(set(lines), {"orb", "artvs-builtin"})
        lo, hi = wilson(7, 9)
        self.assertIn(f"7/9 converged, 77.8% ({lo:.1f}-{hi:.1f}), paper 95.4%", lines["orb"])
        lo, hi = wilson(2, 4)
        self.assertIn(f"2/4 converged, 50.0% ({lo:.1f}-{hi:.1f})", lines["artvs-builtin"])
        self.assertNotIn("paper", lines["artvs-builtin"])

    def test_summary_names_posters_and_gives_no_paper_rate_off_the_hollywood_poster(self):
        rows = [record(0, "sift", True, 0.01), record(0, "sift", True, 0.02, poster="/x/Solvay/s.png"),
                record(1, "sift", True, 0.03, poster="/x/Solvay/s.png"), record(1, "sift", False, 9.0, perturbed=True)]
        trials = self.write("t.jsonl", "".join(json.dumps(r) + "\n" for r in rows))
        done = self.run_script("summary", "--artvs", ARTVS, "--out", self.path("s.svg"), trials)
        self.assertEqual(done.returncode, 0, done.stderr)
        lines = {line.split(":")[0]: line for line in done.stdout.splitlines()}
        self.assertIn("paper 94.8%", lines["sift @ hollywood"])
        self.assertIn("paper 38.8%", lines["sift perturbed @ hollywood"])
        self.assertNotIn("paper", lines["sift @ Solvay"])
        with open(self.path("s.svg"), encoding="utf-8") as f:
            svg = f.read()
        self.assertIn("<svg", svg[:2000])
        # Each row's label gives its trial count, which is how a partial row shows in the figure.
        self.assertIn("sift @ Solvay (2 trials)", svg)
        self.assertIn("sift @ hollywood (1 trial)", svg)

    def test_trace_marks_the_phase_switch(self):
        rows = ["iteration,et_cm,er_deg,vx,vy,vz,wx,wy,wz,matches,candidates,phase,mean_px,compute_s"]
        rows += [f"{i},{40 * 0.9 ** i},{30 * 0.9 ** i},0,0,0,0,0,0,{8 if i < 5 else 24},30,{int(i >= 5)},1,0.01"
                 for i in range(12)]
        trace = self.write("trial_7.csv", "\n".join(rows) + "\n")
        out = self.path("trace.png")
        done = self.run_script("trace", "--out", out, trace)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assert_png(out)
        self.assertIn("trial_7: 12 iterations", done.stdout)
        self.assertIn("switch at 5", done.stdout)
        self.assertNotIn("correct", done.stdout)  # a trace without the ground-truth column still plots

    def test_trace_shows_how_many_matches_are_correct(self):
        rows = ["iteration,et_cm,er_deg,vx,vy,vz,wx,wy,wz,matches,candidates,phase,mean_px,compute_s,correct"]
        rows += [f"{i},{40 + i},{30 + i},0,0,0,0,0,0,24,30,0,9,0.01,{3 + i}" for i in range(4)]
        trace = self.write("trial_9.csv", "\n".join(rows) + "\n")
        done = self.run_script("trace", "--out", self.path("bad.png"), trace)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn("first iteration 3 of 24 matches correct", done.stdout)

    def test_bad_input_is_a_clear_error(self):
        cases = {
            "missing": (["summary", "--artvs", ARTVS, "--out", self.path("a.png"), self.path("none.jsonl")],
                        "cannot read"),
            "corrupt": (["summary", "--artvs", ARTVS, "--out", self.path("b.png"),
                         self.write("bad.jsonl", json.dumps(record(0, "orb", True, 0.1)) + "\n{oops\n")],
                        "bad.jsonl:2: not a JSON object"),
            "empty": (["summary", "--artvs", ARTVS, "--out", self.path("c.png"), self.write("e.jsonl", "")],
                      "no trial records"),
            "no program": (["summary", "--artvs", self.path("nothing"), "--out", self.path("d.png"),
                            self.write("ok.jsonl", json.dumps(record(0, "orb", True, 0.1)) + "\n")],
                           "not an executable artvs program"),
            "not a trace": (["trace", "--out", self.path("e.png"), self.write("x.csv", "a,b\n1,2\n")],
                            "not an artvs trace"),
        }
        for name, (args, message) in cases.items():
            with self.subTest(name):
                done = self.run_script(*args)
                self.assertNotEqual(done.returncode, 0)
                self.assertIn(message, done.stderr)
                self.assertNotIn("Traceback", done.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
