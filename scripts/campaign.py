#!/usr/bin/python3
"""Benchmark campaigns as Slurm job arrays, or on this machine: one array task per shard, each `artvs sim ...
--shard I/N --resume` into its own JSONL file; `collect` merges the shards into the campaign's output files and
runs `artvs report`. Python 3 standard library only.

  campaign.py submit  CAMPAIGN [--dir D] [--scheduler slurm|local] [--build B] [--threads T] [--cpus-per-task C]
                               [--partition P] [--time T] [--mem M] [--max-running K] [--sbatch-arg A]...
                               [--workers W] [--dry-run]
  campaign.py status  CAMPAIGN [--dir D] [--json]
  campaign.py collect CAMPAIGN [--dir D] [--build B]

CAMPAIGN is the `.jobs` format of scripts/run-campaign.sh: one `artvs sim` argument line per job ('#' starts a
comment), each naming its --out file (or a preset that does). The lines that write the same --out file with the same
--shard I/N form one task (run in their order, so a stride-10 line followed by its stride-5 completion stays one
task); every other line is a task of its own. Task K writes D/shards/<out>.<I>of<N>.jsonl, logs to D/logs/task-K.log,
and runs with --resume, so a failed, cancelled or preempted task re-runs only its missing trials when submitted again,
and submitting a finished campaign does nothing. Before anything is submitted, every line is checked by
`artvs sim ... --dry-run` (unknown options, bad presets, posters, backbones), the build must exist and the scheduler
must answer (`scontrol ping`, then `sbatch --test-only` with the chosen options).

D defaults to campaigns/<name of CAMPAIGN without .jobs>. Paths in the lines are relative to the folder submit runs
in (the repository root): tasks run there too. On a cluster, D, the build and that folder must be on a filesystem
every node sees. docs/campaigns.md has the details and the cost of a campaign.
"""
import argparse
import concurrent.futures
import hashlib
import json
import os
import re
import shlex
import signal
import socket
import subprocess
import sys
import time

# The options this tool sets on every sim line; a line that sets them itself is an error (or, --resume, redundant).
OWN_OPTIONS = ("--threads",)
SLURM_RUNNING = {"RUNNING", "COMPLETING", "CONFIGURING", "SUSPENDED", "STOPPED", "RESIZING", "SIGNALING", "STAGE_OUT"}
SLURM_TIMEOUT_S = 60  # any single scheduler command


class CampaignError(Exception):
    pass


def fail(message):
    sys.exit(f"campaign: error: {message}")


def warn(message):
    print(f"campaign: {message}", file=sys.stderr)


# ---------------------------------------------------------------------------------------------------------------------
# The campaign file and its tasks


def read_campaign(path):
    """(line number, argument list) per job line."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise CampaignError(f"cannot read campaign file {path}: {e.strerror}")
    jobs = []
    for number, line in enumerate(text.splitlines(), 1):
        try:
            args = shlex.split(line, comments=True)
        except ValueError as e:
            raise CampaignError(f"{path}:{number}: {e}")
        if args:
            jobs.append((number, args))
    if not jobs:
        raise CampaignError(f"{path}: no job lines")
    return jobs


def option_value(args, name):
    """The value of the last `name V` or `name=V` in args, else None."""
    value = None
    for k, a in enumerate(args):
        if a == name and k + 1 < len(args):
            value = args[k + 1]
        elif a.startswith(name + "="):
            value = a[len(name) + 1:]
    return value


def without_option(args, name, takes_value=True):
    out, k = [], 0
    while k < len(args):
        if args[k] == name:
            k += 2 if takes_value else 1
            continue
        if takes_value and args[k].startswith(name + "="):
            k += 1
            continue
        out.append(args[k])
        k += 1
    return out


def dry_run(artvs, args, where):
    """`artvs sim ARGS --dry-run`: the line's resolved output, shard, row key and selected trials, or an error."""
    try:
        done = subprocess.run([artvs, "sim", *args, "--dry-run"], capture_output=True, text=True, timeout=300)
    except subprocess.TimeoutExpired:
        raise CampaignError(f"{where}: `artvs sim --dry-run` did not finish in 300 s")
    if done.returncode != 0:
        said = [m.strip() for m in (done.stderr + done.stdout).splitlines()
                if m.strip() and not m.startswith("Run with --help")]
        message = " ".join([m for m in said if "error" in m] or said)
        if "--dry-run" in message:
            raise CampaignError(f"{where}: {artvs} has no `sim --dry-run`: it is older than the campaign tool, "
                                f"rebuild it (make build)")
        raise CampaignError(f"{where}: artvs sim rejects this line: {message}")
    try:
        return json.loads(([line for line in done.stdout.splitlines() if line.strip()] or [""])[-1])
    except json.JSONDecodeError:
        raise CampaignError(f"{where}: `artvs sim --dry-run` printed no plan (is {artvs} older than the campaign "
                            f"tool? rebuild it)")


