# mk/firmware.mk: firmware modules tests, cross build, on-target test.
# Included before mk/tests.mk. docs/firmware.md describes all of it.
#
#   make cross               the library for Cortex-M3 (all of ARREST_SRC) into $(CROSS_O):
#                            text/data/bss, a size budget, no heap/stdio/exit symbols
#   make test-target         known-answer image for QEMU mps2-an385, expected values from the
#                            host build of the same vectors; QEMU's exit code is the verdict
#   make test-target-O0      the same image built without optimisation (an unoptimised build
#                            keeps the frame pointer: the portable loops instead of the assembly)
#   make check-hdlc-vectors  regenerate test/vectors/hdlc_vectors.h, compare with the committed copy
#
# Variables: CROSS_PREFIX (arm-none-eabi-), CROSS_O ($(O)/cross), CROSS_FLASH_BUDGET and
# CROSS_RAM_BUDGET (bytes), QEMU (qemu-system-arm), QEMU_TIMEOUT (s). REAL applies as everywhere.

UNIT_TESTS += test_hdlc test_link test_proto test_clock test_timebin test_failsafe test_scan test_ranging test_move test_store

CROSS_PREFIX ?= arm-none-eabi-
CROSS_CC := $(CROSS_PREFIX)gcc
CROSS_AR := $(CROSS_PREFIX)ar
CROSS_SIZE := $(CROSS_PREFIX)size
CROSS_NM := $(CROSS_PREFIX)nm
QEMU ?= qemu-system-arm
QEMU_TIMEOUT ?= 120

CROSS_O ?= $(O)/cross
CROSS_ARCH := -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
CROSS_OPT ?= -Os -g
# The strict flags of the host library build (-Werror included), for the target.
CROSS_CFLAGS := $(STRICT) $(CROSS_ARCH) $(CROSS_OPT) -ffunction-sections -fdata-sections \
    $(REALDEF) $(GAINSDEF) -I$(ARREST_INC) $(CROSS_EXTRA_CFLAGS)
CROSS_LIB := $(CROSS_O)/libarrest.a
CROSS_OBJ := $(patsubst $(ARREST_DIR)/src/%.c,$(CROSS_O)/obj/%.o,$(ARREST_SRC))

# Budget of the library itself, summed over the archive's members (arm-none-eabi-size -t):
# flash = text + data, RAM = data + bss. The library keeps no state of its own (every state
# struct is the caller's), so its RAM is 0; the budget guards against globals creeping in.
# libm and libgcc (soft-float) routines the library calls are linked by the application and not
# counted here; the test image's map file (build/cross/target/arrest-kat.map) shows them.
# 24 KB until the firmware layer gained the clock estimator, the scan's angle history and the
# cycle's fail-safe (firmware 12.4 KB in the double build), and CAST the following behaviour
# (follow.c 2.0 KB, tracker.c +1.3 KB): 32 KB now, the double build at 30.8 KB (float 27.2 KB).
# Both target MCUs have 512 KB of flash. The double build is cross-compiled to prove that it
# builds strict and free of heap/stdio for the target, not as a configuration anyone flashes (the
# Cortex-M3 has no FPU, soft-float double code is larger): it has its own budget, 40 KB, since the
# motion-aware tracker brought it to 36.4 KB. The stored configuration (store.c, 2.2 KB) took the
# float build past 32 KB (34.7 KB with the link sessions): 36 KB now. The drop counters in STATUS,
# the scan's acceleration ramp and arrest_proto_link_send took the double build from 40,389 to
# 41,370 bytes (float 35,467 to 36,264): the double budget is 44 KB now.
ifeq ($(REAL),double)
CROSS_FLASH_BUDGET ?= 45056
else
CROSS_FLASH_BUDGET ?= 36864
endif
CROSS_RAM_BUDGET ?= 4096

# Undefined symbols the library must not reference: the host list of mk/tests.mk plus newlib's
# reentrant heap, stdio and assert entry points.
CROSS_FORBIDDEN = $(FORBIDDEN_SYMS) _malloc_r _free_r _calloc_r _realloc_r _sbrk _sbrk_r \
    __assert_func _printf_r _vfprintf_r iprintf siprintf _puts_r fputc _write _impure_ptr \
    stdout stderr

$(CROSS_O)/obj/%.o: src/%.c $(wildcard include/arrest/*.h) $(wildcard src/*/*.h)
	@mkdir -p $(dir $@)
	$(CROSS_CC) $(CROSS_CFLAGS) -c $< -o $@

