#!/usr/bin/env bash
# Flash and RAM figures of the C firmware (ci.sh builds the ELFs first):
#   figures.sh BUILD_DIR
# `arm-none-eabi-size` of both programs, then what libpid_nostd_ffi.a itself adds to
# control_loop.elf (the production sketch, library without the plant feature) on the
# Cortex-M4F and the Cortex-M0: the sizes
# of the archive's input sections that the linker kept, per output section, read from
# the link map (flash = .text/.rodata + .data's initial values, RAM = .data + .bss).
set -euo pipefail
build=${1:?usage: figures.sh BUILD_DIR}
SIZE=${SIZE:-arm-none-eabi-size}

echo "flash = text + data, static RAM = data + bss (the stack comes on top):"
"$SIZE" "$build/m4/firmware.elf" "$build/m4/control_loop.elf" "$build/m0/control_loop.elf"

library_sections() { # map -> "output-section bytes" per kept input section of the archive
    awk '/^Linker script and memory map/ { on = 1 } on' "$1" | awk '
        function hex(s,   i, n) { # mawk has no strtonum
            n = 0; s = tolower(substr(s, 3))
            for (i = 1; i <= length(s); i++) n = n * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1
            return n
        }
        /^\.[A-Za-z]/ { out = $1 }
        /libpid_nostd_ffi\.a\(/ {
            for (i = 1; i < NF; i++) if ($i ~ /^0x[0-9a-f]+$/ && $(i + 1) ~ /^0x[0-9a-f]+$/) {
                print out, hex($(i + 1)); break
            }
        }'
}
for core in m4 m0; do
    echo
    echo "libpid_nostd_ffi.a in $core/control_loop.elf (dual_pid_init/update and all they call):"
    library_sections "$build/$core/control_loop.map" | awk '
        { bytes[$1] += $2 }
        END {
            text = bytes[".text"] + bytes[".ARM.exidx"]; data = bytes[".data"]; bss = bytes[".bss"]
            printf "  flash %d bytes (code and constants %d, initialised data %d), static RAM %d bytes\n",
                text + data, text, data, data + bss
        }'
done
