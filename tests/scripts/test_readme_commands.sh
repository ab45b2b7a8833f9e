#!/usr/bin/env bash
# The README's "Ways in" commands run as a user types them (the sh block after the marker line), from a folder
# laid out like the repository root (build/ is the build tree under test), and give what the README says: one
# trial record, its table, the two rendered views with depth, and one servo step's twist and overlay.
# Usage: test_readme_commands.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(realpath "$1")
src=$(realpath "$2")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
awk '/<!-- readme-commands: run by tests\/scripts\/test_readme_commands.sh -->/{f=1; next}
     f && /^```sh/{g=1; next} g && /^```/{exit} g' "$src/README.md" >"$work/commands.sh"
[ -s "$work/commands.sh" ] || { echo "FAIL: README.md lost its commands block (or its marker)"; exit 1; }
grep -q '^build/bin/artvs servo' "$work/commands.sh" || { echo "FAIL: no servo step in the block"; exit 1; }
ln -s "$build" "$work/build"
cd "$work"
if ! bash -euo pipefail commands.sh >out.txt 2>err.txt; then
  echo "FAIL: the README's commands did not run as typed"; cat commands.sh out.txt err.txt; exit 1
fi
fail() { echo "FAIL: $*"; cat out.txt; exit 1; }
[ "$(grep -c . orb.jsonl)" -eq 1 ] || fail "orb.jsonl should hold one record"
grep -q '"index":5,' orb.jsonl || fail "the record is not trial 5"
grep -q '^| orb | no | 1 |' out.txt || fail "the report has no orb row for the one trial"
for f in desired.png current.png current_depth.npy overlay.png; do [ -s "$f" ] || fail "$f missing"; done
grep -qi 'twist' out.txt || fail "the servo step printed no twist"
echo "README commands: ok ($(grep -c '^build/bin/artvs' commands.sh) commands)"
