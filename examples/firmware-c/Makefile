# The C firmware against libpid_nostd_ffi.a: `make m4` (Cortex-M4F, for QEMU mps2-an386)
# and `make host` (the same main.c with the host's cc). run.sh builds the libraries with
# cargo first and passes their paths; by hand:
#
#   make m4 GAINS_DIR=dir/with/gains.h LIB_M4=../../target/thumbv7em-none-eabihf/c-firmware/libpid_nostd_ffi.a
#
# This is also the pattern for any Makefile project: the header's directory on the include
# path, the archive on the link line, the hard-float ABI of the thumbv7em-none-eabihf
# library, and --gc-sections (the archive holds all of core; only what is called stays).

ROOT := ../..
GAINS_DIR ?= gains
BUILD ?= build
LIB_M4 ?= $(ROOT)/target/thumbv7em-none-eabihf/c-firmware/libpid_nostd_ffi.a
LIB_HOST ?= $(ROOT)/target/debug/libpid_nostd_ffi.a
INCLUDE := -I$(ROOT)/pid-nostd-ffi/include -I$(GAINS_DIR)

# No -ffast-math and no contraction: the AE sum must round as Rust's f32 sum does.
CFLAGS_COMMON := -std=c11 -Wall -Wextra -Werror -O2 -ffp-contract=off $(INCLUDE)

M4_CC := arm-none-eabi-gcc
M4_ARCH := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
M4_CFLAGS := $(CFLAGS_COMMON) $(M4_ARCH) -ffunction-sections -fdata-sections
M4_LDFLAGS := $(M4_ARCH) -T link.ld -nostartfiles --specs=nano.specs --specs=rdimon.specs \
	-Wl,--gc-sections -Wl,--no-warn-execstack

HOST_CC ?= cc
# What a Rust static library for the host needs from the system (as printed by
# `cargo rustc ... -- --print native-static-libs`).
HOST_LIBS := -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc

.PHONY: m4 host control_loop control_loop_m0 clean
m4: $(BUILD)/m4/firmware.elf
host: $(BUILD)/host/firmware
# The production sketch, for the flash/RAM figures (figures.sh); needs LIB_M4 built
# without the plant feature.
control_loop: $(BUILD)/m4/control_loop.elf
# The same sketch on a Cortex-M0 (soft float), link only: the thumbv6m-none-eabi library
# resolves against newlib and libgcc (no start-up code for that core here).
control_loop_m0: $(BUILD)/m0/control_loop.elf

$(BUILD)/m4/firmware.elf: main.c startup.c link.ld $(GAINS_DIR)/gains.h $(LIB_M4)
	@mkdir -p $(dir $@)
	$(M4_CC) $(M4_CFLAGS) -c main.c -o $(BUILD)/m4/main.o
	$(M4_CC) $(M4_CFLAGS) -c startup.c -o $(BUILD)/m4/startup.o
	$(M4_CC) $(M4_LDFLAGS) -Wl,-Map=$(BUILD)/m4/firmware.map $(BUILD)/m4/main.o \
		$(BUILD)/m4/startup.o $(LIB_M4) -lm -o $@

$(BUILD)/m4/control_loop.elf: control_loop.c hal.c startup.c link.ld $(GAINS_DIR)/gains.h $(LIB_M4)
	@mkdir -p $(dir $@)
	$(M4_CC) $(M4_CFLAGS) -c control_loop.c -o $(BUILD)/m4/control_loop.o
	$(M4_CC) $(M4_CFLAGS) -c hal.c -o $(BUILD)/m4/hal.o
	$(M4_CC) $(M4_CFLAGS) -c startup.c -o $(BUILD)/m4/startup.o
	$(M4_CC) $(M4_LDFLAGS) -Wl,-Map=$(BUILD)/m4/control_loop.map $(BUILD)/m4/control_loop.o \
		$(BUILD)/m4/hal.o $(BUILD)/m4/startup.o $(LIB_M4) -o $@

LIB_M0 ?= $(ROOT)/target/thumbv6m-none-eabi/c-firmware/libpid_nostd_ffi.a
M0_ARCH := -mcpu=cortex-m0 -mthumb -mfloat-abi=soft
$(BUILD)/m0/control_loop.elf: control_loop.c hal.c link.ld $(GAINS_DIR)/gains.h $(LIB_M0)
	@mkdir -p $(dir $@)
	$(M4_CC) $(CFLAGS_COMMON) $(M0_ARCH) -ffunction-sections -fdata-sections \
		-c control_loop.c -o $(BUILD)/m0/control_loop.o
	$(M4_CC) $(CFLAGS_COMMON) $(M0_ARCH) -ffunction-sections -fdata-sections -c hal.c -o $(BUILD)/m0/hal.o
	$(M4_CC) $(M0_ARCH) -T link.ld -nostartfiles -e main --specs=nano.specs --specs=nosys.specs \
		-Wl,--gc-sections -Wl,--no-warn-execstack -Wl,-Map=$(BUILD)/m0/control_loop.map \
		$(BUILD)/m0/control_loop.o $(BUILD)/m0/hal.o $(LIB_M0) -o $@

$(BUILD)/host/firmware: main.c $(GAINS_DIR)/gains.h $(LIB_HOST)
	@mkdir -p $(dir $@)
	$(HOST_CC) $(CFLAGS_COMMON) main.c $(LIB_HOST) $(HOST_LIBS) -o $@

clean:
	rm -rf $(BUILD)
