#!/usr/bin/env bash
# Reproduces docs/results.md: Table-I analogs at the paper's sample sizes (chessboard 222x222
# T=10, artificial stone 108x108 T=16, jade 260x260 T=20), each acquired twice (seeds 1 and 2)
# for the noise floor. Takes about an hour on 2 CPU cores; writes into ${1:-build/paper}.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
lucent="$PWD/${LUCENT_BUILD_DIR:-build}/lucent"
out=${1:-build/paper}
mkdir -p "$out" && cd "$out"

run() {  # material size photons terms iterations
  local m=$1 n=$2 p=$3 t=$4 it=$5
  for seed in 1 2; do
    [ -f "$m-s$seed.exr" ] || "$lucent" acquire --material "$m" --size "$n" --radius 17 --photons "$p" \
      --seed "$seed" --quiet --json -o "$m-s$seed.exr" > "$m-s$seed.json"
  done
  "$lucent" bench nmf --sample "$m-s1.exr" --noise-sample "$m-s2.exr" --terms "$t" --iterations "$it" \
    --json -q > "$m-nmf.json"
}
run stone 108 4096 16 150
run chessboard 222 1024 10 150
run jade 260 1024 20 100

# Our model (default G-weighted KL and the paper's residual rule) and SubEdit on stone, judged
# against the independent acquisition as well.
"$lucent" fit stone-s1.exr --terms 16 -o stone-model.exr --subedit stone-sub.exr -q
"$lucent" fit stone-s1.exr --terms 16 --loss residual -o stone-model-residual.exr -q
"$lucent" eval stone-s1.exr stone-model.exr stone-sub.exr stone-model-residual.exr --independent stone-s2.exr

# Term counts at equal storage on smaller samples (anisotropic and homogeneous).
for m in marble chessboard homogeneous; do
  for seed in 1 2; do
    [ -f "${m}64-s$seed.exr" ] || "$lucent" acquire --material "$m" --size 64 --radius 17 --photons 4096 \
      --seed "$seed" --quiet --json -o "${m}64-s$seed.exr" > "${m}64-s$seed.json"
  done
  "$lucent" bench nmf --sample "${m}64-s1.exr" --noise-sample "${m}64-s2.exr" --terms 10,16,20 \
    --iterations 150 --json -q > "${m}64-nmf.json"
done
