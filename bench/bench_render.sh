# Sourced by the benchmarks: bench RENDERER [options...] prints the median ms
# per frame of `fluxel bench render` on $SAMPLE at $SIZE² over $FRAMES
# orbiting frames with the options of the array MATCHED, then the
# renderer's name.
bench() {
  local renderer=$1
  shift
  env -u DISPLAY "$FLUXEL" bench render "$SAMPLE" --renderer "$renderer" --width "$SIZE" \
    --height "$SIZE" --frames "$FRAMES" "${MATCHED[@]}" "$@" |
    /usr/bin/python3 -c 'import json,sys; j=json.load(sys.stdin); print("%.1f %s" % (j["median_ms"], j["renderer"]))'
}
