#!/usr/bin/env bash
# Regenerates the checked-in gains files with tuner-host: a fixed run of the project's own
# search (ep-plus, 2000 evaluations on the husky, seed 1; a fraction of a second), once on
# f32 (gains.rs, Cortex-M4F) and once on I16F16 (gains_q16.rs, Cortex-M0).
#
#   examples/firmware/regen.sh [DIR]
#
# writes DIR/examples/firmware/gains.rs and gains_q16.rs (DIR defaults to the repository
# root). The files quote their command line, so it is run exactly the same way every time:
# from DIR, with relative paths; CI passes a temporary DIR and diffs the results with the
# checked-in files. Needs `cargo build --release -p tuner-host` first.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
# Where cargo puts the builds of the workspace whose manifest is $1 (CARGO_TARGET_DIR, a
# config file, or its target/): cargo says, so no path is assumed.
target_dir() {
    cargo metadata --format-version 1 --no-deps --manifest-path "$1" |
        sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p'
}
tuner="$(target_dir "$root/Cargo.toml")/release/tuner-host"
mkdir -p "${1:-$root}"
dest=$(cd "${1:-$root}" && pwd)
[ -x "$tuner" ] || { echo "regen.sh: build tuner-host first: cargo build --release -p tuner-host" >&2; exit 1; }
cd "$dest"
mkdir -p examples/firmware
"$tuner" --algorithm ep-plus --seed 1 --quiet \
    --out target/firmware-gains/f32 --emit examples/firmware/gains.rs
"$tuner" --algorithm ep-plus --seed 1 --scalar i16f16 --quiet \
    --out target/firmware-gains/i16f16 --emit examples/firmware/gains_q16.rs
