#!/usr/bin/env bash
# Every fuzz target for a bounded time from its seed corpus (CI: `fuzz/run.sh 20`).
# Usage: fuzz/run.sh [SECONDS_PER_TARGET] [TARGET...]
# New inputs go to a scratch corpus, so a run never changes the seeds in the repository;
# a crash stops the run (non-zero exit) and leaves its input in fuzz/artifacts/<target>/.
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-20}
shift || true
# No sanitizer: every crate here forbids unsafe code, so ASan would only slow the search;
# debug assertions on, so integer and fixed-point overflow panics instead of wrapping.
flags=(--sanitizer none --debug-assertions)
cargo +nightly fuzz build "${flags[@]}"
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  mapfile -t targets < <(cargo +nightly fuzz list)
fi
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for t in "${targets[@]}"; do
  mkdir -p "$scratch/$t"
  echo "+ fuzz $t for ${secs}s"
  log="$scratch/$t.log"
  if ! cargo +nightly fuzz run "${flags[@]}" "$t" "$scratch/$t" "corpus/$t" -- \
    -max_total_time="$secs" -print_final_stats=1 >"$log" 2>&1; then
    # The panic and libFuzzer's summary, not the failing input's multi-kilobyte dump.
    sed -n '/Output of `std::fmt::Debug`/q;p' "$log" | grep -vE '^ +(at |[0-9]+: )' |
      tail -n 30 | cut -c1-300
    echo "fuzz target $t failed: its input is in fuzz/artifacts/$t/" >&2
    exit 1
  fi
  grep -E '^(Done [0-9]+ runs|stat::number_of_executed_units|stat::peak_rss_mb)' "$log" || true
done