def mangle(out):
    """A flat file name for an output path: results/classical/orb.s5.jsonl -> results__classical__orb.s5"""
    name = os.path.normpath(out).lstrip(os.sep)
    if name.endswith(".jsonl"):
        name = name[:-len(".jsonl")]
    return name.replace(os.sep, "__")


def plan_tasks(campaign_path, artvs, state_dir):
    """The campaign's tasks, in order of first appearance, each with its lines and the trials they select."""
    jobs = read_campaign(campaign_path)
    for number, args in jobs:
        where = f"{campaign_path}:{number}"
        for own in OWN_OPTIONS:
            if option_value(args, own) is not None:
                raise CampaignError(f"{where}: {own} is set by the campaign (campaign.py submit {own} N), not per line")
        if "--dry-run" in args:
            raise CampaignError(f"{where}: --dry-run does not belong in a campaign line")
    # Each line's plan from artvs itself, a few at a time; the first bad line (in file order) is the error.
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        futures = [pool.submit(dry_run, artvs, args, f"{campaign_path}:{number}") for number, args in jobs]
    plans = [f.result() for f in futures]
    tasks, by_key = [], {}
    for (number, args), plan in zip(jobs, plans):
        where = f"{campaign_path}:{number}"
        if not plan.get("out"):
            raise CampaignError(f"{where}: the line names no --out file (a campaign's trials go to files)")
        shard_i, shard_n = plan["shard"]
        out = os.path.normpath(plan["out"])
        key = (out, shard_i, shard_n)
        if key not in by_key:
            by_key[key] = len(tasks)
            shard_file = os.path.join(state_dir, "shards", f"{mangle(out)}.{shard_i}of{shard_n}.jsonl")
            clash = next((t for t in tasks if t["shard_file"] == shard_file), None)
            if clash:
                raise CampaignError(f"{where}: --out {out} and --out {clash['out']} (line "
                                    f"{clash['lines'][0]['where']}) would share a shard file name: rename one")
            tasks.append({"id": len(tasks), "out": out, "shard": [shard_i, shard_n], "shard_file": shard_file,
                          "lines": [], "trials": []})
        task = tasks[by_key[key]]
        sim_args = without_option(without_option(args, "--out"), "--resume", takes_value=False)
        task["lines"].append({"where": where, "args": sim_args})
        known = {tuple(t) for t in task["trials"]}
        for index in plan["selected"]:
            trial = (plan["label"], plan["seed"], plan["poster"], index)
            if trial not in known:
                known.add(trial)
                task["trials"].append(list(trial))
    owners = {}
    for t in tasks:
        for trial in t["trials"]:
            owners.setdefault((t["out"], *trial), []).append(t["id"])
    shared = [(k, v) for k, v in owners.items() if len(v) > 1]
    if shared:
        (out, label, _, _, index), ids = shared[0]
        warn(f"{len(shared)} trial(s) are selected by more than one task (e.g. {label} trial {index} of {out} by "
             f"tasks {', '.join(map(str, ids))}): each task runs them, collect keeps one record")
    return tasks


# ---------------------------------------------------------------------------------------------------------------------
# Trial records


