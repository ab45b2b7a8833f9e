#!/usr/bin/python3
"""Figures for people from the machine-readable results (Debian's python3-matplotlib).

  plot-results.py summary --out FIG.png [--artvs build/bin/artvs] [--title T] TRIALS.jsonl...
      Left: convergence rate per row with its 95% Wilson interval (the rows and figures of `artvs report`,
      which this calls, so the figure and the table cannot disagree), and the paper's Table I rate where the
      row is a classical baseline on the Hollywood poster. Right: final position error of every converged
      trial, log scale, with the row mean.
  plot-results.py trace --out FIG.png TRACE.csv...
      Per-iteration traces (`artvs sim --trace DIR`): position and orientation error (log scale), the number
      of matches (dashed: how many agree with the simulator's ground truth), and the phase switch
      (coarse -> tiled) where a trace has one.

Each command also prints the plotted rows as text, one per line.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")  # files only, no display
matplotlib.rcParams["svg.fonttype"] = "none"  # SVG text stays text: searchable and editable
import matplotlib.pyplot as plt  # noqa: E402

# The paper's Table I (Gazebo, Hollywood poster, 500 trials): converged % (unperturbed, perturbed).
PAPER_RATES = {"sift": (94.8, 38.8), "akaze": (90.6, 64.8), "orb": (95.4, 48.0)}
HOLLYWOOD = "hollywood/poster.png"


def fail(message):
    sys.exit(f"plot-results: {message}")


def read_jsonl(paths):
    records = []
    for path in paths:
        try:
            with open(path, encoding="utf-8") as f:
                for number, line in enumerate(f, 1):
                    if not line.strip():
                        continue
                    try:
                        records.append(json.loads(line))
                    except json.JSONDecodeError as e:
                        fail(f"{path}:{number}: not a JSON object ({e.msg})")
        except OSError as e:
            fail(f"cannot read {path}: {e.strerror}")
    return records


def row_key(r):
    return (r.get("label", r.get("method", "?")), bool(r.get("perturbed", False)), r.get("poster", ""),
            r.get("clock", ""))


def row_name(key, keys):
    label, perturbed, poster, clock = key
    name = label + (" perturbed" if perturbed else "")
    if len({k[2] for k in keys}) > 1 and poster:  # the poster's folder names it: hollywood, Solvay
        name += " @ " + os.path.basename(os.path.dirname(poster))
    if len({k[3] for k in keys if k[:2] == key[:2]}) > 1 and clock:
        name += f" [{clock}]"
    return name


def report_rows(artvs, files):
    """The summary rows exactly as `artvs report` computes them."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "rows.json")
        done = subprocess.run([artvs, "report", *files, "--json", out], stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True)
        if done.returncode != 0:
            fail(f"artvs report failed: {done.stderr.strip()}")
        with open(out, encoding="utf-8") as f:
            return json.load(f)


def paper_rate(key):
    label, perturbed, poster, _ = key
    method = label.split("-")[0]
    if method not in PAPER_RATES or not poster.endswith(HOLLYWOOD):
        return None
    return PAPER_RATES[method][1 if perturbed else 0]


