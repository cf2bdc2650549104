# mk/synth.mk: arrest-synth and the shipped traces.
#
#   make tools         also builds $(O)/bin/arrest-synth
#   make traces        regenerates every shipped trace under traces/ (scripts/make-traces.sh)
#   make test-synth    end-to-end tests of arrest-synth and of the shipped traces
#
# Included before mk/tools.mk, so the binary gets its own variable and joins `tools` as an extra
# prerequisite (make merges the prerequisites of one target).

SYNTH_BIN := $(O)/bin/arrest-synth
SYNTH_SRC := $(wildcard cli/synth/*.c) $(wildcard sim/synth_*.c) sim/channel.c cli/common/cliutil.c cli/common/cliopt.c cli/common/csv.c
SYNTH_HDR := $(wildcard cli/synth/*.h sim/synth_*.h) cli/common/cliopt.h

$(SYNTH_BIN): $(SYNTH_SRC) $(SYNTH_HDR) $(LIB) $(wildcard include/arrest/*.h) mk/synth.mk
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $(SYNTH_SRC) $(LIB) $(LDLIBS) -o $@

tools: $(SYNTH_BIN)

.PHONY: traces test-synth
traces: $(SYNTH_BIN)
	SYNTH=$(SYNTH_BIN) scripts/make-traces.sh traces

test-synth: $(SYNTH_BIN)
	SYNTH=$(SYNTH_BIN) sh test/cli/test_synth.sh

TEST_TARGETS += test-synth
