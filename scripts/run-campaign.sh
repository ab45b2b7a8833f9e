#!/usr/bin/env bash
# Runs a campaign: a file of `artvs sim` argument lines (one job per line, '#' starts a comment), WORKERS jobs at
# a time, each single-threaded (on a small machine, parallel trials give more trials per hour than parallel
# kernels). Every job runs with --resume, so a stopped campaign picks up where it ended: run it again.
# Usage: scripts/run-campaign.sh JOBS [WORKERS=2] [BUILD=build]
# Progress: one line per finished trial in the job's log (its --out path with .log for .jsonl, per shard).
# Jobs that share an --out file must select disjoint trials (shards do): --resume reads the file only at the start,
# so two running jobs can both run a trial neither had found (the records are identical; `artvs report` drops repeats).
set -euo pipefail
jobs=${1:?usage: scripts/run-campaign.sh JOBS [WORKERS] [BUILD]}; workers=${2:-2}; build=${3:-build}
artvs="$build/bin/artvs"
[ -x "$artvs" ] || { echo "run-campaign: $artvs not built (make build)" >&2; exit 2; }
# The jobs run a private copy of the binary: a rebuild of the tree during a campaign of hours would otherwise make
# every job that starts while the linker writes it fail ("Permission denied").
bin_copy=$(mktemp -d)
trap 'rm -rf "$bin_copy"' EXIT
cp "$artvs" "$bin_copy/artvs"
artvs="$bin_copy/artvs"
run_job() {
  local artvs=$1; shift
  local out shard
  out=$(sed -n 's/.*--out \([^ ]*\).*/\1/p' <<<"$*")
  [ -n "$out" ] || { echo "run-campaign: job without --out: $*" >&2; return 2; }
  shard=$(sed -n 's/.*--shard \([0-9]*\)\/.*/\1/p' <<<"$*")
  mkdir -p "$(dirname "$out")"
  # shellcheck disable=SC2068
  OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE OPENCV_FOR_THREADS_NUM=1 nice -n 5 \
    "$artvs" sim $@ --threads 1 --resume 2>>"${out%.jsonl}${shard:+.shard$shard}.log"
}
export -f run_job
grep -v '^\s*\(#\|$\)' "$jobs" | xargs -P "$workers" -I{} bash -c "run_job '$artvs' {}"
