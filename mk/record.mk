# mk/record.mk: arrest-record, the host bridge from the radio MCU's serial stream to a trace
# (docs/record.md), and its end-to-end test.
#
#   make tools          also builds $(O)/bin/arrest-record
#   make $(O)/bin/arrest-record   just the tool
#   make test-record    end-to-end tests (test/cli/test_record.sh) with the stream generator
#                       $(O)/rec/record_feed (test/cli/record_feed.c)
#
# Included before mk/tools.mk and mk/tests.mk: the rules below use only variables of the top-level
# Makefile (O, CC, CFLAGS_TOOL, LIB, LDLIBS, GEN, PYTHON); the binary joins `tools` as an extra
# prerequisite and the test joins TEST_TARGETS.

REC_BIN := $(O)/bin/arrest-record
REC_FEED := $(O)/rec/record_feed
# The tool and the arrest-replay pieces it shares: the per-sweep output (replay_out), the number
# parsers (csv), gain-pattern files (patternfile).
REC_SRC := cli/record/record.c cli/record/record_opts.c cli/record/record_scan.c cli/record/record_config.c cli/common/replay_out.c cli/common/csv.c cli/common/patternfile.c cli/common/cliutil.c cli/common/cliopt.c
REC_HDR := cli/record/record_opts.h cli/record/record_scan.h cli/record/record_config.h cli/common/replay_out.h cli/common/csv.h cli/common/patternfile.h cli/common/cliopt.h

REC_DEPS := $(LIB) $(wildcard include/arrest/*.h) $(GAINS_TABLES) mk/record.mk

$(REC_BIN): $(REC_SRC) $(REC_HDR) $(REC_DEPS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $(REC_SRC) $(LIB) $(LDLIBS) -o $@

$(REC_FEED): test/cli/record_feed.c $(REC_DEPS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $< $(LIB) $(LDLIBS) -o $@

tools: $(REC_BIN)

.PHONY: test-record
test-record: $(REC_BIN) $(REC_FEED) $(O)/bin/arrest-replay
	@PYTHON=$(PYTHON) sh test/cli/test_record.sh $(O)/bin $(REC_FEED)

TEST_TARGETS += test-record
