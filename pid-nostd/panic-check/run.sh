#!/usr/bin/env bash
# Panic-never check for pid-nostd and its C library pid-nostd-ffi (SPEC §3, issue 18):
# builds the no_std binary in src/main.rs in
# release for Cortex-M4F and Cortex-M0. Its panic handler calls `pid_nostd_panic_is_reachable`,
# which is defined nowhere, so the link fails if the optimizer cannot prove every panic
# in every public update and configuration path unreachable.
# Needs: rustup target add thumbv7em-none-eabihf thumbv6m-none-eabi
set -euo pipefail
cd "$(dirname "$0")"

for target in thumbv7em-none-eabihf thumbv6m-none-eabi; do
    if ! cargo build --release --locked --target "$target"; then
        echo "panic-check: FAILED for $target. If the linker reports an undefined symbol" >&2
        echo "  'pid_nostd_panic_is_reachable', a panic is reachable from a pid-nostd public" >&2
        echo "  function. To find it, link anyway and look for the callers of the panic:" >&2
        echo "  RUSTFLAGS='-C link-arg=-Tlink.x -C symbol-mangling-version=v0 -C link-arg=--defsym=pid_nostd_panic_is_reachable=0' \\" >&2
        echo "    cargo build --release --target $target --target-dir /tmp/panic-check && arm-none-eabi-objdump -dC \\" >&2
        echo "    /tmp/panic-check/$target/release/panic-check | awk '/>:\$/{f=\$0} /bl.*panicking/{print f}'" >&2
        exit 1
    fi
    echo "panic-check: $target links: no reachable panic"
done
