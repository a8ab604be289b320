#!/usr/bin/env bash
# CI for examples/firmware-c (issue 18); `.ci/run` calls it. Runs from anywhere.
#  1. tuner-host (release) and gains.h is what regen.sh makes now;
#  2. the C library for both Cortex-M targets (thumbv7em-none-eabihf, thumbv6m-none-eabi),
#     and the production sketch linked against each;
#  3. the C firmware under QEMU (Cortex-M4F, mps2-an386) and on the host (cc): both print
#     what `tuner-host evaluate --gains gains.h` prints, byte for byte; and the same for an
#     identified velocity-form plant (GAINS_PLANT_PARAMS) and for routes of a user's own
#     (GAINS_ROUTES);
#  4. a bad gains.h: exit 1, one line naming the field;
#  5. flash/RAM figures (figures.sh).
# The header's freshness and the panic-never link of the library are checked elsewhere
# (the workspace tests, pid-nostd/panic-check). Needs: rustup targets
# thumbv7em-none-eabihf thumbv6m-none-eabi; Debian gcc-arm-none-eabi
# libnewlib-arm-none-eabi qemu-system-arm. About 1-2 min warm (the library builds).
set -euo pipefail
fw=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$fw/../.." && pwd)
# Where cargo puts this workspace's builds (CARGO_TARGET_DIR, a config file, or target/):
# cargo says, so no path is assumed.
target_dir=$(cargo metadata --format-version 1 --no-deps --manifest-path "$root/Cargo.toml" |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
export CARGO_TERM_COLOR=never
step() { printf '\n--- firmware-c: %s\n' "$*"; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tuner="$target_dir/release/tuner-host"
build="$tmp/build"

step "tuner-host (release); gains.h is current (regen.sh into a temporary tree, then diff)"
(cd "$root" && cargo build --release -p tuner-host)
"$fw/regen.sh" "$tmp/regen"
if ! diff -u "$fw/gains/gains.h" "$tmp/regen/examples/firmware-c/gains/gains.h"; then
    echo "examples/firmware-c/gains/gains.h is stale: run examples/firmware-c/regen.sh" >&2
    exit 1
fi

step "the C library (controller only) for both targets, and the sketch linked against each"
for target in thumbv7em-none-eabihf thumbv6m-none-eabi; do
    (cd "$root" && cargo rustc --quiet -p pid-nostd-ffi --crate-type staticlib \
        --profile c-firmware --target "$target")
    mkdir -p "$build/lib/$target"
    cp "$target_dir/$target/c-firmware/libpid_nostd_ffi.a" "$build/lib/$target/"
done
make --no-print-directory -C "$fw" control_loop control_loop_m0 BUILD="$build" GAINS_DIR="$fw/gains" \
    LIB_M4="$build/lib/thumbv7em-none-eabihf/libpid_nostd_ffi.a" \
    LIB_M0="$build/lib/thumbv6m-none-eabi/libpid_nostd_ffi.a" >/dev/null

evaluate() { # the first line of `tuner-host evaluate` for both routes
    for route in train test; do
        "$tuner" evaluate --gains "$1" --route "$route" >"$tmp/evaluate.txt"
        head -n 1 "$tmp/evaluate.txt"
    done
}
evaluate "$fw/gains/gains.h" >"$tmp/host-evaluate.txt"

step "Cortex-M4F under QEMU mps2-an386 = tuner-host evaluate --gains gains.h"
"$fw/run.sh" "$fw/gains/gains.h" >"$tmp/m4.txt"
cat "$tmp/m4.txt"
diff "$tmp/host-evaluate.txt" "$tmp/m4.txt"
echo "= tuner-host evaluate --gains examples/firmware-c/gains/gains.h, byte for byte"

step "host build (cc) = tuner-host evaluate --gains gains.h"
"$fw/run.sh" --host "$fw/gains/gains.h" >"$tmp/host.txt"
diff "$tmp/host-evaluate.txt" "$tmp/host.txt"
echo "= tuner-host evaluate, byte for byte"

step "an identified, velocity-commanded plant (GAINS_PLANT_PARAMS with its [controller]) = tuner-host evaluate"
# The plant the gains were tuned on travels in the header; both builds run it, not the
# preset's defaults.
"$tuner" --algorithm ep-plus --budget 60 --plant fopdt \
    --plant-config "$root/tuner-host/tests/fixtures/velocity_fopdt.toml" \
    --emit "$tmp/identified.h" --out "$tmp/identified-run" --quiet >/dev/null
grep -q '^#define GAINS_PLANT_PARAMS_LEN 18u$' "$tmp/identified.h"
evaluate "$tmp/identified.h" >"$tmp/host-evaluate-identified.txt"
"$fw/run.sh" "$tmp/identified.h" >"$tmp/m4-identified.txt"
"$fw/run.sh" --host "$tmp/identified.h" >"$tmp/host-identified.txt"
cat "$tmp/m4-identified.txt"
diff "$tmp/host-evaluate-identified.txt" "$tmp/m4-identified.txt"
diff "$tmp/host-evaluate-identified.txt" "$tmp/host-identified.txt"
echo "= tuner-host evaluate --gains <identified velocity-form gains.h>, byte for byte (QEMU and host)"

step "routes of the user's own (GAINS_ROUTES) = tuner-host evaluate"
# Tuned on a routes file (0.8 m/s and 0.5 rad/s, a ramp: not the paper's routes), the
# header carries them; both builds replay them (pid_route_init_words).
"$tuner" --algorithm ep-plus --budget 60 --routes "$root/tuner-host/tests/fixtures/firmware_routes.toml" \
    --emit "$tmp/routes.h" --out "$tmp/routes-run" --quiet >/dev/null
grep -q '^#define GAINS_ROUTES_LEN 21u$' "$tmp/routes.h"
evaluate "$tmp/routes.h" >"$tmp/host-evaluate-routes.txt"
"$fw/run.sh" "$tmp/routes.h" >"$tmp/m4-routes.txt"
"$fw/run.sh" --host "$tmp/routes.h" >"$tmp/host-routes.txt"
cat "$tmp/m4-routes.txt"
diff "$tmp/host-evaluate-routes.txt" "$tmp/m4-routes.txt"
diff "$tmp/host-evaluate-routes.txt" "$tmp/host-routes.txt"
# The same gains on the paper's routes (the header without GAINS_ROUTES) score otherwise.
sed '/^\/\* The routes the gains were tuned/,/^#define GAINS_ROUTES_LEN /d' \
    "$tmp/routes.h" >"$tmp/no-routes.h"
"$fw/run.sh" --host "$tmp/no-routes.h" >"$tmp/host-no-routes.txt"
if diff -q "$tmp/host-routes.txt" "$tmp/host-no-routes.txt" >/dev/null; then
    echo "firmware-c: the same lines with and without GAINS_ROUTES: the routes were not replayed" >&2
    exit 1
fi
echo "= tuner-host evaluate --gains <gains.h tuned on --routes>, byte for byte (QEMU and host)"
# Words that are no routes (a shape of 7): exit 1, one line saying which.
sed 's|^    0x00000000u, /\* train\[0\].shape = |    0x00000007u, /* train[0].shape = |' \
    "$tmp/routes.h" >"$tmp/bad-routes.h"
status=0
"$fw/run.sh" --host "$tmp/bad-routes.h" >/dev/null 2>"$tmp/bad-routes.txt" || status=$?
message=$(grep '^firmware-c: ' "$tmp/bad-routes.txt" || true)
echo "exit $status: $message"
if [ "$status" -ne 1 ] || [ "$message" != "firmware-c: GAINS_ROUTES refused: routes was refused" ]; then
    echo "firmware-c: bad GAINS_ROUTES were not refused as expected" >&2
    exit 1
fi

step "a gains.h with a negative gain: exit 1, one line naming the field"
sed 's/\.ki = [0-9.e-]*f/.ki = -1.0f/' "$fw/gains/gains.h" >"$tmp/bad.h"
status=0
"$fw/run.sh" "$tmp/bad.h" >/dev/null 2>"$tmp/bad.txt" || status=$?
message=$(grep '^firmware-c: ' "$tmp/bad.txt" || true)
echo "exit $status: $message"
if [ "$status" -ne 1 ] || [ "$message" != "firmware-c: invalid GAINS_CONFIG: ki must not be negative" ]; then
    echo "firmware-c: a bad gains.h was not refused as expected" >&2
    exit 1
fi

step "figures"
cp -r "$fw/build/m4/firmware.elf" "$build/m4/"
"$fw/figures.sh" "$build"
