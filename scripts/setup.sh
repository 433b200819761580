#!/usr/bin/env bash
# Installs the Debian packages longjump needs (only the missing ones), then configures and
# builds it in build/. Idempotent: a second run installs nothing and rebuilds incrementally.
# Warnings are errors by default (LONGJUMP_WERROR=ON); scripts/test.sh configures with the
# same options, so it reuses this build instead of compiling everything again.
#   scripts/setup.sh [--no-build] [--build-dir DIR] [--no-werror]
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  g++ cmake ninja-build pkg-config clang-format
  libsimbody-dev coinor-libipopt-dev libsundials-dev libeigen3-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev
  # An optimised BLAS/LAPACK for Ipopt's MUMPS (docs/pitfalls.md, "The BLAS"): Debian's
  # alternatives make it the libblas.so.3 every program loads. Serial: the solver's own threads
  # run the NLP evaluations.
  libopenblas0-serial
  python3-numpy python3-matplotlib
)
BUILD_DIR=build
DO_BUILD=1
WERROR=ON
while [[ $# -gt 0 ]]; do
  case "$1" in
    --no-build) DO_BUILD=0 ;;
    --build-dir) BUILD_DIR="$2"; shift ;;
    --werror) ;;  # the default now; accepted for old command lines
    --no-werror) WERROR=OFF ;;
    *) echo "setup.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
# Passed on every run (not left to the cache), so that an earlier --no-werror does not
# silently carry over into scripts/test.sh.
CMAKE_ARGS=(-DCMAKE_BUILD_TYPE=Release -DLONGJUMP_WERROR="$WERROR")

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi

if [[ $DO_BUILD -eq 1 ]]; then
  # Configuring again is cheap and applies the options to an existing build folder.
  if [[ -f "$BUILD_DIR/CMakeCache.txt" ]]; then
    cmake -S . -B "$BUILD_DIR" "${CMAKE_ARGS[@]}" > /dev/null
  else
    cmake -S . -B "$BUILD_DIR" -G Ninja "${CMAKE_ARGS[@]}"
  fi
  cmake --build "$BUILD_DIR" -j "$(nproc)"
fi