$(CROSS_LIB): $(CROSS_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@
	$(CROSS_AR) rcs $@ $^

.PHONY: cross test-target test-target-O0 check-hdlc-vectors
cross: $(CROSS_LIB)
	@echo "cross: $(CROSS_LIB): $(CROSS_CC) $(CROSS_ARCH) $(CROSS_OPT), REAL=$(REAL)"
	@$(CROSS_SIZE) -t $(CROSS_LIB) | sed 's| (ex $(CROSS_LIB))||'
	@set -e; set -- $$($(CROSS_SIZE) -t $(CROSS_LIB) | awk '/TOTALS/ { print $$1, $$2, $$3 }'); \
	flash=$$(($$1 + $$2)); ram=$$(($$2 + $$3)); \
	echo "cross: flash (text+data) $$flash of $(CROSS_FLASH_BUDGET) bytes," \
	    "RAM (data+bss) $$ram of $(CROSS_RAM_BUDGET) bytes"; \
	if [ $$flash -gt $(CROSS_FLASH_BUDGET) ] || [ $$ram -gt $(CROSS_RAM_BUDGET) ]; then \
	    echo "cross: over budget (CROSS_FLASH_BUDGET, CROSS_RAM_BUDGET in mk/firmware.mk)"; exit 1; fi
	@$(CROSS_NM) --defined-only $(CROSS_LIB) | awk 'NF == 3 { print $$3 }' | sort -u \
	    > $(CROSS_O)/defined.txt
	@$(CROSS_NM) -u $(CROSS_LIB) | awk 'NF == 2 && $$1 == "U" { print $$2 }' | sort -u \
	    | grep -vxF -f $(CROSS_O)/defined.txt > $(CROSS_O)/external.txt || true
	@bad=""; for s in $(CROSS_FORBIDDEN); do \
	    if grep -qxF "$$s" $(CROSS_O)/external.txt; then bad="$$bad $$s"; fi; done; \
	echo "cross: external references: $$(tr '\n' ' ' < $(CROSS_O)/external.txt)"; \
	if [ -n "$$bad" ]; then \
	    echo "cross: $(CROSS_LIB) references forbidden symbols:$$bad"; exit 1; fi; \
	echo "cross: no heap, stdio, exit/abort or assert symbol referenced"

# ---- on-target test
TARGET_O := $(CROSS_O)/target
TARGET_SRC := test/target/startup.c test/target/main.c test/target/kat.c
TARGET_LD := test/target/mps2-an385.ld
TARGET_ELF := $(TARGET_O)/arrest-kat.elf
TARGET_DEPS := test/target/kat.h test/vectors/hdlc_vectors.h $(wildcard include/arrest/*.h)
TARGET_CFLAGS := -std=c99 -Wall -Wextra -Werror $(CROSS_ARCH) -O2 -g -ffunction-sections \
    -fdata-sections $(REALDEF) -I$(ARREST_INC) -I$(GEN) -Itest -Itest/target -I$(TARGET_O)
# Own start-up code (vector table at 0, .data copy, .bss zeroing); newlib-nano with semihosting
# (librdimon) for printf, -u _printf_float for its %g.
TARGET_LDFLAGS := -nostartfiles -T $(TARGET_LD) --specs=nano.specs --specs=rdimon.specs \
    -u _printf_float -Wl,--gc-sections -Wl,-Map=$(TARGET_O)/arrest-kat.map
QEMU_FLAGS := -M mps2-an385 -nographic -monitor none -semihosting-config enable=on,target=native \
    -icount shift=0,sleep=off

# The expected values: the same vectors through the host build of the library, this make run.
$(TARGET_O)/kat_gen: test/target/kat_gen.c test/target/kat.c $(TARGET_DEPS) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -Itest -Itest/target test/target/kat_gen.c test/target/kat.c $(LIB) -lm -o $@

$(TARGET_O)/kat_expected.h: $(TARGET_O)/kat_gen
	$< > $@.tmp
	mv $@.tmp $@

$(TARGET_ELF): $(TARGET_SRC) $(TARGET_LD) $(TARGET_DEPS) $(TARGET_O)/kat_expected.h $(CROSS_LIB)
	@mkdir -p $(dir $@)
	$(CROSS_CC) $(TARGET_CFLAGS) $(TARGET_SRC) $(CROSS_LIB) -lm $(TARGET_LDFLAGS) -o $@
	$(CROSS_SIZE) $@

test-target: $(TARGET_ELF)
	@echo "test-target: $(QEMU) $(QEMU_FLAGS) -kernel $(TARGET_ELF)"
	@set +e; timeout $(QEMU_TIMEOUT) $(QEMU) $(QEMU_FLAGS) -kernel $(TARGET_ELF) \
	    > $(TARGET_O)/qemu.log 2>&1; \
	rc=$$?; cat $(TARGET_O)/qemu.log; \
	if [ $$rc -eq 124 ]; then echo "test-target: QEMU timed out after $(QEMU_TIMEOUT) s"; exit 1; fi; \
	if [ $$rc -ne 0 ]; then echo "test-target: FAILED (exit code $$rc)"; exit 1; fi; \
	echo "test-target: passed (exit code 0)"

# An unoptimised build takes the portable loops; its known answers are the same.
test-target-O0:
	@mkdir -p $(O)
	@$(MAKE) --no-print-directory -f $(firstword $(MAKEFILE_LIST)) O=$(O)/target-O0 \
	    CROSS_OPT="-O0 -g" test-target > $(O)/target-O0.log 2>&1 || \
	    { tail -20 $(O)/target-O0.log; echo "test-target-O0: FAILED"; exit 1; }
	@tail -2 $(O)/target-O0.log | sed 's/^test-target:/test-target-O0:/'

# The committed HDLC vectors are what their generator makes.
check-hdlc-vectors:
	@mkdir -p $(O)
	$(PYTHON) test/vectors/hdlc_gen.py > $(O)/hdlc_vectors.h
	cmp test/vectors/hdlc_vectors.h $(O)/hdlc_vectors.h
	@echo "check-hdlc-vectors: test/vectors/hdlc_vectors.h is up to date"

TEST_TARGETS += cross test-target test-target-O0 check-hdlc-vectors
