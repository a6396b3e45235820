#!/usr/bin/env bash
# Installs every build and test dependency of slipstep from Debian 12 packages.
# Idempotent: packages already present are skipped by apt-get; safe to run repeatedly.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev
  libboost-dev libboost-graph-dev libboost-math-dev
  # OMPL's CMake config needs these three, which libompl-dev does not pull in.
  libboost-filesystem-dev libboost-serialization-dev libboost-system-dev
  libompl-dev
  libcgal-dev libgmp-dev libmpfr-dev
  nlohmann-json3-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libcli11-dev
  libnlopt-dev libnlopt-cxx-dev
  # Grey height images for elevation maps (io/heightmap_json.cpp).
  libpng-dev
  # MuJoCo 2.2.2, the independent plant (mujoco/); its CMake config names /usr/include/libqhull_r,
  # which only libqhull-dev provides (a Debian packaging gap: the library does not pull it in).
  libmujoco-dev libqhull-dev
  # The service's libFuzzer target (scripts/fuzz.sh) is built with clang.
  clang-14 libclang-rt-14-dev
  # The Python package (python/): pybind11 for Debian's python3, numpy, pytest; matplotlib for
  # its examples (examples/python/, run by the tests); Dask distributed for its campaigns.
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-distributed python3-dask
  # The browser viewer's test (tests/app/view/): Debian's Chromium, driven headless through
  # chromedriver by Selenium.
  chromium chromium-driver python3-selenium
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
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
