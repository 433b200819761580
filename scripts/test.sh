#!/usr/bin/env bash
# Sets up (see setup.sh), builds with warnings as errors and runs the whole test suite.
# This is what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --werror "$@"
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 900
