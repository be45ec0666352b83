#!/usr/bin/env bash
# One fuzz target for FUZZ_SECONDS seconds (./dev fuzz), or for FUZZ_RUNS
# inputs from a fixed random seed, so that a run repeats: new inputs go to
# FUZZ_ROOT/corpus/TARGET (kept between runs; with FUZZ_FRESH=1 a corpus of
# this run only), failing ones to FUZZ_ROOT/findings/TARGET, the log to
# FUZZ_ROOT/logs/TARGET.log. The seeds and the regression files
# (tests/fixtures/fuzz/TARGET) start the corpus.
set -uo pipefail
name=$1
root=$FUZZ_ROOT
here=$(cd "$(dirname "$0")" && pwd)
corpus=$root/corpus/$name
if [ "${FUZZ_FRESH:-0}" = 1 ]; then
  corpus=$root/fresh-corpus/$name
  rm -rf "$corpus"
fi
# Findings are this run's (a fixed one goes to tests/fixtures/fuzz/TARGET).
rm -rf "$root/findings/$name"
mkdir -p "$corpus" "$root/findings/$name" "$root/logs" "$root/scratch"
inputs=("$corpus" "$root/seeds/$name")
limits=(-max_total_time="$FUZZ_SECONDS")
[ -n "${FUZZ_RUNS:-}" ] && limits+=(-runs="$FUZZ_RUNS" -seed=1)
[ -d "$here/../fixtures/fuzz/$name" ] && inputs+=("$here/../fixtures/fuzz/$name")
# The keywords of the format (the JSON files share one, as do NRRD's two).
case "$name" in
  project | movie | preset | defaults) words=json ;;
  nhdr) words=nrrd ;;
  *) words=$name ;;
esac
dict=()
[ -f "$here/dict/$words.dict" ] && dict=(-dict="$here/dict/$words.dict")
export FLUXEL_FUZZ_SCRATCH=$root/scratch
# Fast allocation stacks (full ones cut the executions per second tenfold):
# they end in the libraries built without frame pointers, which is where
# the suppressions match.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$here/lsan.supp
"$root/../tests/fuzz/fuzz_$name" "${limits[@]}" -rss_limit_mb=2048 \
  -malloc_limit_mb=1024 -timeout=30 -print_final_stats=1 \
  -artifact_prefix="$root/findings/$name/" "${dict[@]}" "${inputs[@]}" >"$root/logs/$name.log" 2>&1
echo "fuzz: $name finished (exit $?)" >&2
