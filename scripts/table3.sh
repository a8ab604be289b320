#!/usr/bin/env bash
# Reproduces the paper's Table 3 on a plant preset: experiments 1-3, one row per
# experiment, channel and seed, from the summary.csv each run writes.
#   scripts/table3.sh morse-like "1 2 3" [extra tuner-host flags...]
# Works wherever cargo puts its builds (CARGO_TARGET_DIR, a config file): it asks cargo.
# The table is printed only once every run has succeeded, never half of it; the runs'
# warning/note lines (stderr) are shown only when a run fails: run one by hand to see them.
set -euo pipefail
cd "$(dirname "$0")/.."
plant=${1:-morse-like}
seeds=${2:-"1 2 3"}
shift $(( $# < 2 ? $# : 2 ))
target=$(cargo metadata --format-version 1 --no-deps |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
cargo build --release -q -p tuner-host
tuner="$target/release/tuner-host"
[ -x "$tuner" ] || { echo "table3.sh: no tuner-host at $tuner after the build" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
rows=""
for exp in 1 2 3; do
  for seed in $seeds; do
    "$tuner" --experiment "$exp" --plant "$plant" --seed "$seed" \
      --out "$out/$exp-$seed" --quiet "$@" 2>"$out/stderr" ||
      { cat "$out/stderr" >&2; echo "table3.sh: experiment $exp seed $seed failed" >&2; exit 1; }
    rows+=$(tail -n +2 "$out/$exp-$seed/summary.csv" | while IFS=, read -r e ch kp ki kd tr te; do
      printf '| %s | %s | %s | %.3g | %.3g | %.3g | %.4f | %.4f |\n' \
        "$e" "$ch" "$seed" "$kp" "$ki" "$kd" "$tr" "$te"
    done)$'\n'
  done
done
echo "| exp | channel | seed | k_p | k_i | k_d | AE train | AE test |"
echo "|---|---|---|---|---|---|---|---|"
printf '%s' "$rows"
