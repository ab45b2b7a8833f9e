#!/usr/bin/env bash
# Installs every Debian package the project needs. Idempotent: quiet and fast when all are present.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config clang libclang-rt-14-dev
  libeigen3-dev libopencv-dev libopencv-contrib-dev libdnnl-dev
  nlohmann-json3-dev libcli11-dev libyaml-cpp-dev libspdlog-dev libfmt-dev
  ocl-icd-opencl-dev opencl-headers libgtest-dev libgmock-dev libbenchmark-dev
  libvisp-dev visp-images-data  # ocl-icd: the Debian oneDNN CMake package requires OpenCL
  libembree-dev  # ray casting of the 3D scenes (src/artvs/simulation/mesh_renderer.h)
  python3-matplotlib  # figures (scripts/plot-results.py)
  clang-format cppcheck  # make lint
  chromium  # the HTML report's test opens it headless (tests/browser)
  slurm-wlm munge  # cluster campaigns (scripts/campaign.py); the test starts a private single-node Slurm
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module artvs (python/) and its tests
  # ROS 1 from Debian (ros/): the nodes, their tests' private rosmaster, rosbag, and the command-line tools the docs
  # use (rosservice call, rostopic echo: they need the Python message packages of the types they print)
  libroscpp-dev libcv-bridge-dev libtf2-ros-dev libtf2-eigen-dev librosbag-dev libstd-srvs-dev
  libmessage-filters-dev libgeometry-msgs-dev libsensor-msgs-dev libdiagnostic-msgs-dev
  python3-rosmaster python3-roslaunch python3-rosbag python3-rostopic python3-rosservice
  python3-std-srvs python3-geometry-msgs python3-std-msgs python3-sensor-msgs
  # ROS 2 over plain DDS (ros2/): Cyclone DDS C API and idlc
  cyclonedds-dev cyclonedds-tools openssl
  libfastrtps-dev libfastcdr-dev fastddsgen  # the independent Fast DDS peer of the ROS 2 tests
  libsqlite3-dev liblz4-dev libzstd-dev lz4 zstd  # rosbag2 replay: .db3 and MCAP lz4/zstd chunks; CLIs for its tests
)
# Optional: Debian's PyTorch for the speed comparison script (scripts/compare-torch.py).
if [ "${ARTVS_WITH_TORCH:-0}" = "1" ]; then PACKAGES+=(python3-torch python3-numpy); fi
# Optional: the photographs of the unseen-scene rows (results/unseen/*-images.txt): opencv-doc's sample images to
# develop on, python3-skimage's to report on.
if [ "${ARTVS_WITH_SCENE_IMAGES:-0}" = "1" ]; then PACKAGES+=(opencv-doc python3-skimage); fi
# Node.js for the ROS 2 CDR reference codec (tests/ros2/cdr_reference), from Debian only where none is on PATH:
# a machine's own Node.js (e.g. a nodesource "nodejs" with its bundled npm) must not be replaced by Debian's 18.
command -v node >/dev/null || PACKAGES+=(nodejs)
command -v npm >/dev/null || PACKAGES+=(npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The CDR reference codec's npm packages, exactly as locked; again only when missing or stale.
CDR_REF="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tests/ros2/cdr_reference"
if [ ! -d "$CDR_REF/node_modules" ] || [ "$CDR_REF/package-lock.json" -nt "$CDR_REF/node_modules" ]; then
  echo "install-deps: npm ci in tests/ros2/cdr_reference"
  (cd "$CDR_REF" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  touch "$CDR_REF/node_modules"  # npm ci may keep the folder's old mtime; mark it fresh for the test above
fi