def read_records(path, tolerate_partial_last=True):
    """(raw line, record) per trial record of a JSONL file; a last line without its newline (a task killed while it
    wrote) is left out. Missing file: no records."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except FileNotFoundError:
        return []
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    elif lines and tolerate_partial_last:
        lines.pop()  # no final newline: the record was being written
    out = []
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as e:
            raise CampaignError(f"{path}:{number}: not a JSON object ({e.msg})")
        if not isinstance(record, dict) or "index" not in record or "label" not in record:
            raise CampaignError(f"{path}:{number}: not a trial record")
        out.append((line, record))
    return out


def recorded(record, trial):
    """Whether a record holds trial (label, seed, poster, index), by the rule of `artvs sim --resume`: records
    written before the poster was recorded count for any poster."""
    label, seed, poster, index = trial
    return (record.get("label") == label and record.get("seed", 0) == seed and record.get("index") == index
            and ("poster" not in record or record["poster"] == poster))


def done_set(task, records=None):
    """The task's trials its shard file holds (by the rule of `recorded`), as (label, seed, poster, index) tuples."""
    if records is None:
        records = read_records(task["shard_file"])
    have = set()
    for _, r in records:
        have.add((r.get("label"), r.get("seed", 0), r.get("index"), r.get("poster")))
    return {(label, seed, poster, index) for label, seed, poster, index in task["trials"]
            if (label, seed, index, poster) in have or (label, seed, index, None) in have}


def done_trials(task, records=None):
    return len(done_set(task, records))


def unique_trials(tasks, done=False):
    """The distinct trials of a campaign (two tasks may select the same trial of the same file), or those on record."""
    out = set()
    for t in tasks:
        for trial in (done_set(t) if done else t["trials"]):
            out.add((t["out"], *trial))
    return out


def seed_shard(task):
    """A new shard starts from the records its trials already have: in the output file (an earlier collect, a
    single-machine run of the same campaign) and in the other shard files of that output (the same campaign sharded
    differently before), so none of them runs again."""
    shard = task["shard_file"]
    if os.path.exists(shard):
        return 0
    prefix = os.path.basename(shard).rsplit(".", 2)[0] + "."  # <mangled out>.
    folder = os.path.dirname(shard)
    others = sorted(os.path.join(folder, f) for f in (os.listdir(folder) if os.path.isdir(folder) else [])
                    if f.startswith(prefix) and re.fullmatch(r"\d+of\d+\.jsonl", f[len(prefix):]))
    lines, seen = [], set()
    for path in [task["out"]] + others:
        for line, r in read_records(path):
            if merge_key(r) not in seen and any(recorded(r, t) for t in task["trials"]):
                seen.add(merge_key(r))
                lines.append(line)
    if not lines:
        return 0
    os.makedirs(folder, exist_ok=True)
    with open(shard + ".tmp", "w", encoding="utf-8") as f:
        f.write("".join(line + "\n" for line in lines))
    os.replace(shard + ".tmp", shard)
    return len(lines)


# ---------------------------------------------------------------------------------------------------------------------
# The campaign folder: manifest, task scripts, submissions


def state_paths(state_dir):
    return {"manifest": os.path.join(state_dir, "campaign.json"), "tasks": os.path.join(state_dir, "tasks"),
            "logs": os.path.join(state_dir, "logs"), "shards": os.path.join(state_dir, "shards"),
            "submissions": os.path.join(state_dir, "submissions.jsonl"),
            "array": os.path.join(state_dir, "array.sh")}


def task_base(state_dir, task_id):
    return os.path.join(state_dir, "tasks", f"task-{task_id}")


def log_path(state_dir, task_id):
    return os.path.join(state_dir, "logs", f"task-{task_id}.log")


def task_script(task, manifest):
    """The bash script one task runs, on a node or here: its sim lines in order, each with --resume."""
    base = task_base(manifest["dir"], task["id"])
    threads = manifest["threads"]
    shard = task["shard_file"]
    lines = [
        "#!/usr/bin/env bash",
        f"# Campaign task {task['id']}: {task['out']} shard {task['shard'][0]}/{task['shard'][1]}, "
        f"{len(task['trials'])} trial(s). Written by scripts/campaign.py submit (rewritten at each submit).",
        "set -uo pipefail",
        f"cd {shlex.quote(manifest['cwd'])} || exit 2",
        f"base={shlex.quote(base)}",
        f"shard={shlex.quote(shard)}",
        'echo "$(hostname) $$ ${SLURM_ARRAY_JOB_ID:-local}" > "$base.running"',
        "rm -f \"$base.rc\"",
        "trap 'rc=$?; echo $rc > \"$base.rc\"; rm -f \"$base.running\"' EXIT",
        "trap 'exit 143' TERM",
        "trap 'exit 130' INT",
        f'echo "== task {task["id"]} on $(hostname) at $(date -u +%FT%TZ) (job ${{SLURM_ARRAY_JOB_ID:-local}})"',
        'mkdir -p "$(dirname "$shard")"',
        "# A record cut off by a kill (no final newline) is dropped: the trial runs again.",
        'if [ -s "$shard" ] && [ -n "$(tail -c1 "$shard")" ]; then',
        '  truncate -s $(( $(wc -c < "$shard") - $(tail -n1 "$shard" | wc -c) )) "$shard"',
        '  echo "campaign: dropped a truncated last record from $shard"',
        "fi",
        f"export OMP_NUM_THREADS={threads} OMP_WAIT_POLICY=PASSIVE OPENCV_FOR_THREADS_NUM={threads}",
    ]
    for line in task["lines"]:
        cmd = [manifest["artvs"], "sim", *line["args"], "--threads", str(threads), "--out", shard, "--resume"]
        lines.append(f"# {line['where']}")
        lines.append(" ".join(shlex.quote(a) for a in cmd) + " || exit $?")
    lines.append("exit 0")
    return "\n".join(lines) + "\n"


