#!/usr/bin/env bash
# CI for examples/firmware (SPEC §6); `.ci/run` calls it. Runs from anywhere.
#  1. builds tuner-host (release) and checks gains.rs / gains_q16.rs are what regen.sh
#     makes now;
#  2. checks the firmware's panic-free f32 formatting against core's `{:?}` on the host;
#  3. runs the firmware under QEMU on the Cortex-M4F (f32, mps2-an386) and the Cortex-M0
#     (I16F16, microbit) and diffs its lines with `tuner-host evaluate` on the same file:
#     byte for byte; and the same on a plant identified from the committed bag
#     (a gains file with PLANT_PARAMS), and on routes of a user's own (a gains file with
#     ROUTES, built with the panic-never handler; also on the Cortex-M0 in I16F16; and
#     words that are no routes are refused, exit 1);
#  4. builds both binaries for both targets with the panic-never handler (links only if
#     no panic is reachable), after clippy;
#  5. prints flash/RAM and the update figures (figures.sh).
# Needs: rustup targets thumbv7em-none-eabihf thumbv6m-none-eabi; Debian packages
# qemu-system-arm binutils-arm-none-eabi.
set -euo pipefail
fw=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$fw/../.." && pwd)
export CARGO_TERM_COLOR=never
step() { printf '\n--- firmware: %s\n' "$*"; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Where cargo puts the builds of the workspace whose manifest is $1 (CARGO_TARGET_DIR, a
# config file, or its target/): cargo says, so no path is assumed.
target_dir() {
    cargo metadata --format-version 1 --no-deps --manifest-path "$1" |
        sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p'
}
tuner="$(target_dir "$root/Cargo.toml")/release/tuner-host"

step "tuner-host (release)"
(cd "$root" && cargo build --release -p tuner-host)

step "gains files are current (regen.sh into a temporary tree, then diff)"
"$fw/regen.sh" "$tmp/regen"
for f in gains.rs gains_q16.rs; do
    if ! diff -u "$fw/$f" "$tmp/regen/examples/firmware/$f"; then
        echo "examples/firmware/$f is stale: run examples/firmware/regen.sh" >&2
        exit 1
    fi
done

step "ShortestF32 writes what {:?} writes (host)"
host=$(rustc -vV | sed -n 's/^host: //p')
(cd "$fw/host-check" && cargo test --release --locked --quiet --target "$host")

# The first line of `tuner-host evaluate` for both routes (through a file: `| head`
# would close the pipe on a process that still writes).
evaluate() {
    for route in train test; do
        "$tuner" evaluate --gains "$1" --route "$route" >"$tmp/evaluate.txt"
        head -n 1 "$tmp/evaluate.txt"
    done
}

step "Cortex-M4F (f32) under QEMU mps2-an386 = tuner-host evaluate"
# Build first: the timeout is for QEMU (a firmware that never exits), not for compiling.
(cd "$fw" && cargo build --release --locked --bin firmware)
(cd "$fw" && timeout 300 cargo run --release --locked --bin firmware) >"$tmp/m4.txt"
evaluate "$fw/gains.rs" >"$tmp/host-f32.txt"
cat "$tmp/m4.txt"
diff "$tmp/host-f32.txt" "$tmp/m4.txt"
echo "= tuner-host evaluate --gains examples/firmware/gains.rs, byte for byte"

step "Cortex-M4F on an identified plant (PLANT_PARAMS) = tuner-host evaluate"
# The README's "Your own robot" loop: identify the committed bag, tune on the identified
# plant (--plant-config) and emit; the file carries the plant's parameters, so the
# firmware rebuilds that plant and prints the same lines. (~30 s: one firmware rebuild.)
"$tuner" identify --log "$root/tuner-host/tests/fixtures/robot_noisy.mcap" --out "$tmp/plant.toml"
"$tuner" --algorithm ep-plus --budget 60 --plant fopdt --plant-config "$tmp/plant.toml" \
    --emit "$tmp/gains_identified.rs" --out "$tmp/identified-run" --quiet
grep -q '^pub const PLANT_PARAMS: &\[u32\] = &\[$' "$tmp/gains_identified.rs"
(cd "$fw" && GAINS_RS="$tmp/gains_identified.rs" cargo build --release --locked --bin firmware)
(cd "$fw" && GAINS_RS="$tmp/gains_identified.rs" timeout 300 cargo run --release --locked --bin firmware) >"$tmp/m4-identified.txt"
evaluate "$tmp/gains_identified.rs" >"$tmp/host-identified.txt"
cat "$tmp/m4-identified.txt"
diff "$tmp/host-identified.txt" "$tmp/m4-identified.txt"
echo "= tuner-host evaluate --gains <identified plant's gains.rs>, byte for byte"

step "Cortex-M4F on routes of the user's own (ROUTES) = tuner-host evaluate"
# Tuned on a routes file (0.8 m/s and 0.5 rad/s, a ramp: not the paper's routes), the file
# carries them; the firmware replays them and prints what `evaluate` prints. Built with
# the panic-never handler, so the link also proves the routes' reader panic-free, and run
# as built. (~30 s: one firmware rebuild.)
"$tuner" --algorithm ep-plus --budget 60 --routes "$root/tuner-host/tests/fixtures/firmware_routes.toml" \
    --emit "$tmp/gains_routes.rs" --out "$tmp/routes-run" --quiet
grep -q '^pub const ROUTES: &\[u32\] = &\[$' "$tmp/gains_routes.rs"
(cd "$fw" && GAINS_RS="$tmp/gains_routes.rs" cargo build --release --locked --bin firmware --features panic-never)
(cd "$fw" && GAINS_RS="$tmp/gains_routes.rs" timeout 300 cargo run --release --locked --bin firmware --features panic-never) >"$tmp/m4-routes.txt"
evaluate "$tmp/gains_routes.rs" >"$tmp/host-routes.txt"
cat "$tmp/m4-routes.txt"
diff "$tmp/host-routes.txt" "$tmp/m4-routes.txt"
# The same gains on the paper's routes (the file without ROUTES) score otherwise: the
# lines above are the file's routes', not the built-in ones'.
sed '/^\/\/\/ The routes the gains were tuned/,/^];$/d' "$tmp/gains_routes.rs" >"$tmp/gains_no_routes.rs"
evaluate "$tmp/gains_no_routes.rs" >"$tmp/host-no-routes.txt" 2>/dev/null # its header is stale: a note
if diff -q "$tmp/host-routes.txt" "$tmp/host-no-routes.txt" >/dev/null; then
    echo "firmware: the same lines with and without ROUTES: the routes were not replayed" >&2
    exit 1
fi
echo "= tuner-host evaluate --gains <gains.rs tuned on --routes>, byte for byte"
# Words that are no routes (a shape of 7): exit 1, one line saying which. (~10 s.)
sed 's|^    0x00000000, // train\[0\].shape = 0 |    0x00000007, // train[0].shape = 7 |' \
    "$tmp/gains_routes.rs" >"$tmp/gains_bad_routes.rs"
(cd "$fw" && GAINS_RS="$tmp/gains_bad_routes.rs" cargo build --release --locked --bin firmware --features panic-never)
status=0
(cd "$fw" && GAINS_RS="$tmp/gains_bad_routes.rs" timeout 300 cargo run --release --locked --bin firmware --features panic-never) \
    >/dev/null 2>"$tmp/bad-routes.txt" || status=$?
message=$(grep '^firmware: ' "$tmp/bad-routes.txt" || true)
echo "exit $status: $message"
if [ "$status" -ne 1 ] || [ "$message" != 'firmware: ROUTES: invalid parameter `shape`: must be 0 (step) or 1 (ramp)' ]; then
    echo "firmware: bad ROUTES were not refused as expected" >&2
    exit 1
fi

step "Cortex-M0 (I16F16) under QEMU microbit = tuner-host evaluate"
(cd "$fw" && cargo build --release --locked --target thumbv6m-none-eabi --bin firmware)
(cd "$fw" && timeout 300 cargo run --release --locked --target thumbv6m-none-eabi --bin firmware) >"$tmp/m0.txt"
evaluate "$fw/gains_q16.rs" >"$tmp/host-i16f16.txt"
cat "$tmp/m0.txt"
diff "$tmp/host-i16f16.txt" "$tmp/m0.txt"
echo "= tuner-host evaluate --gains examples/firmware/gains_q16.rs, byte for byte"

step "Cortex-M0 (I16F16) on routes of the user's own (ROUTES) = tuner-host evaluate"
# The same routes file, fixed-point gains, panic-never link as above. (~15 s.)
"$tuner" --algorithm ep-plus --budget 60 --scalar i16f16 \
    --routes "$root/tuner-host/tests/fixtures/firmware_routes.toml" \
    --emit "$tmp/gains_q16_routes.rs" --out "$tmp/routes-q16-run" --quiet >/dev/null
grep -q '^pub const ROUTES: &\[u32\] = &\[$' "$tmp/gains_q16_routes.rs"
m0_routes=(--release --locked --target thumbv6m-none-eabi --bin firmware --features panic-never)
(cd "$fw" && GAINS_RS="$tmp/gains_q16_routes.rs" cargo build "${m0_routes[@]}")
(cd "$fw" && GAINS_RS="$tmp/gains_q16_routes.rs" timeout 300 cargo run "${m0_routes[@]}") >"$tmp/m0-routes.txt"
evaluate "$tmp/gains_q16_routes.rs" >"$tmp/host-q16-routes.txt"
cat "$tmp/m0-routes.txt"
diff "$tmp/host-q16-routes.txt" "$tmp/m0-routes.txt"
echo "= tuner-host evaluate --gains <gains_q16.rs tuned on --routes>, byte for byte"

step "rustfmt, clippy"
(cd "$fw" && cargo fmt -- --check)
for target in thumbv7em-none-eabihf thumbv6m-none-eabi; do
    (cd "$fw" && cargo clippy --release --locked --target "$target" --bins -- -D warnings)
done

step "figures (release builds, default panic handler)"
(cd "$fw" && cargo build --release --locked --target thumbv6m-none-eabi --bins &&
    cargo build --release --locked --bins)
"$fw/figures.sh"

step "panic-never link of both binaries, both targets"
for target in thumbv7em-none-eabihf thumbv6m-none-eabi; do
    if ! (cd "$fw" && cargo build --release --locked --target "$target" --bins --features panic-never); then
        echo "firmware: a panic is reachable ($target). Link anyway and find the callers:" >&2
        echo "  RUSTFLAGS='-C link-arg=-Tlink.x -C symbol-mangling-version=v0 -C link-arg=--defsym=firmware_panic_is_reachable=0' \\" >&2
        echo "    cargo build --release --target $target --features panic-never --target-dir /tmp/fw-panic" >&2
        echo "  arm-none-eabi-objdump -dC /tmp/fw-panic/$target/release/firmware | awk '/>:\$/{f=\$0} /bl.*panic/{print f}'" >&2
        exit 1
    fi
    echo "$target: links with the panic-never handler: no reachable panic"
done
