"""scripts/campaign.py: a campaign (ORB on 8 poses in 4 tasks) as a Slurm job array on a private single-node Slurm
started here, and on this machine without Slurm; both merge into records identical to one plain `artvs sim` run of
the same trials. A task cancelled mid-run is resumed by submitting again without repeating its finished trial, a
finished campaign submits nothing, and bad input (unknown option, missing build, unreachable scheduler) is an error
before anything is submitted.

Run by ctest: test_campaign.py ARTVS_PROGRAM CAMPAIGN_SCRIPT [TEST CLASSES...] (CampaignBadInput, CampaignLocal,
CampaignSlurm). CampaignSlurm skips (visibly) where Slurm cannot start, except with CI=true, where that fails."""
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest

from single_node_slurm import SingleNodeSlurm, SlurmUnavailable, dead_scheduler_conf

ARTVS, SCRIPT = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
BUILD = os.path.dirname(os.path.dirname(ARTVS))  # the campaign takes a build folder holding bin/artvs
CI = os.environ.get("CI") == "true"
# Eight of the 500 poses (0, 64, ..., 448), 60 iterations each (about 2 s a trial here), at the ORB row's FPS clock:
# deterministic, so the records of any two runs agree.
SIM = "--method orb --clock fps:22.4 --stride 64 --max-iterations 60"
SHARDS = 4
# Fields that legitimately differ between two runs of the same trial: wall-clock measurements of the method's
# compute time and its parts, and the process's memory high-water mark (it depends on the trials that ran before in
# the same process, so on the sharding). Everything else (outcome, errors, iterations, poses, seeds) must agree.
RUN_DEPENDENT = {"compute_s", "detect_s", "match_s", "control_s", "align_s", "peak_rss_mb"}


def campaign_text(extra=""):
    head = "# ORB on 8 poses in 4 shards (test_campaign.py)\n"
    return head + "".join(f"{SIM} --shard {i}/{SHARDS} --out results/orb8.jsonl{extra}\n" for i in range(SHARDS))


def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def campaign(*args, cwd, env=None, timeout=300):
    return subprocess.run([sys.executable, SCRIPT, *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout)


def lines_of(path):
    with open(path, encoding="utf-8") as f:
        return [line for line in f.read().split("\n") if line.strip()]


def comparable(path):
    """index -> record less the run-dependent fields."""
    out = {}
    for line in lines_of(path):
        r = json.loads(line)
        assert r["index"] not in out, f"{path}: trial {r['index']} twice"
        out[r["index"]] = {k: v for k, v in r.items() if k not in RUN_DEPENDENT}
    return out


def plain_run(folder):
    """The same 8 trials in one plain `artvs sim` process, no campaign, no shards."""
    out = os.path.join(folder, "plain.jsonl")
    done = subprocess.run([ARTVS, "sim", *SIM.split(), "--threads", "1", "--quiet", "--out", out], cwd=folder,
                          capture_output=True, text=True, timeout=600,
                          env={**os.environ, "OMP_NUM_THREADS": "1", "OPENCV_FOR_THREADS_NUM": "1"})
    assert done.returncode == 0, done.stderr
    return comparable(out)


def status(cwd, env=None):
    done = campaign("status", "orb8.jobs", "--json", cwd=cwd, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


class TempFolder(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="artvs-campaign-")
        self.addCleanup(self.tmp.cleanup)
        self.root = self.tmp.name

    def check_merged_equals_plain(self, work, plain):
        merged = comparable(os.path.join(work, "results", "orb8.jsonl"))
        self.assertEqual(sorted(merged), [64 * k for k in range(8)])
        for index in plain:
            self.assertEqual(merged[index], plain[index], f"trial {index}")
        with open(os.path.join(work, "campaigns", "orb8", "report.md"), encoding="utf-8") as f:
            self.assertIn("| orb | no | 8 |", f.read())


class CampaignBadInput(TempFolder):
    """Each bad campaign is an error naming the problem, and nothing is submitted (no campaign folder is made)."""

    def submit(self, text, *args, env=None):
        write(os.path.join(self.root, "orb8.jobs"), text)
        return campaign("submit", "orb8.jobs", "--build", BUILD, *args, cwd=self.root, env=env, timeout=120)

    def assert_refused(self, done, *needles):
        self.assertNotEqual(done.returncode, 0, done.stdout)
        for needle in needles:
            self.assertIn(needle, done.stderr)
        self.assertIn("nothing was submitted", done.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.root, "campaigns", "orb8", "submissions.jsonl")))

    def test_unknown_option_names_the_line(self):
        lines = campaign_text().splitlines(keepends=True)
        lines[3] = lines[3].rstrip("\n") + " --shrad 2/4\n"
        self.assert_refused(self.submit("".join(lines)), "orb8.jobs:4", "--shrad")
        self.assertFalse(os.path.exists(os.path.join(self.root, "campaigns")))

    def test_a_line_without_output_file_or_with_its_own_threads(self):
        self.assert_refused(self.submit(f"{SIM}\n"), "orb8.jobs:1", "no --out")
        self.assert_refused(self.submit(campaign_text(" --threads 2")), "orb8.jobs:2", "--threads")

    def test_missing_build(self):
        write(os.path.join(self.root, "orb8.jobs"), campaign_text())
        done = campaign("submit", "orb8.jobs", "--build", os.path.join(self.root, "no-build"), cwd=self.root)
        self.assert_refused(done, "no build at", "make build")

    def test_unreachable_scheduler(self):
        conf = dead_scheduler_conf(os.path.join(self.root, "dead-slurm.conf"))
        started = time.monotonic()
        done = self.submit(campaign_text(), env={**os.environ, "SLURM_CONF": conf})
        self.assert_refused(done)
        if "not installed" not in done.stderr or CI:
            self.assertIn("the Slurm controller does not answer", done.stderr)
        self.assertLess(time.monotonic() - started, 60)
        missing = self.submit(campaign_text(), env={**os.environ, "SLURM_CONF": conf + ".missing"})
        self.assert_refused(missing, "does not exist")


