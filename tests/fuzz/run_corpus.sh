#!/usr/bin/env bash
# Runs a fuzz target once over every input in the given folders (the seeds,
# the regression files), as ctest does: a failure of any input fails it.
set -euo pipefail
target=$1
shift
files=()
for dir in "$@"; do
  [ -d "$dir" ] || continue
  while IFS= read -r -d '' f; do files+=("$f"); done < <(find "$dir" -type f -print0 | sort -z)
done
if [ ${#files[@]} -eq 0 ]; then
  echo "run_corpus: no inputs in $*" >&2
  exit 1
fi
mkdir -p "${FLUXEL_FUZZ_SCRATCH:-/tmp}"
# Full allocation stacks (through libraries built without frame pointers),
# so that the leak suppressions can match them.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:fast_unwind_on_malloc=0
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=suppressions=$(cd "$(dirname "$0")" && pwd)/lsan.supp
# Given files, libFuzzer runs each once and stops.
exec "$target" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=60 "${files[@]}"