def sbatch_header(manifest, options):
    name = manifest["job_name"]
    h = ["#!/usr/bin/env bash",
         "# The Slurm job array of a campaign (scripts/campaign.py submit passes --array): array task K runs",
         "# tasks/task-K.sh.",
         f"#SBATCH --job-name={name}",
         f"#SBATCH --output={log_path(manifest['dir'], '%a')}",
         "#SBATCH --open-mode=append",
         f"#SBATCH --chdir={manifest['cwd']}",
         "#SBATCH --nodes=1",
         "#SBATCH --ntasks=1",
         f"#SBATCH --cpus-per-task={options['cpus_per_task']}",
         "#SBATCH --requeue"]
    if options.get("partition"):
        h.append(f"#SBATCH --partition={options['partition']}")
    if options.get("time"):
        h.append(f"#SBATCH --time={options['time']}")
    if options.get("mem"):
        h.append(f"#SBATCH --mem={options['mem']}")
    for extra in options.get("sbatch_args") or []:
        h.append(f"#SBATCH {extra}")
    h.append(f'exec bash {shlex.quote(os.path.join(manifest["dir"], "tasks"))}/task-"$SLURM_ARRAY_TASK_ID".sh')
    return "\n".join(h) + "\n"


def load_manifest(state_dir, campaign_path):
    path = state_paths(state_dir)["manifest"]
    try:
        with open(path, encoding="utf-8") as f:
            manifest = json.load(f)
    except FileNotFoundError:
        raise CampaignError(f"{state_dir} holds no campaign: run `campaign.py submit {campaign_path}` first")
    if file_digest(campaign_path) != manifest.get("campaign_digest"):
        warn(f"{campaign_path} changed since the last submit; this shows the campaign as last submitted")
    return manifest


def file_digest(path):
    try:
        with open(path, "rb") as f:
            return hashlib.sha256(f.read()).hexdigest()
    except OSError:
        return None


def submissions(state_dir):
    path = state_paths(state_dir)["submissions"]
    try:
        with open(path, encoding="utf-8") as f:
            return [json.loads(line) for line in f if line.strip()]
    except FileNotFoundError:
        return []


def record_submission(state_dir, entry):
    with open(state_paths(state_dir)["submissions"], "a", encoding="utf-8") as f:
        f.write(json.dumps(entry) + "\n")


# ---------------------------------------------------------------------------------------------------------------------
# Slurm


def slurm(cmd, what):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=SLURM_TIMEOUT_S)
    except FileNotFoundError:
        raise CampaignError(f"{cmd[0]} not found: Slurm's client commands are not installed here (Debian: slurm-client)"
                            f"; nothing was submitted")
    except subprocess.TimeoutExpired:
        raise CampaignError(f"{what}: `{' '.join(cmd)}` did not answer in {SLURM_TIMEOUT_S} s; nothing was submitted")


def check_slurm():
    conf = os.environ.get("SLURM_CONF")
    if conf and not os.path.isfile(conf):
        raise CampaignError(f"SLURM_CONF={conf} does not exist; nothing was submitted")
    ping = slurm(["scontrol", "ping"], "the Slurm controller")
    # "Slurmctld(primary) at HOST is UP" (a backup controller may be down: one that is up is enough).
    if not re.search(r"\bis UP\b", ping.stdout):
        said = " ".join((ping.stdout + ping.stderr).split())
        raise CampaignError(f"the Slurm controller does not answer (`scontrol ping`: {said}); nothing was submitted")


