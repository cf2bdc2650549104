# mk/pattern.mk: arrest-pattern (the antenna's gain pattern learnt from calibration spins,
# docs/pattern.md) and its end-to-end tests.
#
#   make tools          also builds $(O)/bin/arrest-pattern
#   make test-pattern   learning checked against the true pattern and an independent numpy
#                       implementation over several seeds and pattern shapes, --check, --bearing
#                       unknown, bad input (part of make test)
#
# Included after mk/tools.mk (it uses CLI_COMMON) and before mk/tests.mk (TEST_TARGETS).

PATTERN_OBJ := $(O)/cli/pattern/arrest-pattern.o $(O)/cli/pattern/pattern_learn.o \
    $(O)/cli/pattern/pattern_out.o

$(BIN)/arrest-pattern: $(PATTERN_OBJ) $(CLI_COMMON) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $^ $(LDLIBS) -o $@

TOOLS += $(BIN)/arrest-pattern
tools: $(BIN)/arrest-pattern

.PHONY: test-pattern
test-pattern: $(BIN)/arrest-pattern $(SYNTH_BIN) $(BIN)/arrest-replay
	@PYTHON=$(PYTHON) sh test/cli/test_pattern.sh $(BIN)

TEST_TARGETS += test-pattern

# make bench-pattern: runtime for 100 revolutions (bench/bench_pattern.sh), part of make bench
BENCH_PATTERN_REVS ?= 100
.PHONY: bench-pattern
bench-pattern: bench-machine $(BIN)/arrest-pattern $(SYNTH_BIN)
	@sh bench/bench_pattern.sh $(BIN) $(BENCH_PATTERN_REVS) $(BENCH_RUNS) $(O)/bench/pattern
bench: bench-pattern
