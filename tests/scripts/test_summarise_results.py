"""scripts/summarise-results.sh: builds results/summary.md from whatever result files a results/ folder holds (a
table per group, a line for each partial row, the figures), and a bad file leaves the last good summary in place.

Run by ctest: test_summarise_results.py ARTVS_PROGRAM SUMMARY_SCRIPT. Skips (visibly) without matplotlib unless
CI=true, since the summary draws its figures with it."""
import os
import subprocess
import sys
import tempfile
import unittest

from trial_records import jsonl, needs_matplotlib, record, wilson

ARTVS, SCRIPT = sys.argv[1], sys.argv[2]
BUILD_DIR = os.path.dirname(os.path.dirname(ARTVS))  # the script takes a build folder holding bin/artvs


@needs_matplotlib
class SummariseResults(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.addCleanup(self.dir.cleanup)
        os.makedirs(self.results("table1"))
        os.makedirs(self.results("default-poster"))

    def results(self, *parts):
        return os.path.join(self.dir.name, "results", *parts)

    def put(self, name, text, folder="table1"):
        with open(self.results(folder, name), "w", encoding="utf-8") as f:
            f.write(text)

    def summarise(self):
        return subprocess.run(["bash", SCRIPT, BUILD_DIR, self.dir.name], capture_output=True, text=True,
                              timeout=240)

    def summary(self):
        with open(self.results("summary.md"), encoding="utf-8") as f:
            return f.read()

    def test_tables_partial_rows_and_figure_come_from_the_files_present(self):
        # Stride 10 names 50 poses: all there. Stride 5 names 100: three there, so the row is partial.
        self.put("orb.s10.jsonl", jsonl(record(i, "orb", i % 100 != 0, 0.2) for i in range(0, 500, 10)))
        solvay = "/usr/share/visp-images-data/ViSP-images/Solvay/s.png"
        self.put("sift.s5.jsonl", jsonl(record(i, "sift", True, 0.05, poster=solvay) for i in (0, 5, 10)), "default-poster")
        done = self.summarise()
        self.assertEqual(done.returncode, 0, done.stderr)
        text = self.summary()
        hollywood = text.index("## Table I, Hollywood poster")
        solvay_at = text.index("## The default poster (Solvay)")
        lo, hi = wilson(45, 50)
        self.assertIn(f"| orb | no | 50 | 90.0 ({lo:.1f}-{hi:.1f}) |", text[hollywood:solvay_at])
        self.assertIn("| sift | no | 3 | 100.0", text[solvay_at:])
        self.assertIn("- Partial row: `results/default-poster/sift.s5.jsonl` holds 3 of the 100 poses", text)
        self.assertNotIn("orb.s10.jsonl` holds", text)
        self.assertNotIn("## ROI mode", text)  # no ROI files, no ROI tables
        self.assertIn("![Table I rows", text)
        with open(self.results("plots", "table1.png"), "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        self.assertIn("## For comparison: the paper's Table I", text)

    def test_a_bad_file_is_an_error_and_keeps_the_last_summary(self):
        self.put("orb.s10.jsonl", jsonl([record(0, "orb", True, 0.2)]))
        self.assertEqual(self.summarise().returncode, 0)
        before = self.summary()
        self.put("orb.s10.jsonl", jsonl([record(0, "orb", True, 0.2)]) + "{oops\n")
        done = self.summarise()
        self.assertNotEqual(done.returncode, 0)
        self.assertIn("orb.s10.jsonl:2", done.stderr)
        self.assertEqual(self.summary(), before)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
