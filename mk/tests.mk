# mk/tests.mk: unit tests (cmocka), symbol checks and the variant matrix.
#
# A unit test is test/<name>.c, a cmocka program linked with the library (and the host-only
# objects); list it in UNIT_TESTS. Tests run from the repository root (vectors under test/vectors).

UNIT_TESTS += test_types test_sweep test_aoa test_pattern test_frames test_speed test_distance test_lqg test_tracker

TEST_BIN := $(patsubst %,$(O)/test/%,$(UNIT_TESTS))
TEST_LDLIBS := -lcmocka -lm

$(O)/test/%: test/%.c test/testutil.h $(LIB) $(HOST_OBJ)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -Itest $< $(HOST_OBJ) $(LIB) $(TEST_LDLIBS) -o $@

# Run the unit tests of this variant (O, REAL, CC, SAN).
unit: $(TEST_BIN)
	@set -e; for t in $(TEST_BIN); do echo "== $$t"; $$t; done

# The portable library must not reference the heap, stdio, exit/abort or alloca.
FORBIDDEN_SYMS := malloc calloc realloc free alloca __builtin_alloca printf fprintf sprintf snprintf \
    puts fputs putchar fwrite fopen exit abort _exit assert __assert_fail
check-symbols: $(LIB)
	@undef=$$(nm -u $(LIB) | awk '{print $$NF}' | sort -u); \
	bad=""; for s in $(FORBIDDEN_SYMS); do \
	    if echo "$$undef" | grep -qx "$$s"; then bad="$$bad $$s"; fi; done; \
	if [ -n "$$bad" ]; then echo "check-symbols: $(LIB) references:$$bad"; exit 1; fi; \
	echo "check-symbols: $(LIB) references no heap/stdio/exit symbols (undefined: $$(echo $$undef | tr '\n' ' '))"

# Every variant the issue asks for. Each is a recursive make with its own O.
variants:
	$(MAKE) O=build unit check-symbols
	$(MAKE) O=build/double REAL=double unit check-symbols
	$(MAKE) O=build/clang CC=clang lib check-symbols
	$(MAKE) O=build/clang-double CC=clang REAL=double lib
	$(MAKE) O=build/asan OPT="-O1 -g" SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" unit

# Fragments append their own end-to-end targets to TEST_TARGETS (test-gains, test-synth ...).
TEST_TARGETS += test-cli

test: deps
	$(MAKE) variants
	$(MAKE) $(TEST_TARGETS)
