#!/usr/bin/env bash
# Every fuzz target for a bounded time from its seed corpus (CI: `fuzz/run.sh 20`).
# Usage: fuzz/run.sh [--build-only] [SECONDS_PER_TARGET] [TARGET...]
#   --build-only          build the instrumented targets and stop (CI builds them while
#                         other steps run, then runs them)
#   FUZZ_JOBS=N (env)     run N targets at once (default 1; libFuzzer is one process each)
#   FUZZ_SEED=S (env)     libFuzzer's random seed (default 1, printed): the same seed, binary
#                         and corpus explore the same inputs in the same order, so a CI run
#                         does not land or fail by luck; pass another to explore elsewhere
# New inputs go to a scratch corpus, so a run never changes the seeds in the repository;
# a crash stops the run (non-zero exit) and leaves its input in fuzz/artifacts/<target>/.
set -euo pipefail
cd "$(dirname "$0")"
build_only=0
if [ "${1:-}" = --build-only ]; then
  build_only=1
  shift
fi
secs=${1:-20}
shift || true
case "$secs" in
  '' | *[!0-9]*) echo "fuzz/run.sh: seconds per target must be a whole number, not '$secs'" >&2; exit 2 ;;
esac
jobs=${FUZZ_JOBS:-1}
seed=${FUZZ_SEED:-1}
case "$seed" in
  '' | *[!0-9]*) echo "fuzz/run.sh: FUZZ_SEED must be a whole number, not '$seed'" >&2; exit 2 ;;
esac
case "$jobs" in
  '' | *[!0-9]* | 0) echo "fuzz/run.sh: FUZZ_JOBS must be a positive whole number, not '$jobs'" >&2; exit 2 ;;
esac
# No sanitizer: every crate here forbids unsafe code, so ASan would only slow the search;
# debug assertions on, so integer and fixed-point overflow panics instead of wrapping.
flags=(--sanitizer none --debug-assertions)
cargo +nightly fuzz build "${flags[@]}"
[ "$build_only" = 1 ] && exit 0
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  # Not a process substitution: a failing `fuzz list` must fail the run, not fuzz nothing.
  list=$(cargo +nightly fuzz list)
  mapfile -t targets <<<"$list"
fi
if [ ${#targets[@]} -eq 0 ] || [ -z "${targets[0]}" ]; then
  echo "fuzz/run.sh: no fuzz target to run" >&2
  exit 1
fi
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

# One target: its libFuzzer log in the scratch folder, its summary (or its crash) printed
# in one piece when it ends, so targets run side by side do not interleave their lines.
fuzz_one() {
  local t=$1 log="$scratch/$1.log" report="$scratch/$1.report"
  mkdir -p "$scratch/$t"
  # New inputs go to the scratch corpus (the first); the seeds and the inputs that once
  # broke a reader (regressions/, replayed first by every run) are only read.
  local corpora=("$scratch/$t" "corpus/$t")
  [ -d "regressions/$t" ] && corpora+=("regressions/$t")
  if ! cargo +nightly fuzz run "${flags[@]}" "$t" "${corpora[@]}" -- \
    -max_total_time="$secs" -seed="$seed" -print_final_stats=1 >"$log" 2>&1; then
    {
      echo "+ fuzz $t for ${secs}s, seed $seed: FAILED"
      # The panic and libFuzzer's summary, not the failing input's multi-kilobyte dump.
      sed -n '/Output of `std::fmt::Debug`/q;p' "$log" | grep -vE '^ +(at |[0-9]+: )' |
        tail -n 30 | cut -c1-300 || true
      echo "fuzz target $t failed: its input is in fuzz/artifacts/$t/"
    } >"$report"
    cat "$report" >&2
    return 1
  fi
  {
    echo "+ fuzz $t for ${secs}s, seed $seed: ok"
    grep -E '^(Done [0-9]+ runs|stat::number_of_executed_units|stat::new_units_added|stat::peak_rss_mb)' "$log" || true
  } >"$report"
  cat "$report"
}

failed=0
running=0
for t in "${targets[@]}"; do
  fuzz_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || failed=1
    running=$((running - 1))
  fi
done
while [ "$running" -gt 0 ]; do
  wait -n || failed=1
  running=$((running - 1))
done
exit "$failed"
