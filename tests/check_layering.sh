#!/usr/bin/env bash
# Fails when a layer includes something from a layer above it, or when core
# includes a GUI, GL or file-format library.
set -u
src=$1
status=0
check() {  # folder, forbidden include regex, what it means
  local hits
  hits=$(grep -rnE "^\s*#\s*include\s*[<\"]($2)" "$src/$1" 2>/dev/null)
  if [ -n "$hits" ]; then
    echo "layering violation in $1 ($3):"
    echo "$hits"
    status=1
  fi
}
check core 'Q|GL/|GLES|EGL/|epoxy|tiff|teem/|pugixml|nlohmann|CLI/|io/|process/|render/|scene/|app/|cli/' \
  'core is plain C++ and glm'
check io 'Q|GL/|EGL/|process/|render/|scene/|app/|cli/' 'io sees only core'
check process 'Q|GL/|EGL/|tiff|teem/|io/|render/|scene/|app/|cli/' 'process sees only core'
check render 'Q|io/|scene/|app/|cli/' 'render sees core and process'
check app 'cli/' 'the viewer does not use the command line'
check scene 'Q|GL/|EGL/|epoxy|tiff|teem/|pugixml|app/|cli/' 'scene sees core, io, process and render'
[ $status -eq 0 ] && echo "layering ok"
exit $status
