#!/usr/bin/env bash
# Makes every picture and figure of docs/editing.md from samples the project acquires itself:
# a chessboard and a jade slab (Monte Carlo, lucent acquire), fitted, then the paper's Fig. 5
# operations (albedo, range, jade -> chessboard transfer), Fig. 7 (filtering) and a blocking
# stroke with its measured criterion. About 4 minutes on 2 cores. Usage:
#   bash scripts/editing_figures.sh [out_dir]        (default build/editing)
# then copy out_dir/*.png to docs/images/editing/ to update the docs.
set -euo pipefail
cd "$(dirname "$0")/.."
L=$(realpath "${LUCENT:-build/lucent}")
out=${1:-build/editing}
mkdir -p "$out"
cd "$out"

# Samples: the chessboard at 0.25 mm, the jade donor at another size and pitch (0.3 mm).
[ -f chess.exr ] || "$L" acquire --material chessboard --size 64 --radius 17 --photons 4096 --quiet -o chess.exr
[ -f jade.exr ] || "$L" acquire --material jade --size 48 --pitch 0.3 --radius 17 --photons 4096 --quiet -o jade.exr
[ -f chess-m.exr ] || "$L" fit chess.exr --terms 10 -q -o chess-m.exr --subedit chess-sub.exr
[ -f jade-m.exr ] || "$L" fit jade.exr --terms 16 -q -o jade-m.exr

# What the model is: F/H images (Fig. 4), albedo and range maps (eq. 4), profiles (Fig. 3).
"$L" view jade-m.exr --sheet --terms 8 -o jade-sheet.png
"$L" view chess-m.exr --maps -o chess-maps.png
"$L" view chess-m.exr --profiles 20,20/31,31/8,40 --sample chess.exr --compare chess-sub.exr -o chess-profiles.png

# Fig. 5b: albedo of the squares that look like the seed (soft selection, eq. 5).
"$L" edit chess-m.exr -o chess-albedo.exr "albedo:scale=1.5,1,0.6:seeds=20,20:falloff=0.5" \
  --selection-out chess-albedo-selection.png --json -q > chess-albedo.json
"$L" view chess-albedo.exr --before chess-m.exr -o chess-albedo.png
# Fig. 5c: twice the scattering range.
"$L" edit chess-m.exr -o chess-range.exr range:factor=2 --json -q > chess-range.json
"$L" view chess-range.exr --before chess-m.exr -o chess-range.png
# Fig. 5d: jade's F and H onto the chessboard (resampled from 0.3 to 0.25 mm, mirrored tiling).
"$L" edit chess-m.exr -o chess-jade.exr transfer:donor=jade-m.exr --json -q > chess-jade.json
"$L" view chess-jade.exr --before chess-m.exr -o chess-jade.png
"$L" view chess-jade.exr --sheet --terms 8 -o chess-jade-sheet.png
# Fig. 6b: range increased, then jade's features.
"$L" edit chess-m.exr -o chess-range-jade.exr range:factor=1.5 transfer:donor=jade-m.exr -q
"$L" view chess-range-jade.exr --before chess-m.exr -o chess-range-jade.png
# Fig. 7: softened and enhanced anisotropy by filtering F and H.
"$L" edit jade-m.exr -o jade-blur.exr filter:sigma=2 --json -q > jade-blur.json
"$L" edit jade-m.exr -o jade-sharp.exr filter:kind=unsharp:sigma=2:amount=1.5 --json -q > jade-sharp.json
"$L" view jade-blur.exr --before jade-m.exr -o jade-blur.png
"$L" view jade-sharp.exr --before jade-m.exr -o jade-sharp.png
"$L" view jade-sharp.exr --profiles 24,24/30,42 --compare jade-m.exr jade-blur.exr -o jade-filter-profiles.png
# A light-blocking stroke across the chessboard, measured (exact and refit methods).
"$L" edit chess-m.exr -o chess-block.exr block:points=4,24.5/60,38.5 --measure-block --json -q > chess-block.json
"$L" edit chess-m.exr -o chess-block-refit.exr block:points=4,24.5/60,38.5:method=refit --measure-block --json -q \
  > chess-block-refit.json
"$L" edit jade-m.exr -o jade-block.exr block:points=5,23.5/43,23.5 --measure-block --json -q > jade-block.json
"$L" edit jade-m.exr -o jade-block-refit.exr block:points=5,23.5/43,23.5:method=refit --measure-block --json -q \
  > jade-block-refit.json
"$L" view chess-block.exr --before chess-m.exr -o chess-block.png
"$L" view chess-block.exr --profiles 30,28/30,36/12,30 --compare chess-block-refit.exr chess-m.exr -o chess-block-profiles.png
echo "wrote $(ls *.png | wc -l) pictures to $out"
