# mk/emulate.mk: arrest-emulate, the closed-loop emulation of Section VII.
#
#   make tools          also builds $(O)/bin/arrest-emulate
#   make test-emulate   end-to-end tests (test/cli/test_emulate.sh)
#   make reproduce      the studies behind the paper's emulation claims (scripts/reproduce.sh):
#                       rewrites docs/reproduction.md and docs/figures/
#
# Included after mk/synth.mk and before mk/tools.mk and mk/tests.mk, so the binary has its own
# variable and joins `tools` as an extra prerequisite. It compiles its sources directly (like
# mk/synth.mk) instead of using tools.mk's object rule, so that it does not depend on the order
# of the fragments.

EMU_BIN := $(O)/bin/arrest-emulate
EMU_SRC := $(wildcard cli/emulate/*.c) cli/common/csv.c cli/common/patternfile.c \
    cli/common/cliutil.c cli/common/cliopt.c cli/common/dare_text.c cli/common/stats.c $(wildcard sim/*.c)
EMU_HDR := $(wildcard cli/emulate/*.h) cli/common/csv.h cli/common/patternfile.h cli/common/stats.h cli/common/cliopt.h $(wildcard sim/*.h)

$(EMU_BIN): $(EMU_SRC) $(EMU_HDR) $(HOST_OBJ) $(LIB) $(wildcard include/arrest/*.h) mk/emulate.mk
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $(EMU_SRC) $(HOST_OBJ) $(LIB) $(LDLIBS) -o $@

tools: $(EMU_BIN)

.PHONY: test-emulate reproduce
test-emulate: $(EMU_BIN)
	EMU=$(EMU_BIN) sh test/cli/test_emulate.sh

# Both cores by default; JOBS=1 for one.
JOBS ?= 2
reproduce: $(EMU_BIN)
	EMU=$(EMU_BIN) JOBS=$(JOBS) PYTHON=$(PYTHON) FOLLOW_STUDY=1 sh scripts/reproduce.sh

TEST_TARGETS += test-emulate