def slurm_config_value(name):
    """A value of the running controller's configuration (`scontrol show config`), or None."""
    done = slurm(["scontrol", "show", "config"], "scontrol show config")
    for line in done.stdout.splitlines():
        key, _, value = line.partition("=")
        if key.strip() == name:
            return value.strip()
    return None


def slurm_queue(job_name):
    """{task id: Slurm state} of this campaign's array tasks still in the queue."""
    done = slurm(["squeue", "-h", "-r", f"--name={job_name}", "-o", "%K %T"], "squeue")
    if done.returncode != 0:
        raise CampaignError(f"squeue failed: {' '.join(done.stderr.split())}")
    queue = {}
    for line in done.stdout.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0].isdigit():
            queue[int(parts[0])] = parts[1]
    return queue


def local_running(state_dir, task_id):
    """Whether task_id runs on this machine now (its .running file names a live process here)."""
    try:
        with open(task_base(state_dir, task_id) + ".running", encoding="utf-8") as f:
            host, pid, _ = (f.read().split() + ["", "", ""])[:3]
    except FileNotFoundError:
        return False
    if host != socket.gethostname() or not pid.isdigit():
        return False
    try:
        os.kill(int(pid), 0)
        return True
    except ProcessLookupError:
        return False
    except PermissionError:
        return True


def task_exit(state_dir, task_id):
    try:
        with open(task_base(state_dir, task_id) + ".rc", encoding="utf-8") as f:
            return int(f.read().strip() or "-1")
    except (FileNotFoundError, ValueError):
        return None


def task_states(manifest, ever_submitted, queue):
    """Per task: (state, done trials)."""
    out = []
    for task in manifest["tasks"]:
        done = done_trials(task)
        if task["id"] in queue:
            state = "running" if queue[task["id"]] in SLURM_RUNNING else "pending"
        elif local_running(manifest["dir"], task["id"]):
            state = "running"
        elif done >= len(task["trials"]):
            state = "done"
        elif task["id"] in ever_submitted:
            state = "failed"
        else:
            state = "not submitted"
        out.append((state, done))
    return out


# ---------------------------------------------------------------------------------------------------------------------
# Commands


def default_dir(campaign):
    name = os.path.basename(campaign)
    if name.endswith(".jobs"):
        name = name[:-len(".jobs")]
    return os.path.join("campaigns", name)


def find_artvs(build):
    artvs = os.path.abspath(os.path.join(build, "bin", "artvs"))
    if not (os.path.isfile(artvs) and os.access(artvs, os.X_OK)):
        raise CampaignError(f"no build at {build}: {artvs} does not exist (build it with `make build`, or pass "
                            f"--build BUILD_DIR); nothing was submitted")
    return artvs