class CampaignLocal(TempFolder):
    def test_local_run_matches_a_plain_run_resumes_and_then_does_nothing(self):
        plain = plain_run(self.root)
        work = os.path.join(self.root, "local")
        write(os.path.join(work, "orb8.jobs"), campaign_text())
        started = time.monotonic()
        done = campaign("submit", "orb8.jobs", "--scheduler", "local", "--workers", "2", "--build", BUILD, cwd=work)
        self.assertEqual(done.returncode, 0, done.stderr)
        print(f"local campaign: {time.monotonic() - started:.1f} s", file=sys.stderr)
        s = status(work)
        self.assertEqual((s["total"]["done"], s["total"]["trials_done"], s["total"]["trials"]), (4, 8, 8))
        collected = campaign("collect", "orb8.jobs", cwd=work)
        self.assertEqual(collected.returncode, 0, collected.stderr)
        self.check_merged_equals_plain(work, plain)

        # Task 1 loses its last trial, and a kill left half a record behind: status counts 1 of 2, submitting again
        # drops the fragment and runs that one trial only.
        shard = s["tasks"][1]
        shard_file = os.path.join(work, "campaigns", "orb8", "shards", "results__orb8.1of4.jsonl")
        kept = lines_of(shard_file)[0]
        write(shard_file, kept + "\n" + '{"index":')
        s = status(work)
        self.assertEqual((s["tasks"][1]["state"], s["tasks"][1]["done"]), ("failed", 1))
        again = campaign("submit", "orb8.jobs", "--scheduler", "local", "--build", BUILD, cwd=work)
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertIn("1 task(s) with 1 trial(s) to run", again.stdout)
        self.assertEqual(lines_of(shard_file)[0], kept)
        self.assertEqual(len(lines_of(shard_file)), 2)
        with open(shard["log"], encoding="utf-8") as f:
            log = f.read()
        self.assertIn("dropped a truncated last record", log)
        self.assertIn("resume: 1 of 2 trials already in", log)

        # A finished campaign: submitting again runs nothing.
        runs = len(lines_of(os.path.join(work, "campaigns", "orb8", "submissions.jsonl")))
        finished = campaign("submit", "orb8.jobs", "--scheduler", "local", "--build", BUILD, cwd=work)
        self.assertEqual(finished.returncode, 0, finished.stderr)
        self.assertIn("nothing to submit", finished.stdout)
        self.assertEqual(len(lines_of(os.path.join(work, "campaigns", "orb8", "submissions.jsonl"))), runs)
        self.assertEqual(campaign("collect", "orb8.jobs", cwd=work).returncode, 0)
        self.check_merged_equals_plain(work, plain)


