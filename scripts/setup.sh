#!/usr/bin/env bash
# Installs the Debian bookworm packages clearbag builds and runs with. Idempotent: packages already
# installed are skipped, and apt-get runs only when something is missing. Says what it installs.
#   scripts/setup.sh          the build, tests, learn (LibTorch), sim (MuJoCo) and ros (ROS 1) modules
# The ROS 1 packages are installed in a second, optional step: when they cannot be installed
# (no network, not bookworm) setup says so and carries on; the build then skips the ros module.
#   CLEARBAG_WITH_ROS=0 scripts/setup.sh   leaves the ROS 1 packages out
#   CLEARBAG_WITH_FUZZ=1 scripts/setup.sh  also clang-15 and libFuzzer, for the sanitizer build and
#                                          the fuzz targets (scripts/sanitize.sh, scripts/fuzz.sh)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev                       # control: kinematics and linear algebra
  libopencv-dev                       # vision and io: images, contours
  libopencv-contrib-dev               # calib: the ChArUco board (OpenCV aruco)
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev  # cli, config, logs
  xtensor-dev                         # npy reference reader (tests compare against it)
  jq                                  # scripts/vision_real_summary.sh (JSON lines of clearbag detect)
  clang-format                        # scripts/format_check.sh
  libgtest-dev libgmock-dev libbenchmark-dev  # tests and benchmarks
  libtorch-dev libopenblas0-pthread   # learn: LibTorch on an optimised BLAS
  libmujoco-dev                       # sim: MuJoCo 2.2.2
  libegl-dev libgl-dev libosmesa6-dev libegl1-mesa libgl1-mesa-dri  # headless rendering
  slurm-wlm munge                     # cluster: the single-node Slurm of ctest -L slurm (docs/cluster.md)
)
# ros: ROS 1 (Debian's Noetic-era packages), message generation and the command-line tools
# (roscore, rostopic, rosbag) that the ros module's tests and docs use.
ros_packages=(
  libroscpp-dev libstd-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev libcv-bridge-dev
  libimage-transport-dev libmessage-filters-dev librosbag-dev python3-gencpp python3-genmsg
  ros-std-msgs ros-geometry-msgs ros-sensor-msgs python3-rosmaster python3-roslaunch rosout
  python3-rostopic python3-rosnode python3-rosbag python3-sensor-msgs python3-geometry-msgs
  libtf2-ros-dev                      # the camera pose from TF (camera_model/pose_source: tf)
  python3-genpy libvisualization-msgs-dev ros-visualization-msgs python3-visualization-msgs
)
# fuzz: clang-15 with its sanitizer runtimes and libFuzzer (only scripts/sanitize.sh and
# scripts/fuzz.sh need them).
fuzz_packages=(clang-15 libclang-common-15-dev libfuzzer-15-dev)

SUDO=""
[[ $(id -u) -ne 0 ]] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
updated=0

# install_missing LABEL PACKAGE...: installs those not yet installed; returns apt-get's status.
install_missing() {
  local label=$1
  shift
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [[ ${#missing[@]} -eq 0 ]]; then
    echo "setup: all $# $label packages already installed"
    return 0
  fi
  echo "setup: installing ${#missing[@]} $label Debian packages: ${missing[*]}"
  if [[ $updated -eq 0 ]]; then
    $SUDO apt-get update -qq || return 1
    updated=1
  fi
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
}

install_missing base "${packages[@]}"
if [[ "${CLEARBAG_WITH_ROS:-1}" != "0" ]]; then
  if ! install_missing ROS "${ros_packages[@]}"; then
    echo "setup: WARNING: the ROS 1 packages could not be installed; the ros module will be skipped"
  fi
fi
if [[ "${CLEARBAG_WITH_FUZZ:-0}" == "1" ]]; then
  install_missing fuzz "${fuzz_packages[@]}"
fi
echo "setup: done"
