#!/usr/bin/env bash
# Installs the Debian bookworm packages clearbag builds and runs with. Idempotent: packages already
# installed are skipped, and apt-get runs only when something is missing. Says what it installs.
#   scripts/setup.sh          the build, tests, learn (LibTorch) and sim (MuJoCo) modules
#   CLEARBAG_WITH_ROS=1 scripts/setup.sh   also the ROS 1 packages of the ros module
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev                       # control: kinematics and linear algebra
  libopencv-dev                       # vision and io: images, contours
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev  # cli, config, logs
  xtensor-dev                         # npy reference reader (tests compare against it)
  libgtest-dev libgmock-dev libbenchmark-dev  # tests and benchmarks
  libtorch-dev libopenblas0-pthread   # learn: LibTorch on an optimised BLAS
  libmujoco-dev                       # sim: MuJoCo 2.2.2
  libegl-dev libgl-dev libosmesa6-dev libegl1-mesa libgl1-mesa-dri  # headless rendering
)
if [[ "${CLEARBAG_WITH_ROS:-0}" == "1" ]]; then
  packages+=(
    libroscpp-dev libstd-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev libcv-bridge-dev
    libimage-transport-dev libmessage-filters-dev librosbag-dev python3-gencpp python3-genmsg
    ros-std-msgs ros-geometry-msgs ros-sensor-msgs python3-rosmaster python3-roslaunch rosout
    python3-rostopic python3-rosnode python3-rosbag python3-sensor-msgs python3-geometry-msgs
  )
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
SUDO=""
[[ $(id -u) -ne 0 ]] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup: done"
