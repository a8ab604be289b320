#!/usr/bin/env bash
# Builds the C firmware for a gains file emitted by `tuner-host --emit gains.h` and runs it:
#
#   examples/firmware-c/run.sh [--host] GAINS_H
#
# By default on the Cortex-M4F under `qemu-system-arm -machine mps2-an386` (library for
# thumbv7em-none-eabihf, arm-none-eabi-gcc + newlib); with --host, the same main.c built
# with the host's `cc` against a host build of the library (quick tests). Prints the two
# `route=... ae_linear=... ae_angular=...` lines on stdout (build logs go to stderr) and
# exits with the program's status.
# Needs: Debian gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm (not for --host).
set -euo pipefail
fw=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$fw/../.." && pwd)
# Where cargo puts this workspace's builds (CARGO_TARGET_DIR, a config file, or target/):
# cargo says, so no path is assumed.
target_dir=$(cargo metadata --format-version 1 --no-deps --manifest-path "$root/Cargo.toml" |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
mode=m4
if [ "${1:-}" = --host ]; then
    mode=host
    shift
fi
if [ $# -ne 1 ]; then
    echo "usage: run.sh [--host] GAINS_H" >&2
    exit 2
fi
if [ ! -f "$1" ]; then
    echo "run.sh: GAINS_H $1: no such file" >&2
    exit 2
fi
build="$fw/build"
mkdir -p "$build/gains" "$build/lib/$mode"
# main.c includes "gains.h": the chosen file under that name, alone in its directory.
cp "$1" "$build/gains/gains.h"

# The library with the plant model (feature "plant"), kept apart from the controller-only
# build that figures.sh measures.
if [ "$mode" = m4 ]; then
    (cd "$root" && cargo rustc --quiet -p pid-nostd-ffi --features plant --crate-type staticlib \
        --profile c-firmware --target thumbv7em-none-eabihf)
    cp "$target_dir/thumbv7em-none-eabihf/c-firmware/libpid_nostd_ffi.a" "$build/lib/m4/"
    make --no-print-directory -C "$fw" m4 BUILD="$build" GAINS_DIR="$build/gains" \
        LIB_M4="$build/lib/m4/libpid_nostd_ffi.a" >&2
    exec timeout 120 qemu-system-arm -cpu cortex-m4 -machine mps2-an386 -nographic \
        -semihosting-config enable=on,target=native -kernel "$build/m4/firmware.elf"
else
    (cd "$root" && cargo rustc --quiet -p pid-nostd-ffi --features plant --crate-type staticlib)
    cp "$target_dir/debug/libpid_nostd_ffi.a" "$build/lib/host/"
    make --no-print-directory -C "$fw" host BUILD="$build" GAINS_DIR="$build/gains" \
        LIB_HOST="$build/lib/host/libpid_nostd_ffi.a" >&2
    exec "$build/host/firmware"
fi
