#!/usr/bin/env bash
# Installs every Debian package GeoMatch Studio needs to build, test and run.
# Idempotent: packages already present are left alone; safe to run many times.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake pkg-config git
  # core
  libeigen3-dev libassimp-dev liburdfdom-dev libode-dev libceres-dev libtorch-dev
  nlohmann-json3-dev libcli11-dev libnanoflann-dev libstb-dev zlib1g-dev libqhull-dev
  # SRDF collision overrides (urdfdom needs it too)
  libtinyxml-dev
  # the second physics engine, and the convex pieces its collisions need (HACD after
  # meshoptimizer's simplification)
  libmujoco-dev libbullet-extras-dev libmeshoptimizer-dev
  # BLAS: the pthread OpenBLAS is much faster than the reference BLAS other packages pull in
  libopenblas0-pthread
  # render + GUI
  libglfw3-dev libosmesa6-dev libgl-dev libimgui-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev xvfb xauth
  # the inspector's scripted GUI test: keys and clicks under Xvfb
  xdotool
  # the Python module and its tests
  pybind11-dev python3-dev python3-pytest python3-numpy
  # the size check of the style guide (scripts/check_size.sh)
  universal-ctags
  # the cluster scripts' test on a real one-node Slurm (tests/slurm)
  slurm-wlm munge
  # the loaders' fuzzers (scripts/fuzz.sh)
  clang-16 libfuzzer-16-dev libclang-rt-16-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"

# Prefer the pthread OpenBLAS for libblas/liblapack where alternatives exist.
for lib in libblas.so.3 liblapack.so.3; do
  arch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)
  cand="/usr/lib/$arch/openblas-pthread/$lib"
  if [ -e "$cand" ]; then
    $SUDO update-alternatives --set "$lib-$arch" "$cand" >/dev/null 2>&1 || true
  fi
done
echo "setup: done"
