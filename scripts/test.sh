#!/usr/bin/env bash
# Builds lucent and runs the whole test suite (unit, kernel-vs-reference, physics, CLI) on the
# OpenCL device LUCENT_DEVICE selects. No OpenCL device = failing tests, never skipped ones.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
build=${LUCENT_BUILD_DIR:-build}
export POCL_MAX_PTHREAD_COUNT=${POCL_MAX_PTHREAD_COUNT:-$(nproc)}
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 900 "$@"