class CampaignSlurm(TempFolder):
    cluster = None

    @classmethod
    def setUpClass(cls):
        cls.slurm_dir = tempfile.TemporaryDirectory(prefix="artvs-slurm-")
        cls.addClassCleanup(cls.slurm_dir.cleanup)
        cls.cluster = SingleNodeSlurm(cls.slurm_dir.name)
        cls.addClassCleanup(cls.stop_cluster)
        started = time.monotonic()
        try:
            cls.cluster.start(timeout=60)
        except (SlurmUnavailable, OSError, subprocess.TimeoutExpired) as e:
            if CI:
                raise
            raise unittest.SkipTest(f"SKIPPED: Slurm cannot start here: {e}")
        print(f"single-node Slurm up in {time.monotonic() - started:.1f} s ({cls.cluster.cpus} CPUs)", file=sys.stderr)

    @classmethod
    def stop_cluster(cls):
        procs = list(cls.cluster.procs.values())
        cls.cluster.stop()
        alive = [p.pid for p in procs if p.poll() is None]
        assert not alive, f"daemons still running: {alive}"

    def wait_queue_empty(self, timeout=240):
        self.assertTrue(self.cluster.wait_idle(timeout), f"jobs still queued after {timeout} s: {self.cluster.jobs()}")

    def test_array_matches_a_plain_run_and_a_cancelled_task_resumes(self):
        env = self.cluster.env()
        work = os.path.join(self.root, "slurm")
        write(os.path.join(work, "orb8.jobs"), campaign_text())
        shards = os.path.join(work, "campaigns", "orb8", "shards")
        options = ["--build", BUILD, "--threads", "1", "--cpus-per-task", "1", "--time", "0:10:00"]

        # A partition the cluster lacks: sbatch --test-only refuses it, nothing is queued.
        bad = campaign("submit", "orb8.jobs", "--partition", "no-such-partition", *options, cwd=work, env=env)
        self.assertNotEqual(bad.returncode, 0)
        self.assertIn("Slurm refuses the job array", bad.stderr)
        self.assertEqual(self.cluster.jobs(), [])

        started = time.monotonic()
        done = campaign("submit", "orb8.jobs", "--partition", "debug", *options, cwd=work, env=env)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn("submitted job array", done.stdout)
        job = done.stdout.split("submitted job array ")[1].split()[0]

        # Cancel the first task seen with one of its two trials on record: its second trial is then running.
        victim, kept, deadline = None, None, time.monotonic() + 180
        while victim is None and time.monotonic() < deadline:
            for task in range(SHARDS):
                path = os.path.join(shards, f"results__orb8.{task}of{SHARDS}.jsonl")
                if os.path.exists(path) and len(lines_of(path)) == 1:
                    victim, kept = task, lines_of(path)[0]
                    self.assertEqual(self.cluster.run("scancel", f"{job}_{task}").returncode, 0)
                    break
            time.sleep(0.05)
        self.assertIsNotNone(victim, "no task got to its first trial in 180 s")
        self.wait_queue_empty()
        victim_file = os.path.join(shards, f"results__orb8.{victim}of{SHARDS}.jsonl")
        self.assertEqual(lines_of(victim_file), [kept], "the cancel came too late: the task had finished")
        s = status(work, env)
        states = [t["state"] for t in s["tasks"]]
        self.assertEqual(states.count("done"), 3, states)
        self.assertEqual((s["tasks"][victim]["state"], s["tasks"][victim]["done"]), ("failed", 1))
        self.assertEqual(s["total"]["trials_done"], 7)

        # Submitting again queues the cancelled task only, which runs its missing trial only.
        again = campaign("submit", "orb8.jobs", "--partition", "debug", *options, cwd=work, env=env)
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertIn(f"(task(s) {victim})", again.stdout)
        self.wait_queue_empty()
        self.assertEqual(lines_of(victim_file)[0], kept)
        self.assertEqual(len(comparable(victim_file)), 2)  # two trials, none twice
        with open(s["tasks"][victim]["log"], encoding="utf-8") as f:
            log = f.read()
        self.assertIn("CANCELLED", log)  # Slurm's own line for the cancelled run, in the same (appended) log
        self.assertIn("resume: 1 of 2 trials already in", log)

        # Finished: submitting again queues nothing.
        finished = campaign("submit", "orb8.jobs", "--partition", "debug", *options, cwd=work, env=env)
        self.assertEqual(finished.returncode, 0, finished.stderr)
        self.assertIn("nothing to submit", finished.stdout)
        self.assertEqual(self.cluster.jobs(), [])
        self.assertEqual(len(lines_of(os.path.join(work, "campaigns", "orb8", "submissions.jsonl"))), 2)
        s = status(work, env)
        self.assertEqual((s["total"]["done"], s["total"]["trials_done"]), (4, 8))
        print(f"Slurm campaign with the cancel and the resubmission: {time.monotonic() - started:.1f} s",
              file=sys.stderr)

        collected = campaign("collect", "orb8.jobs", cwd=work, env=env)
        self.assertEqual(collected.returncode, 0, collected.stderr)
        self.check_merged_equals_plain(work, plain_run(self.root))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1] + sys.argv[3:], verbosity=2)
