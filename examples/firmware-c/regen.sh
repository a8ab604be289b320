#!/usr/bin/env bash
# Regenerates the checked-in examples/firmware-c/gains/gains.h with tuner-host: the run that
# examples/firmware/gains.rs comes from (ep-plus, 2000 evaluations on the husky, seed 1),
# emitted as a C header, so both firmwares print the same two lines.
#
#   examples/firmware-c/regen.sh [DIR]
#
# writes DIR/examples/firmware-c/gains/gains.h (DIR defaults to the repository root), run from
# DIR with relative paths, as the header quotes its command line; CI passes a temporary
# DIR and diffs. Needs `cargo build --release -p tuner-host` first.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
# Where cargo puts this workspace's builds (CARGO_TARGET_DIR, a config file, or target/):
# cargo says, so no path is assumed.
target_dir=$(cargo metadata --format-version 1 --no-deps --manifest-path "$root/Cargo.toml" |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
tuner="$target_dir/release/tuner-host"
mkdir -p "${1:-$root}"
dest=$(cd "${1:-$root}" && pwd)
[ -x "$tuner" ] || { echo "regen.sh: build tuner-host first: cargo build --release -p tuner-host" >&2; exit 1; }
cd "$dest"
mkdir -p examples/firmware-c/gains
"$tuner" --algorithm ep-plus --seed 1 --quiet \
    --out target/firmware-gains/c --emit examples/firmware-c/gains/gains.h
