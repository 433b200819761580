#!/usr/bin/env bash
# Sets up (see setup.sh), builds with warnings as errors, checks the formatting and runs the
# whole test suite. This is what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --werror "$@"
# Formatting is part of "warnings as errors": every tracked C++ file as .clang-format says.
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  git ls-files -z '*.cpp' '*.hpp' | xargs -0 clang-format --dry-run --Werror
fi
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 900
