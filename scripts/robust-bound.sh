#!/usr/bin/env bash
# Issue 13's robustness goal in context: what one set of gains per unseen Husky variant
# reaches. For each of the 16 variants `compare` scores on (examples/unseen_variants.rs),
# ep-plus (warm start, 2000 evaluations, seed 1) tuned on that variant's train route and
# SIMC from that variant's step test, both scored on that variant's test route; prints
# the per-variant table and the means, to set beside `compare --robust 4 --init simc`'s
# unseen-variant AE (README "Tuning on a budget").
#   scripts/robust-bound.sh [OUT_DIR]     (default runs/robust-bound; ~1 min release)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-runs/robust-bound}
cargo build --release -q -p tuner-host --examples --bins
target=$(cargo metadata --format-version 1 --no-deps | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
tuner="$target/release/tuner-host"
"$target/release/examples/unseen_variants" "$out" >/dev/null
total() { # AE linear + angular of `evaluate`'s first line
    awk '{ split($2, l, "="); split($3, a, "="); printf "%.6f", l[2] + a[2] }'
}
echo "| variant | ep-plus tuned on it | SIMC from its step test |"
echo "|---|---:|---:|"
sum_ep=0; sum_simc=0; n=0
for cfg in "$out"/variant-*.toml; do
    v=$(basename "$cfg" .toml)
    for alg in ep-plus simc; do
        init=(); [ "$alg" = ep-plus ] && init=(--init simc)
        "$tuner" --algorithm "$alg" "${init[@]}" --plant husky --plant-config "$cfg" --seed 1 \
            --quiet --out "$out/$v-$alg" --emit "$out/$v-$alg.rs" 2>/dev/null
        "$tuner" evaluate --gains "$out/$v-$alg.rs" --route test --plant husky --plant-config "$cfg" \
            | head -n 1 | total >"$out/$v-$alg.ae"
    done
    ep=$(cat "$out/$v-ep-plus.ae"); simc=$(cat "$out/$v-simc.ae")
    echo "| $v | $ep | $simc |"
    sum_ep=$(awk -v s="$sum_ep" -v x="$ep" 'BEGIN { print s + x }')
    sum_simc=$(awk -v s="$sum_simc" -v x="$simc" 'BEGIN { print s + x }')
    n=$((n + 1))
done
awk -v e="$sum_ep" -v s="$sum_simc" -v n="$n" 'BEGIN {
    printf "| mean of %d | %.4f | %.4f |\n", n, e / n, s / n }'
