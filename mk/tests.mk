# mk/tests.mk: unit tests (cmocka), symbol checks and the variant matrix.
#
# A unit test is test/<name>.c, a cmocka program linked with the library (and the host-only
# objects); list it in UNIT_TESTS. Tests run from the repository root (vectors under test/vectors).

UNIT_TESTS += test_types test_sweep test_aoa test_pattern test_frames test_speed test_distance test_lqg test_tracker test_aoa_fast
# test_predicted: the bin loops by selects (hosts) against those that skip empty bins (Cortex-M3)
UNIT_TESTS += test_predicted
$(O)/test/test_predicted: src/cane/sweep.c src/cane/motion.c src/core/mathx.h
# test_aoa512: the AVX-512 kernels (the sample correlation, the curve's scan) beside the AVX2
# ones, also through SIMDe's portable AVX-512 operations (Debian's libsimde-dev), against their
# contracts
UNIT_TESTS += test_aoa512
$(O)/test/test_aoa512: src/cane/aoa_samples_kernel.h src/cane/aoa_scan512.h src/cane/aoa_simd.h

# The AVX-512 paths on an emulated AVX-512 processor (Bochs; scripts/avx512-emulated.sh): the
# library's native AVX-512 kernels against their contracts (test_aoa512) and arrest-replay's
# output the same bytes as this machine's, on the full-sweep and the sample paths (about 95 s)
.PHONY: test-avx512-emulated
test-avx512-emulated: $(O)/bin/arrest-replay $(O)/bin/arrest-synth $(O)/test/test_aoa512
	@sh scripts/avx512-emulated.sh check $(O) $(O)/avx512
TEST_TARGETS += test-avx512-emulated

TEST_BIN := $(patsubst %,$(O)/test/%,$(UNIT_TESTS))
TEST_LDLIBS := -lcmocka -lm

# TEST_EXTRA_<name>: further objects a test links (tool code it checks)
.SECONDEXPANSION:
$(O)/test/%: test/%.c test/testutil.h $(LIB) $(HOST_OBJ) $$(TEST_EXTRA_$$*)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -Itest $< $(TEST_EXTRA_$*) $(HOST_OBJ) $(LIB) $(TEST_LDLIBS) -o $@

# Run the unit tests of this variant (O, REAL, CC, SAN).
unit: $(TEST_BIN)
	@set -e; for t in $(TEST_BIN); do echo "== $$t"; $$t; done

# The portable library must not reference the heap, stdio, exit/abort or alloca.
FORBIDDEN_SYMS := malloc calloc realloc free alloca __builtin_alloca printf fprintf sprintf snprintf \
    puts fputs putchar fwrite fopen exit abort _exit assert __assert_fail
check-symbols: $(LIB)
	@defined=$$(nm -g --defined-only $(LIB) 2>/dev/null | awk 'NF == 3 {print $$3}' | sort -u); \
	undef=$$(nm -u $(LIB) | awk 'NF >= 2 {print $$NF}' | sort -u); \
	ext=$$(printf '%s\n' "$$undef" | grep -vxF "$$defined" | tr '\n' ' '); \
	bad=""; for s in $(FORBIDDEN_SYMS); do \
	    if printf '%s\n' $$ext | grep -qx "$$s"; then bad="$$bad $$s"; fi; done; \
	if [ -n "$$bad" ]; then echo "check-symbols: $(LIB) references:$$bad"; exit 1; fi; \
	echo "check-symbols: $(LIB) references no heap/stdio/exit symbols; external: $$ext"

# make install into a scratch prefix, then build a program against it with pkg-config
check-install: $(LIB)
	@rm -rf $(O)/install-check && $(MAKE) --no-print-directory install-lib PREFIX=$(CURDIR)/$(O)/install-check >/dev/null
	@printf '#include "arrest/arrest.h"\nint main(void) { arrest_pattern_t p; return arrest_pattern_model(&p); }\n' \
	    > $(O)/install-check/t.c
	@PKG_CONFIG_PATH=$(CURDIR)/$(O)/install-check/lib/pkgconfig $(CC) -std=c99 $(O)/install-check/t.c \
	    $$(PKG_CONFIG_PATH=$(CURDIR)/$(O)/install-check/lib/pkgconfig pkg-config --cflags --libs arrest) \
	    -o $(O)/install-check/t && $(O)/install-check/t && echo "check-install: installed headers, library and arrest.pc work"

# Every variant the issue asks for. Each is a recursive make with its own O, building on both
# cores (VARIANT_JOBS; the tests of a variant still run one after the other).
VARIANT_JOBS ?= -j2
variants:
	$(MAKE) $(VARIANT_JOBS) O=build unit check-symbols check-install
	$(MAKE) $(VARIANT_JOBS) O=build/double REAL=double unit check-symbols check-install
	$(MAKE) $(VARIANT_JOBS) O=build/double REAL=double MIDDLEWARE=0 test-replay-double
	$(MAKE) $(VARIANT_JOBS) O=build/clang CC=clang lib check-symbols
	$(MAKE) $(VARIANT_JOBS) O=build/nosimd EXTRA_CFLAGS=-DARREST_NO_SIMD unit
	$(MAKE) $(VARIANT_JOBS) O=build/double REAL=double cross
	$(MAKE) $(VARIANT_JOBS) O=build/clang-double CC=clang REAL=double lib
	$(MAKE) $(VARIANT_JOBS) O=build/asan OPT="-O1 -g" SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" unit

# Fragments append their own end-to-end targets to TEST_TARGETS (test-gains, test-synth ...).
TEST_TARGETS += test-cli

test: deps
	$(MAKE) variants
	$(MAKE) $(VARIANT_JOBS) tools
	$(MAKE) $(TEST_TARGETS)

# The double build through the replay's end-to-end tests too (expected outputs are the float
# build's; the comparison tolerates 1e-3 + 1e-5 |x|).
.PHONY: test-replay-double
test-replay-double: $(O)/bin/arrest-replay $(O)/bin/arrest-synth
	@sh test/cli/test_replay.sh $(O)/bin
	@sh test/cli/test_traces.sh $(O)/bin

# The layers point down (test/check_layers.sh, docs/architecture.md).
.PHONY: check-layers
check-layers:
	@sh test/check_layers.sh
TEST_TARGETS += check-layers

# Function length limits (test/check_funcsize.py) and make help's completeness (test/check_help.sh).
.PHONY: check-funcsize check-help
check-funcsize:
	@$(PYTHON) test/check_funcsize.py
check-help:
	@sh test/check_help.sh
TEST_TARGETS += check-help check-funcsize
