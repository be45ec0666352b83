#!/usr/bin/env bash
# Isosurface benchmark: the nuclei channel (1) of the 512×512×160×3 sample
# at one threshold, fluxel's marching cubes (`fluxel bench surface`, the
# file read once and not timed) beside VTK 9.1's vtkFlyingEdges3D on the
# same channel, threshold and threads, both with gradient normals. Reports
# the times, triangle counts, areas and whether each surface is closed
# (`fluxel info`: every edge shared by two triangles, once each way).
# Target: fluxel at least as fast as VTK, and watertight.
set -euo pipefail
FLUXEL=${FLUXEL:?}
SAMPLE=${1:?sample tif}
OUT=$(dirname "$SAMPLE")
RUNS=${RUNS:-7}
CHANNEL=${SURFACE_CHANNEL:-1}
THRESHOLD=${SURFACE_THRESHOLD:-60}
HERE=$(dirname "$0")

echo "== surface: channel $CHANNEL (nuclei) of $SAMPLE at $THRESHOLD, median of $RUNS runs, loading not timed"
read -r f_ms f_min f_threads f_tri f_area f_closed < <("$FLUXEL" bench surface "$SAMPLE" \
  --channel "$CHANNEL" --threshold "$THRESHOLD" --runs "$RUNS" | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
print("%.1f %.1f %d %d %.1f %s" % (j["median_ms"], j["min_ms"], j["threads"], j["triangles"],
      j["area"], "yes" if j["closed"] else "no"))')
VTK_MESH=$OUT/surface-vtk.ply
read -r v_ms v_min v_threads v_backend v_tri v_area < <(/usr/bin/python3 \
  "$HERE/vtk_surface.py" "$SAMPLE" "$CHANNEL" "$THRESHOLD" "$RUNS" "$VTK_MESH" | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
print("%.1f %.1f %d %s %d %.1f" % (j["median_ms"], j["min_ms"], j["threads"], j["backend"],
      j["triangles"], j["area"]))')
v_closed=$("$FLUXEL" info --json "$VTK_MESH" | /usr/bin/python3 -c '
import json, sys
print("yes" if all(p["closed"] for p in json.load(sys.stdin)["parts"]) else "no")')
printf "  %-36s %9.1f ms  (min %.1f; %d threads)  %9d triangles  area %.4g µm²  closed: %s\n" \
  "fluxel bench surface" "$f_ms" "$f_min" "$f_threads" "$f_tri" "$f_area" "$f_closed"
printf "  %-36s %9.1f ms  (min %.1f; %d threads, %s)  %9d triangles  area %.4g µm²  closed: %s\n" \
  "VTK vtkFlyingEdges3D" "$v_ms" "$v_min" "$v_threads" "$v_backend" "$v_tri" "$v_area" "$v_closed"
awk -v f="$f_ms" -v v="$v_ms" -v c="$f_closed" 'BEGIN {
  printf "  VTK / fluxel = %.2f  (target >= 1: %s; fluxel watertight: %s)\n", v / f, (v >= f ? "met" : "not met"), c
}'
