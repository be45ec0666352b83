#!/usr/bin/env bash
# A movie of the sample: a 180-frame 1024² orbit (6 s at 30 fps) at
# fluxel's defaults, its frames drawn alone and then drawn and encoded to
# H.264 side by side, in one run (`fluxel bench movie`). Target: the movie
# takes at most 10 % longer than its frames alone.
# Usage: FLUXEL=… bench/movie.sh SAMPLE [extra movie options…]
set -euo pipefail
FLUXEL=${FLUXEL:?set FLUXEL to the fluxel binary}
SAMPLE=${1:?the sample}
shift
FRAMES=${MOVIE_FRAMES:-180}
SIZE=${MOVIE_SIZE:-1024}
echo "== movie: $SAMPLE, $FRAMES-frame ${SIZE}² orbit, frames alone vs drawn and encoded"
env -u DISPLAY "$FLUXEL" bench movie "$SAMPLE" --orbit y:360 --fps 30 \
  --seconds "$(/usr/bin/python3 -c "print($FRAMES / 30)")" --width "$SIZE" --height "$SIZE" "$@" |
  /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
print("  %-34s %9.3f s a frame (%d frames, %s)" % ("frames alone", j["s_per_frame_render_alone"],
      j["frames"], j["renderer"]))
print("  %-34s %9.3f s a frame (encoding %.3f s a frame beside it; %.1f MB)" % (
      "drawn and encoded", j["s_per_frame_movie"], j["encode_s_per_frame"], j["mp4_bytes"] / 1e6))
r = j["movie_over_render"]
print("  movie / frames alone: %.3f; target <= 1.10: %s" % (r, "met" if r <= 1.10 else "not met"))'
