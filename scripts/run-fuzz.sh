#!/usr/bin/env bash
# Builds the libFuzzer target for the checkpoint parsers with clang in its own build folder and runs it for a
# bounded time. Usage: scripts/run-fuzz.sh [seconds, default 60]
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="$ROOT/build-fuzz"
SECONDS_TO_RUN="${1:-60}"
FIXTURES="$ROOT/../shared/fixtures/vit"

cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DARTVS_BUILD_FUZZ=ON -DARTVS_BUILD_TESTS=OFF -DARTVS_BUILD_BENCH=OFF >/dev/null
cmake --build "$BUILD" --target fuzz_checkpoint

# Seed corpus: the fixture configs, the head of each fixture checkpoint (header + the first tensors), and a tiny
# valid file, so that the fuzzer starts from real headers.
CORPUS="$BUILD/fuzz-corpus"
mkdir -p "$CORPUS"
printf '\x4a\x00\x00\x00\x00\x00\x00\x00{"w":{"dtype":"F16","shape":[2],"data_offsets":[0,4]},"__metadata__":{"a":"b"}}    \x00\x3c\x00\xc0' \
  > "$CORPUS/tiny.safetensors"
if [ -d "$FIXTURES" ]; then
  for d in "$FIXTURES"/*/; do
    name="$(basename "$d")"
    [ -f "$d/config.json" ] && cp "$d/config.json" "$CORPUS/$name.config.json"
    [ -f "$d/model.safetensors" ] && head -c 16384 "$d/model.safetensors" > "$CORPUS/$name.head.safetensors"
  done
else
  echo "run-fuzz: $FIXTURES not found; seeding with the tiny file only"
fi

mkdir -p "$BUILD/fuzz-artifacts"
"$BUILD/bin/fuzz_checkpoint" "$CORPUS" -max_total_time="$SECONDS_TO_RUN" -max_len=20000 -timeout=10 \
  -rss_limit_mb=2048 -artifact_prefix="$BUILD/fuzz-artifacts/" -print_final_stats=1
