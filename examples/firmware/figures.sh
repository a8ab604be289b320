#!/usr/bin/env bash
# Figures for the README, from the release builds that ci.sh made (run it after them):
# flash/RAM of both binaries on both targets, flash bytes of the controller update, and
# instructions executed per update on the Cortex-M4F under QEMU.
#
# Flash bytes: `arm-none-eabi-nm --size-sort -C` of the `#[inline(never)]` wrapper
# `control_loop::control_step` (DualPid::update's own code; it calls Pid::update twice)
# and of `Pid<T>::update`.
# Instructions: QEMU translating one instruction per block (`-singlestep`, or
# `-accel tcg,one-insn-per-tb=on` on QEMU >= 8.1) with `-d exec,nochain` logs every
# instruction executed; `-dfilter` keeps those inside the functions of interest. Counted
# (1) in the `firmware` episode (train + test, 1200 calls of Pid<f32>::update on the real
# closed loop), (2) in `control_loop` run for 3 s of SysTick ticks (DualPid update through
# control_step, every instruction of it and of both Pid::update calls).
set -euo pipefail
cd "$(dirname "$0")"
NM=${NM:-arm-none-eabi-nm}
SIZE=${SIZE:-arm-none-eabi-size}
# Where cargo puts the builds of the workspace whose manifest is $1 (CARGO_TARGET_DIR, a
# config file, or its target/): cargo says, so no path is assumed.
target_dir() {
    cargo metadata --format-version 1 --no-deps --manifest-path "$1" |
        sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p'
}
target=$(target_dir Cargo.toml)
m4=$target/thumbv7em-none-eabihf/release
m0=$target/thumbv6m-none-eabi/release
# Every binary first: a missing build is one line, not a table of zeros.
for elf in "$m4/firmware" "$m4/control_loop" "$m0/firmware" "$m0/control_loop"; do
    [ -f "$elf" ] || { echo "figures.sh: no $elf: build both targets' release binaries first (ci.sh does)" >&2; exit 1; }
done

echo "flash = text + data, static RAM = data + bss (the stack comes on top):"
"$SIZE" "$m4/firmware" "$m4/control_loop" "$m0/firmware" "$m0/control_loop"

symbol() { # elf, regex -> "address size" of the first match
    "$NM" -C -S "$1" | awk -v re="$2" '$0 ~ re {print $1, $2; exit}'
}
bytes() { printf '%d' "0x$(symbol "$1" "$2" | cut -d' ' -f2)"; }
pid_f32='<pid_nostd::pid::Pid<f32>>::update$'
pid_q16='<pid_nostd::pid::Pid<fixed::FixedI32<.*>>::update$'
echo
echo "flash bytes (nm -S):"
printf '  thumbv7em  DualPid<f32>::update wrapper (control_step): %5d  + Pid<f32>::update: %5d\n' \
    "$(bytes "$m4/control_loop" 'control_loop::control_step$')" "$(bytes "$m4/control_loop" "$pid_f32")"
printf '  thumbv6m   DualPid<I16F16>::update wrapper:            %5d  + Pid<I16F16>::update: %5d  (+ shared __aeabi_lmul: %d)\n' \
    "$(bytes "$m0/control_loop" 'control_loop::control_step$')" "$(bytes "$m0/control_loop" "$pid_q16")" \
    "$(bytes "$m0/control_loop" ' __aeabi_lmul$')"

one_insn=-singlestep
if qemu-system-arm -machine none -accel tcg,help 2>&1 | grep -q one-insn-per-tb; then
    one_insn="-accel tcg,one-insn-per-tb=on"
fi
qemu() { # elf, dfilter, log, timeout
    timeout -s INT "$4" qemu-system-arm -cpu cortex-m4 -machine mps2-an386 -nographic \
        -semihosting-config enable=on,target=native $one_insn -d exec,nochain \
        -dfilter "$2" -D "$3" -kernel "$1" >/dev/null 2>&1 || [ $? -eq 124 ]
}
range() { read -r a s <<<"$(symbol "$1" "$2")"; echo "0x$a+0x$s"; }
start() { symbol "$1" "$2" | cut -d' ' -f1; }
# Instructions per call: log lines between two entries of the function starting at $2.
per_call() {
    awk -F/ -v entry="$2" '$2 == entry { if (n) print c; c = 0; n++ } { c++ } END { if (n) print c }' "$1" |
        sort -n | awk '{ v[NR] = $1; t += $1 } END { printf "%d calls, min %d, mean %.1f, max %d\n", NR, v[1], t / NR, v[NR] }'
}
log=$(mktemp -d)
trap 'rm -rf "$log"' EXIT
qemu "$m4/firmware" "$(range "$m4/firmware" "$pid_f32")" "$log/episode" 120
qemu "$m4/control_loop" "$(range "$m4/control_loop" 'control_loop::control_step$'),$(range "$m4/control_loop" "$pid_f32")" "$log/tick" 3
echo
echo "instructions executed on the Cortex-M4F (QEMU, one instruction per TB):"
echo "  Pid<f32>::update in the closed-loop episode:      $(per_call "$log/episode" "$(start "$m4/firmware" "$pid_f32")")"
echo "  DualPid<f32>::update (control_step) per SysTick:  $(per_call "$log/tick" "$(start "$m4/control_loop" 'control_loop::control_step$')")"