def plot_summary(args):
    if not os.access(args.artvs, os.X_OK):
        fail(f"{args.artvs} is not an executable artvs program (build it, or pass --artvs)")
    records = read_jsonl(args.files)
    if not records:
        fail("no trial records in the given files")
    rows = report_rows(args.artvs, args.files)
    keys = [(r["label"], r["perturbed"], r.get("poster", ""), r.get("clock", "")) for r in rows]
    errors = {k: [] for k in keys}
    seen = set()
    for r in records:  # converged trials per row, each (row, index, seed) once, as in the report
        k, ident = row_key(r), (row_key(r), r.get("index"), r.get("seed"))
        if r.get("converged") and k in errors and ident not in seen:
            errors[k].append(max(float(r["et_cm"]), 1e-4))
        seen.add(ident)

    names = [row_name(k, keys) for k in keys]
    fig, (ax_rate, ax_err) = plt.subplots(1, 2, figsize=(11, 1.8 + 0.4 * len(rows)), sharey=True)
    ys = list(range(len(rows)))[::-1]
    for y, name, row, key in zip(ys, names, rows, keys):
        ax_rate.errorbar(row["rate"], y, xerr=[[row["rate"] - row["rate_lo"]], [row["rate_hi"] - row["rate"]]],
                         fmt="o", color="tab:blue", capsize=3)
        paper = paper_rate(key)
        if paper is not None:
            ax_rate.plot(paper, y, "D", color="tab:red", markerfacecolor="none")
        e = errors[key]
        if e:
            ax_err.plot(e, [y] * len(e), "|", color="tab:blue", alpha=0.5, markersize=10)
            ax_err.plot(sum(e) / len(e), y, "o", color="black")
        print(f"{name}: {row['converged']}/{row['trials']} "
              f"converged, {row['rate']:.1f}% ({row['rate_lo']:.1f}-{row['rate_hi']:.1f})"
              + (f", paper {paper:.1f}%" if paper is not None else ""))
    # Each axis label carries its trial count, so a row run on fewer poses than the others (partial) shows.
    ax_rate.set_yticks(ys, [f"{name} ({r['trials']} trial{'' if r['trials'] == 1 else 's'})"
                            for name, r in zip(names, rows)])
    ax_rate.set_xlim(0, 102)
    ax_rate.set_xlabel("converged [%], 95% Wilson interval")
    ax_rate.plot([], [], "o", color="tab:blue", label="these trials")
    if any(paper_rate(k) is not None for k in keys):
        ax_rate.plot([], [], "D", color="tab:red", markerfacecolor="none", label="paper, Table I (500 trials)")
    ax_rate.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, fontsize="small", frameon=False)
    ax_err.set_xscale("log")
    ax_err.set_xlabel("final position error, converged trials [cm]")
    ax_err.plot([], [], "o", color="black", label="mean")
    ax_err.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), fontsize="small", frameon=False)
    for ax in (ax_rate, ax_err):
        ax.grid(axis="x", alpha=0.3)
    if args.title:
        fig.suptitle(args.title)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)


def read_trace(path):
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail(f"cannot read {path}: {e.strerror}")
    needed = {"iteration", "et_cm", "er_deg", "matches", "phase"}
    if not rows or not needed <= set(rows[0]):
        fail(f"{path}: not an artvs trace (needs the columns {', '.join(sorted(needed))})")
    columns = needed | ({"correct"} & set(rows[0]))  # traces before the ground-truth count lack it
    try:
        return {c: [float(r[c]) for r in rows] for c in columns}
    except ValueError as e:
        fail(f"{path}: {e}")


def plot_trace(args):
    fig, (ax_e, ax_m) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, height_ratios=[2, 1])
    for path in args.files:
        t = read_trace(path)
        name = os.path.splitext(os.path.basename(path))[0]
        it = t["iteration"]
        (line,) = ax_e.plot(it, [max(v, 1e-4) for v in t["et_cm"]], label=f"{name}: position [cm]")
        ax_e.plot(it, [max(v, 1e-4) for v in t["er_deg"]], "--", color=line.get_color(),
                  label=f"{name}: orientation [deg]")
        ax_m.plot(it, t["matches"], color=line.get_color(), label=name)
        if "correct" in t:
            ax_m.plot(it, t["correct"], "--", color=line.get_color(), label=f"{name}: correct")
        switch = next((i for i, p in zip(it, t["phase"]) if p > 0), None)
        for ax in (ax_e, ax_m):
            if switch is not None:
                ax.axvline(switch, color=line.get_color(), alpha=0.4, linestyle=":")
        print(f"{name}: {len(it)} iterations, final {t['et_cm'][-1]:.3f} cm / {t['er_deg'][-1]:.3f} deg, "
              + (f"switch at {int(switch)}" if switch is not None else "no switch")
              + (f", first iteration {int(t['correct'][0])} of {int(t['matches'][0])} matches correct"
                 if "correct" in t else ""))
    ax_e.set_yscale("log")
    ax_e.set_ylabel("error to the desired pose")
    ax_e.legend(fontsize="small")
    ax_m.set_ylabel("matches (dashed: correct)")
    ax_m.set_xlabel("iteration (dotted: switch to tiled matching)")
    for ax in (ax_e, ax_m):
        ax.grid(alpha=0.3)
    if args.title:
        fig.suptitle(args.title)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    s = sub.add_parser("summary", help="convergence and final error per row, from trial JSONL files")
    s.add_argument("--artvs", default="build/bin/artvs", help="the artvs program (for its report)")
    t = sub.add_parser("trace", help="error and matches per iteration, from trace CSV files")
    for p in (s, t):
        p.add_argument("--out", required=True, help="figure file (.png, .svg or .pdf)")
        p.add_argument("--title", default="")
        p.add_argument("files", nargs="+")
    args = parser.parse_args()
    (plot_summary if args.command == "summary" else plot_trace)(args)


if __name__ == "__main__":
    main()
