#!/usr/bin/env bash
# The servo node's overhead and loop latency over ROS 1 (TCPROS) and over ROS 2's DDS (Cyclone, loopback), one after
# the other in one run, with the ratio of their end-to-end latencies (the machine is shared: compare within a run).
#   scripts/bench-ros-transports.sh [BUILD=build] [FRAMES=150] > results/ros2_overhead.txt
set -euo pipefail
build=${1:-build}
frames=${2:-150}
ros1=$("$build/bin/bench_ros_overhead" "$frames" orb)
ros2=$("$build/bin/bench_ros2_overhead" "$frames" orb)
echo "== ROS 1 (TCPROS)"
echo "$ros1"
echo "== ROS 2 (Cyclone DDS)"
echo "$ros2"
lat() { awk -F'  +' '/end-to-end: image stamp/ {print $2}' <<<"$1" | awk '{print $1}'; }
own() { awk -F'  +' '/node.s own overhead/ {print $2}' <<<"$1" | awk '{print $1}'; }
echo "== in this run"
awk -v a="$(lat "$ros2")" -v b="$(lat "$ros1")" -v c="$(own "$ros2")" -v d="$(own "$ros1")" 'BEGIN {
  printf "end-to-end latency, DDS / ROS 1: %.2f (%.1f ms / %.1f ms, medians)\n", a / b, a, b
  printf "node overhead per frame, DDS / ROS 1: %.2f (%.3f ms / %.3f ms, medians)\n", c / d, c, d }'
