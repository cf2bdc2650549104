# mk/tools.mk: host tools in cli/<tool>/ over cli/common/ (arrest-replay ...) and their end-to-end tests.
BIN := $(O)/bin
CLI_COMMON := $(O)/cli/common/csv.o $(O)/cli/common/stats.o $(O)/cli/common/patternfile.o $(O)/cli/common/replay_out.o $(O)/cli/common/cliutil.o $(O)/cli/common/cliopt.o \
    $(O)/cli/common/trace.o $(O)/cli/common/dare_text.o

$(O)/cli/%.o: cli/%.c $(wildcard cli/*/*.h sim/*.h) $(wildcard include/arrest/*.h) $(GAINS_TABLES)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -c $< -o $@

$(O)/sim/%.o: sim/%.c $(wildcard sim/*.h) $(wildcard include/arrest/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -c $< -o $@

$(BIN)/arrest-replay: $(O)/cli/replay/replay.o $(O)/cli/common/trace_par.o $(CLI_COMMON) $(MW_REPLAY_OBJ) \
    $(HOST_OBJ) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -pthread $^ $(LDLIBS) $(MW_LDLIBS) -o $@

TOOLS += $(BIN)/arrest-replay
tools: $(TOOLS)

test-cli: tools
	@sh test/cli/test_replay.sh $(BIN)
	@sh test/cli/test_replay_threads.sh $(BIN)

$(BIN)/arrest-sizes: $(O)/cli/sizes/sizes.o $(O)/cli/common/cliutil.o $(O)/cli/common/cliopt.o $(O)/cli/common/csv.o $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $^ $(LDLIBS) -o $@

TOOLS += $(BIN)/arrest-sizes
tools: $(BIN)/arrest-sizes

.PHONY: sizes
sizes: $(BIN)/arrest-sizes
	@$(BIN)/arrest-sizes

# End-to-end tests on the shipped traces (expected outputs, LOS accuracy, AoA methods on sparse
# sampling); part of test-cli.
test-cli: test-traces
.PHONY: test-traces expected demo
test-traces: tools
	@sh test/cli/test_traces.sh $(BIN)

# Regenerate test/expected/ from this build, the paper's tracker (review the diff before
# committing it).
expected: tools
	@set -e; for env in open hallway office home; do for kind in track sparse; do \
	    $(BIN)/arrest-replay --paper --calib traces/$$env-calib.csv traces/$$env-$$kind.csv \
	        > test/expected/$$env-$$kind.csv 2>/dev/null; done; done; \
	echo "expected: rewrote test/expected/*.csv with $(BIN)/arrest-replay"

# The README's first quick-start command: install, build, replay a shipped trace with the summary.
DEMO_ENV ?= open
demo: deps
	@$(MAKE) --no-print-directory tools >/dev/null
	@echo "== arrest-replay --truth on traces/$(DEMO_ENV)-track.csv (synthetic; see traces/README.md)"
	$(BIN)/arrest-replay --calib traces/$(DEMO_ENV)-calib.csv --truth traces/$(DEMO_ENV)-track.csv \
	    > $(O)/demo-$(DEMO_ENV).csv
	@echo "== per-sweep estimates written to $(O)/demo-$(DEMO_ENV).csv (first rows:)"
	@head -4 $(O)/demo-$(DEMO_ENV).csv | cut -d, -f1-11
	@echo "== harder environments: make demo DEMO_ENV=office | hallway | home"

# the CSV number parser's fast path is exact (same double as strtod)
$(O)/test/csv_parse_check: test/cli/csv_parse_check.c test/cli/xorshift.h $(O)/cli/common/csv.o
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $(filter-out %.h,$^) -lm -o $@
test-cli: test-csv-parse
.PHONY: test-csv-parse
test-csv-parse: $(O)/test/csv_parse_check
	@$<
