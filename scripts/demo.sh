#!/usr/bin/env bash
# The main job on a fresh machine: builds lucent, shows the OpenCL devices and measures the
# selected device's peak. (Grows into the full acquire -> fit -> eval -> render demo.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
build=${LUCENT_BUILD_DIR:-build}
"$build"/lucent devices
"$build"/lucent bench peak