def cmd_submit(a):
    if a.threads < 1:
        raise CampaignError("--threads must be at least 1")
    cpus = a.cpus_per_task or a.threads
    if cpus < a.threads:
        raise CampaignError(f"--cpus-per-task {cpus} is less than --threads {a.threads}")
    artvs = find_artvs(a.build)
    state_dir = os.path.abspath(a.dir or default_dir(a.campaign))
    paths = state_paths(state_dir)
    tasks = plan_tasks(a.campaign, artvs, state_dir)  # every line checked before anything else happens
    trials = len(unique_trials(tasks))
    manifest = {"campaign": os.path.abspath(a.campaign), "campaign_digest": file_digest(a.campaign),
                "dir": state_dir, "cwd": os.getcwd(), "artvs": artvs, "threads": a.threads,
                "job_name": "artvs-" + os.path.basename(state_dir) + "-" +
                            hashlib.sha256(state_dir.encode()).hexdigest()[:8],
                "tasks": tasks}
    for d in (paths["tasks"], paths["logs"], paths["shards"]):
        os.makedirs(d, exist_ok=True)
    seeded = sum(seed_shard(t) for t in tasks)
    if seeded:
        print(f"campaign: {seeded} trial record(s) taken over from the output files and earlier shards")
    todo = [t for t in tasks if done_trials(t) < len(t["trials"])]
    left = trials - len(unique_trials(tasks, done=True))
    print(f"campaign: {len(tasks)} task(s), {trials} trial(s); {len(todo)} task(s) with {left} trial(s) to run")
    if not todo:
        write_manifest(paths, manifest)
        print("campaign: nothing to submit: every trial is on record (`campaign.py collect` merges them)")
        return 0
    queue = {}
    if a.scheduler == "slurm":
        check_slurm()
        queue = slurm_queue(manifest["job_name"])
    else:
        queue = {t["id"]: "RUNNING" for t in tasks if local_running(state_dir, t["id"])}
    if queue:
        old = None
        if os.path.exists(paths["manifest"]):
            with open(paths["manifest"], encoding="utf-8") as f:
                old = json.load(f)
        same = ("tasks", "artvs", "threads", "cwd")
        if old is not None and any(old.get(k) != manifest[k] for k in same):
            raise CampaignError(f"the campaign (its lines, build, threads or folder) changed while {len(queue)} of "
                                f"its tasks are still queued or running "
                                f"(job name {manifest['job_name']}): wait for them or cancel them "
                                f"(scancel --name={manifest['job_name']}); nothing was submitted")
        busy = sorted(t["id"] for t in todo if t["id"] in queue)
        if busy:
            print(f"campaign: task(s) {','.join(map(str, busy))} still queued or running: not submitted again")
        todo = [t for t in todo if t["id"] not in queue]
        if not todo:
            return 0
    ids = [t["id"] for t in todo]
    if not a.dry_run:
        write_manifest(paths, manifest)
    for t in tasks:  # the same scripts as any earlier submission of this campaign (checked above)
        script = task_base(state_dir, t["id"]) + ".sh"
        with open(script, "w", encoding="utf-8") as f:
            f.write(task_script(t, manifest))
        os.chmod(script, 0o755)
    if a.scheduler == "local":
        if a.dry_run:
            print(f"campaign: would run task(s) {','.join(map(str, ids))} here (--dry-run: nothing ran)")
            return 0
        return run_local(manifest, todo, a.workers or max(1, (os.cpu_count() or 1) // a.threads))
    max_array = slurm_config_value("MaxArraySize")
    if max_array and max_array.isdigit() and max(ids) >= int(max_array):
        raise CampaignError(f"task {max(ids)} is beyond the cluster's MaxArraySize ({max_array}): split the "
                            f"campaign file into campaigns of at most {max_array} tasks")
    options = {"cpus_per_task": cpus, "partition": a.partition, "time": a.time, "mem": a.mem,
               "sbatch_args": a.sbatch_arg}
    with open(paths["array"], "w", encoding="utf-8") as f:
        f.write(sbatch_header(manifest, options))
    array = ",".join(map(str, ids)) + (f"%{a.max_running}" if a.max_running else "")
    test = slurm(["sbatch", "--test-only", f"--array={array}", paths["array"]], "sbatch --test-only")
    if test.returncode != 0:
        raise CampaignError(f"Slurm refuses the job array (`sbatch --test-only`: {' '.join(test.stderr.split())}); "
                            f"nothing was submitted")
    if a.dry_run:
        print(f"campaign: Slurm accepts the job array; would submit task(s) {','.join(map(str, ids))} "
              f"(--dry-run: nothing was submitted)")
        return 0
    done = slurm(["sbatch", "--parsable", f"--array={array}", paths["array"]], "sbatch")
    if done.returncode != 0:
        raise CampaignError(f"sbatch failed: {' '.join(done.stderr.split())}")
    job = done.stdout.strip().split(";")[0]
    record_submission(state_dir, {"scheduler": "slurm", "job": job, "tasks": ids, "time": time.time()})
    print(f"campaign: submitted job array {job} (task(s) {','.join(map(str, ids))}); "
          f"follow it with `campaign.py status {a.campaign}`")
    return 0


def write_manifest(paths, manifest):
    with open(paths["manifest"] + ".tmp", "w", encoding="utf-8") as f:
        json.dump(manifest, f, indent=1)
        f.write("\n")
    os.replace(paths["manifest"] + ".tmp", paths["manifest"])


def run_local(manifest, todo, workers):
    """The same task scripts, W at a time on this machine (what an array task runs on a node)."""
    state_dir = manifest["dir"]
    record_submission(state_dir, {"scheduler": "local", "job": f"local-{os.getpid()}",
                                  "tasks": [t["id"] for t in todo], "time": time.time()})
    procs = {}

    def run(task):
        with open(log_path(state_dir, task["id"]), "a", encoding="utf-8") as log:
            p = subprocess.Popen(["bash", task_base(state_dir, task["id"]) + ".sh"], stdout=log,
                                 stderr=subprocess.STDOUT, start_new_session=True)
            procs[task["id"]] = p
            return task["id"], p.wait()

    print(f"campaign: running {len(todo)} task(s) here, {workers} at a time (logs in {state_dir}/logs)")
    failed = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(run, t) for t in todo]
        try:
            for f in concurrent.futures.as_completed(futures):
                task_id, rc = f.result()
                print(f"campaign: task {task_id} {'finished' if rc == 0 else f'failed (exit {rc})'}", flush=True)
                if rc != 0:
                    failed.append(task_id)
        except KeyboardInterrupt:
            for f in futures:
                f.cancel()
            for p in procs.values():
                if p.poll() is None:
                    os.killpg(p.pid, signal.SIGTERM)
            raise
    if failed:
        warn(f"task(s) {','.join(map(str, sorted(failed)))} failed: see their logs; submit again to resume them")
        return 1
    return 0


def cmd_status(a):
    state_dir = os.path.abspath(a.dir or default_dir(a.campaign))
    manifest = load_manifest(state_dir, a.campaign)
    subs = submissions(state_dir)
    ever = {t for s in subs for t in s["tasks"]}
    queue = {}
    if any(s["scheduler"] == "slurm" for s in subs):
        try:
            queue = slurm_queue(manifest["job_name"])
        except CampaignError as e:
            warn(f"cannot read the Slurm queue ({e}): queued tasks show as failed")
    states = task_states(manifest, ever, queue)
    rows = []
    for task, (state, done) in zip(manifest["tasks"], states):
        rows.append({"task": task["id"], "state": state, "done": done, "trials": len(task["trials"]),
                     "out": task["out"], "shard": task["shard"], "exit": task_exit(state_dir, task["id"]),
                     "log": log_path(state_dir, task["id"])})
    counts = {s: sum(r["state"] == s for r in rows) for s in ("done", "running", "pending", "failed",
                                                               "not submitted")}
    # Totals count distinct trials: two tasks may select the same trial of the same file.
    total = {"tasks": len(rows), **counts, "trials": len(unique_trials(manifest["tasks"])),
             "trials_done": len(unique_trials(manifest["tasks"], done=True)),
             "trials_running": sum(r["trials"] - r["done"] for r in rows if r["state"] == "running"),
             "jobs": [s["job"] for s in subs]}
    if a.json:
        print(json.dumps({"tasks": rows, "total": total}, indent=1))
        return 0
    print(f"campaign {manifest['campaign']} ({state_dir}); submissions: {', '.join(total['jobs']) or 'none'}")
    print(f"{'task':>4}  {'state':<13} {'trials':>9}  output")
    for r in rows:
        extra = ""
        if r["state"] == "failed":
            why = f"exit {r['exit']}" if r["exit"] is not None else "no exit status: cancelled or lost"
            extra = f"  ({why}; {r['log']})"
        print(f"{r['task']:>4}  {r['state']:<13} {r['done']:>4}/{r['trials']:<4}  {r['out']} "
              f"shard {r['shard'][0]}/{r['shard'][1]}{extra}")
    print(f"tasks: {counts['done']} done, {counts['running']} running, {counts['pending']} pending, "
          f"{counts['failed']} failed, {counts['not submitted']} not submitted; trials: {total['trials_done']}/"
          f"{total['trials']} done, {total['trials_running']} in running tasks")
    return 0


def merge_key(record):
    return (record.get("label", ""), record.get("perturbed", False), record.get("poster", ""),
            record.get("clock", ""), record.get("seed", 0), record.get("index", -1))


def cmd_collect(a):
    state_dir = os.path.abspath(a.dir or default_dir(a.campaign))
    manifest = load_manifest(state_dir, a.campaign)
    artvs = find_artvs(a.build) if a.build else manifest["artvs"]
    if not os.access(artvs, os.X_OK):
        raise CampaignError(f"{artvs} does not exist: pass --build BUILD_DIR")
    os.chdir(manifest["cwd"])  # the lines' paths are relative to where the campaign was submitted
    outs = {}
    for task in manifest["tasks"]:
        outs.setdefault(task["out"], []).append(task)
    written, missing = [], 0
    for out, tasks in outs.items():
        # What the output file already holds stays, in its order (an earlier collect, a single-machine run); the
        # shards' other records follow, sorted by row and trial index, so the file never depends on which task
        # finished first.
        kept = {}
        for line, record in read_records(out):
            kept.setdefault(merge_key(record), line)
        new = {}
        for t in tasks:
            missing += len(t["trials"]) - done_trials(t)
            for line, record in read_records(t["shard_file"]):
                if merge_key(record) not in kept:
                    new.setdefault(merge_key(record), line)
        if not kept and not new:
            warn(f"{out}: no trials on record yet")
            continue
        if new or not os.path.exists(out):
            if os.path.dirname(out):
                os.makedirs(os.path.dirname(out), exist_ok=True)
            with open(out + ".tmp", "w", encoding="utf-8") as f:
                f.write("".join(line + "\n" for line in kept.values()))
                f.write("".join(new[k] + "\n" for k in sorted(new)))
            os.replace(out + ".tmp", out)
        written.append(out)
        print(f"campaign: {out}: {len(kept) + len(new)} trial(s), {len(new)} new", file=sys.stderr)
    if not written:
        raise CampaignError("no trial on record in any shard: nothing to report")
    report = os.path.join(state_dir, "report")
    done = subprocess.run([artvs, "report", *written, "--csv", report + ".csv", "--json", report + ".json"],
                          capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise CampaignError(f"artvs report failed: {done.stderr.strip()}")
    with open(report + ".md", "w", encoding="utf-8") as f:
        f.write(done.stdout)
    sys.stdout.write(done.stdout)
    sys.stderr.write(done.stderr)
    print(f"campaign: report in {report}.md (.csv, .json)", file=sys.stderr)
    if missing:
        warn(f"{missing} trial(s) not on record yet: the report is partial (`campaign.py status {a.campaign}`)")
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="campaign.py", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)

    def common(s):
        s.add_argument("campaign", help="campaign file (.jobs: one `artvs sim` argument line per job)")
        s.add_argument("--dir", help="the campaign's folder (default: campaigns/<campaign name>)")

    s = sub.add_parser("submit", help="submit the tasks that lack trials (Slurm job array, or here with --scheduler "
                                      "local)")
    common(s)
    s.add_argument("--scheduler", choices=("slurm", "local"), default="slurm")
    s.add_argument("--build", default="build", help="build folder holding bin/artvs (default: build)")
    s.add_argument("--threads", type=int, default=1, help="threads per trial (default 1)")
    s.add_argument("--cpus-per-task", type=int, help="Slurm CPUs per array task (default: --threads)")
    s.add_argument("--partition", help="Slurm partition (default: the cluster's default)")
    s.add_argument("--time", help="Slurm time limit per task, e.g. 4:00:00 (default: the partition's)")
    s.add_argument("--mem", help="Slurm memory per task, e.g. 1G (default: the cluster's)")
    s.add_argument("--max-running", type=int, help="at most K array tasks at once (Slurm --array=...%%K)")
    s.add_argument("--sbatch-arg", action="append", help="another sbatch option, e.g. --sbatch-arg=--account=lab")
    s.add_argument("--workers", type=int,
                   help="--scheduler local: tasks at a time (default: the CPU count / --threads)")
    s.add_argument("--dry-run", action="store_true", help="check everything and say what would run; submit nothing")
    s.set_defaults(run=cmd_submit)
    s = sub.add_parser("status", help="done / running / pending / failed tasks and their trials")
    common(s)
    s.add_argument("--json", action="store_true", help="machine-readable")
    s.set_defaults(run=cmd_status)
    s = sub.add_parser("collect", help="merge the shards into the campaign's --out files and run artvs report")
    common(s)
    s.add_argument("--build", help="build folder holding bin/artvs (default: the one submit used)")
    s.set_defaults(run=cmd_collect)
    a = p.parse_args(argv)
    try:
        return a.run(a)
    except CampaignError as e:
        message = str(e)
        if a.command == "submit" and "nothing was submitted" not in message:
            message += "; nothing was submitted"
        fail(message)


if __name__ == "__main__":
    sys.exit(main())
