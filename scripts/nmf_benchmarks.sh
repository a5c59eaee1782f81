#!/usr/bin/env bash
# Issue-10 measurements in one run on one machine (docs/fitting.md, docs/results.md): peak and
# roofline of the NMF iteration, today's fit vs a previous build's (before/after), the NumPy
# peer, the kernel's loop-shape ceiling, SubEdit and eval on the jade analog. Usage:
#   bash scripts/nmf_benchmarks.sh OUT_DIR STONE108.exr JADE260.exr [BEFORE_LUCENT]
# BEFORE_LUCENT: a lucent binary built from the commit to compare with (separate build folder).
set -euo pipefail
out=$1 stone=$2 jade=$3 before=${4:-}
L=${LUCENT:-build/lucent}
mkdir -p "$out"
export POCL_MAX_PTHREAD_COUNT=${POCL_MAX_PTHREAD_COUNT:-$(nproc)}
uptime > "$out/load.txt"
"$L" bench peak --json > "$out/peak.json"
"$L" bench nmf --sample "$stone" --terms 1,2,4,8,16 --no-fit --json -q > "$out/bench_nmf.json"
# The loop shapes' own ceiling (AVX-512 cores only; built beside lucent when LUCENT_BUILD_BENCH).
ceiling="$(dirname "$L")/bench/nmf_loop_ceiling"
if [ -x "$ceiling" ] && grep -qw avx512f /proc/cpuinfo; then "$ceiling" --json > "$out/loop_ceiling.json"; fi
fit() {  # label binary args...
  local label=$1 bin=$2; shift 2
  /usr/bin/time -v "$bin" fit "$stone" --terms 16 -o "$out/$label.exr" --json -q "$@" > "$out/$label.json" 2> "$out/$label.time"
}
[ -n "$before" ] && fit before "$before"
fit after "$L" --trace
fit after-plain "$L" --trace --extrapolation 0 --refine 0
[ -n "$before" ] && fit before2 "$before"
python3 bench/nmf_peer.py --lucent "$L" --sample "$stone" --terms 16 > "$out/peer.txt"
/usr/bin/time -v "$L" fit "$jade" --terms 20 -o "$out/jade-ours.exr" --subedit "$out/jade-sub.exr" --json -q \
  > "$out/jade.json" 2> "$out/jade.time"
/usr/bin/time -v "$L" eval "$jade" "$out/jade-ours.exr" --json > "$out/jade-eval.json" 2> "$out/jade-eval.time"
uptime >> "$out/load.txt"
