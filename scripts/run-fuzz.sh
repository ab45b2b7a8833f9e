#!/usr/bin/env bash
# Builds the libFuzzer targets with clang in their own build folder and runs each for a bounded time: the checkpoint
# parsers for [seconds, default 60], then the ROS 2 CDR samples, the MCAP and sqlite3 rosbag2 readers and the external
# detector's answer lines for ARTVS_FUZZ_EXTRA_SECONDS each (default 12: under a minute together).
# Usage: scripts/run-fuzz.sh [seconds]; ARTVS_FUZZ_BUILD overrides the build folder (default build-fuzz).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${ARTVS_FUZZ_BUILD:-$ROOT/build-fuzz}"
SECONDS_TO_RUN="${1:-60}"
EXTRA_SECONDS="${ARTVS_FUZZ_EXTRA_SECONDS:-12}"
FIXTURES="$ROOT/../shared/fixtures/vit"

cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DARTVS_BUILD_FUZZ=ON -DARTVS_BUILD_TESTS=OFF -DARTVS_BUILD_BENCH=OFF >/dev/null
EXTRA_TARGETS=(fuzz_detector_answer)
# The ROS 2 targets exist where Cyclone DDS is installed (fuzz/CMakeLists.txt).
# grep without -q reads the whole list: an early exit would kill cmake with SIGPIPE and, under pipefail, fail the test.
if cmake --build "$BUILD" --target help | grep '^fuzz_ros2_cdr:' >/dev/null; then
  EXTRA_TARGETS+=(fuzz_ros2_cdr fuzz_mcap fuzz_db3)
else
  echo "run-fuzz: no Cyclone DDS: the ROS 2 fuzz targets are not built"
fi
cmake --build "$BUILD" --target fuzz_checkpoint "${EXTRA_TARGETS[@]}"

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

# The other targets, each from a few valid inputs.
SEEDS="$BUILD/fuzz-seeds"
mkdir -p "$SEEDS"/{fuzz_ros2_cdr,fuzz_mcap,fuzz_db3,fuzz_detector_answer}
printf '{"id": 7, "detections": [{"box": [1, 2, 30, 20], "score": 0.5}, {"box": [0, 0, 64, 48], "score": 1, "mask": null}]}' \
  > "$SEEDS/fuzz_detector_answer/two.json"
printf '{"id": 7, "error": "no target"}' > "$SEEDS/fuzz_detector_answer/error.json"
# CDR seeds: the first byte picks the type (fuzz/fuzz_ros2_cdr.cpp: 0 Image, 1 CameraInfo, 2 TwistStamped, 3 String).
ROS2_FIXTURES="$ROOT/../shared/fixtures/ros2"
for f in image_bgr8:0 image_32fc1:0 image_16uc1:0 camera_info:1 twist_stamped:2 string_state:3; do
  [ -f "$ROS2_FIXTURES/${f%%:*}.cdr" ] &&
    { printf "\\x$(printf %02x "${f##*:}")"; cat "$ROS2_FIXTURES/${f%%:*}.cdr"; } > "$SEEDS/fuzz_ros2_cdr/${f%%:*}"
done
printf '\x04\x00\x01\x00\x00\x00\x00\x00\x00\x00\x00\xf0\x3f' > "$SEEDS/fuzz_ros2_cdr/float64"
# Recordings from the independent writers of the replay tests, where node and python3 are there.
MSGS="$SEEDS/messages.json"
printf '[{"topic":"/a","type":"std_msgs/msg/Float64","log_time":"5","cdr_hex":"000100000000000000000000f03f"},%s]' \
  '{"topic":"/b","type":"std_msgs/msg/String","log_time":3,"cdr_hex":"0001000003000000686900"}' > "$MSGS"
if [ -d "$ROOT/tests/ros2/cdr_reference/node_modules/@mcap/core" ] && command -v node >/dev/null; then
  for mode in chunked unchunked lz4 zstd; do
    node "$ROOT/tests/ros2/cdr_reference/write_mcap.mjs" "$MSGS" "$SEEDS/fuzz_mcap/$mode.mcap" "$mode" || true
  done
fi
command -v python3 >/dev/null && python3 "$ROOT/tests/ros2/write_db3.py" "$MSGS" "$SEEDS/fuzz_db3/two.db3" || true

for target in "${EXTRA_TARGETS[@]}"; do
  echo "run-fuzz: $target for ${EXTRA_SECONDS} s"
  mkdir -p "$BUILD/fuzz-corpus-$target"
  "$BUILD/bin/$target" "$BUILD/fuzz-corpus-$target" "$SEEDS/$target" -max_total_time="$EXTRA_SECONDS" \
    -max_len=65536 -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$BUILD/fuzz-artifacts/$target-" \
    -print_final_stats=1
done
