#!/usr/bin/env bash
# Makes culling.png and regions.png (docs/regions.md) with the fluxel CLI
# from the generated sample: the story of the paper's Figs. 7 and 8.
# Usage: docs/images/regions-figures.sh [FLUXEL]  (needs ImageMagick's convert)
set -euo pipefail
F=${1:-build/src/cli/fluxel}
OUT=$(dirname "$0")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
S=$T/sample.tif  # 128 × 128 × 160 µm: fibres, nuclei, muscle
"$F" sample "$S" --size 256,256,80 --channels 3 >/dev/null
V=(--width 420 --height 420 --set camera.rotation=-20,25,0 --renderer cpu)
# Fig. 7: the data; a box over its front half; the haze culled inside it.
BOX=(--shape 'box size=70,70,80 centre=64,64,42')
"$F" render "$S" "${V[@]}" -o "$T/c1.png" >/dev/null
"$F" render "$S" "${V[@]}" "${BOX[@]}" --set mesh.0.opacity=0.35 --set mesh.0.color=1,0.85,0.3 \
  -o "$T/c2.png" >/dev/null
"$F" render "$S" "${V[@]}" "${BOX[@]}" --region mesh:0 --set mesh.0.visible=false \
  --set channel.1.cull=inside -o "$T/c3.png" >/dev/null
convert "$T/c1.png" "$T/c2.png" "$T/c3.png" -bordercolor white -border 4 +append "$OUT/culling.png"
# Fig. 8: one channel; two shapes; each region in its own colour, the rest dimmed.
N=(--set channel.0.visible=false --set channel.2.visible=false)
TWO=(--shape 'ellipsoid size=60,70,110 centre=40,64,80'
  --shape 'box size=44,100,130 centre=96,64,80 rotate=0,0,15')
"$F" render "$S" "${V[@]}" "${N[@]}" -o "$T/r1.png" >/dev/null
"$F" render "$S" "${V[@]}" "${N[@]}" "${TWO[@]}" --set mesh.opacity=0.4 \
  --set mesh.0.color=1,0.3,0.3 --set mesh.1.color=0.3,0.8,1 -o "$T/r2.png" >/dev/null
"$F" render "$S" "${V[@]}" "${N[@]}" "${TWO[@]}" --region mesh:0 --region mesh:1 \
  --set mesh.visible=false --set channel.1.luminance=0.5 \
  --set channel.1.region.0.color=1,0.25,0.2 --set channel.1.region.0.luminance=1.6 \
  --set channel.1.region.1.color=0.2,0.8,1 --set channel.1.region.1.luminance=1.6 \
  -o "$T/r3.png" >/dev/null
convert "$T/r1.png" "$T/r2.png" "$T/r3.png" -bordercolor white -border 4 +append "$OUT/regions.png"
