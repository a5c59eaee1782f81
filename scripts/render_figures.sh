#!/usr/bin/env bash
# Makes the rendering figures of docs/rendering.md (the paper's Fig. 1, 6, 7, 8 analogs and the
# benchmark curve) on the shared bunny and dragon (../shared/assets): acquires and fits the
# chessboard, jade and stone samples, edits them (range, transfer, filter) and renders.
# About 30 minutes on 2 cores. Usage: bash scripts/render_figures.sh [work folder]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${LUCENT_BUILD_DIR:-build}
lucent="$build/lucent"
assets=${LUCENT_ASSETS:-../shared/assets}
work=${1:-$build/figures}
img=docs/images/rendering
mkdir -p "$work" "$img"
[ -x "$lucent" ] || bash scripts/build.sh

# Samples: 64 x 64 points at 0.25 mm (a 16 mm tile), window radius 10, and their fits.
for m in chessboard jade stone; do
  if [ ! -f "$work/$m-ours.exr" ]; then
    "$lucent" acquire --material $m --size 64 --radius 10 --photons 4096 --seed 1 --quiet -o "$work/$m.exr"
    "$lucent" fit "$work/$m.exr" --terms 12 -o "$work/$m-ours.exr" --subedit "$work/$m-sub.exr" -q
  fi
done
# Edits (docs/editing.md): Fig. 6b range x 1.5 and jade's F, H; Fig. 7c sharpened F, H.
"$lucent" edit "$work/chessboard-ours.exr" range:factor=1.5 transfer:donor="$work/jade-ours.exr" -q \
  -o "$work/chess-jade.exr"
"$lucent" edit "$work/jade-ours.exr" filter:kind=unsharp:sigma=2:amount=1.5 -q -o "$work/jade-sharp.exr"

r() { "$lucent" render "$@" -q --width 640 --height 480 > /dev/null; }
bunny="$assets/bunny.glb" dragon="$assets/dragon.glb"
# Fig. 1: jade on the bunny, measured / SubEdit / ours, then under a stripe projector.
j=(--sample "$work/jade.exr" --subedit "$work/jade-sub.exr" --model "$work/jade-ours.exr")
r "$bunny" "${j[@]}" -o "$img/fig1-bunny-jade.png"
r "$bunny" "${j[@]}" --lighting stripe -o "$img/fig1-bunny-jade-stripes.png"
# Fig. 6: chessboard on the dragon: original, range x 1.5 + jade's F and H, back light.
r "$dragon" --model "$work/chessboard-ours.exr" -o "$img/fig6a-dragon-chess.png"
r "$dragon" --model "$work/chess-jade.exr" -o "$img/fig6b-dragon-chess-jade.png"
r "$dragon" --model "$work/chessboard-ours.exr" --lighting back -o "$img/fig6c-dragon-chess-back.png"
# Fig. 7: jade on the bunny: original, back light, sharpened anisotropy.
r "$bunny" --model "$work/jade-ours.exr" -o "$img/fig7a-bunny-jade.png"
r "$bunny" --model "$work/jade-ours.exr" --lighting back -o "$img/fig7b-bunny-jade-back.png"
r "$bunny" --model "$work/jade-sharp.exr" -o "$img/fig7c-bunny-jade-sharp.png"
# Fig. 8: stone on the dragon from three sides, with the lit mesh as glTF.
for az in 30 150 270; do
  r "$dragon" --model "$work/stone-ours.exr" --azimuth $az -o "$img/fig8-dragon-stone-$az.png"
done
"$lucent" render "$dragon" --model "$work/stone-ours.exr" -q -o "$work/stone.png" --gltf "$work/dragon-stone.glb" \
  > /dev/null
# Benchmark: the dragon, the fitted chessboard, the error-vs-time curve.
"$lucent" bench render --mesh "$dragon" --model "$work/chessboard-ours.exr" --plot "$img/bench-epsilon.png" \
  --epsilons 0.01,0.02,0.05,0.1,0.2 --sweep 1,0.6,0.4 --brute-stride 16 --frames 10 --json > "$work/bench-render.json"
echo "figures in $img, data in $work" >&2
