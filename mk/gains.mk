# mk/gains.mk: the offline Riccati tool and the library's compiled-in gain tables.
#
#   $(HOSTBIN)/arrest-gains        built with the host compiler HOSTCC (not $(CC): a cross build
#                                  sets CC), from cli/gains/ + src/host/ + src/core/types.c
#   src/cast/gains_emulation.h     the committed gain tables, one per shipped design (both
#   src/cast/gains_prototype.h     strategies), written by arrest-gains; src/cast/gains.c
#                                  includes one (GAINS_DESIGN). No firmware build runs the solver.
#   make gains-tables              rewrite the committed tables with the tool (review the diff)
#   make check-gains-tables        regenerate them into $(GEN) and compare byte for byte
#   test-gains                     the CLI tests (test/cli/test_gains.sh)
#   UNIT_TESTS += test_dare        the solver's unit tests (test/test_dare.c)
#
# The tool is shared by every build variant (O, REAL, CC, SAN): it does not use their flags.

HOSTCC ?= cc
HOST_CFLAGS ?= -std=c99 -D_POSIX_C_SOURCE=200809L -O2 -g -Wall -Wextra -Werror -Wshadow \
    -Wconversion -Wdouble-promotion
GAINS_TOOL := $(HOSTBIN)/arrest-gains
GAINS_TOOL_SRC := $(wildcard cli/gains/*.c) cli/common/dare_text.c cli/common/cliutil.c \
    cli/common/cliopt.c cli/common/csv.c $(ARREST_HOST_SRC) src/core/types.c
GAINS_DESIGNS := emulation prototype
GAINS_TABLES := $(patsubst %,src/cast/gains_%.h,$(GAINS_DESIGNS))

ifeq ($(filter $(GAINS_DESIGN),$(GAINS_DESIGNS)),)
$(error GAINS_DESIGN=$(GAINS_DESIGN): must be one of $(GAINS_DESIGNS))
endif

UNIT_TESTS += test_dare
# the fault texts the solver tests check live with the tools
TEST_EXTRA_test_dare = $(O)/cli/common/dare_text.o
TEST_TARGETS += test-gains check-gains-tables

$(GAINS_TOOL): $(GAINS_TOOL_SRC) $(wildcard cli/gains/*.h) cli/common/dare_text.h cli/common/cliutil.h \
    cli/common/cliopt.h cli/common/csv.h $(wildcard src/host/*.h) \
    $(ARREST_INC)/arrest/dare.h $(ARREST_INC)/arrest/types.h $(ARREST_INC)/arrest/config.h \
    src/core/mathx.h
	@mkdir -p $(dir $@)
	$(HOSTCC) $(HOST_CFLAGS) -I$(ARREST_INC) -Icli/gains -Icli/common $(GAINS_TOOL_SRC) -lm -o $@

.PHONY: gains-tool test-gains gains-tables check-gains-tables
gains-tool: $(GAINS_TOOL)

gains-tables: $(GAINS_TOOL)
	@set -e; for d in $(GAINS_DESIGNS); do \
	    $(GAINS_TOOL) --preset $$d --strategy both --prefix ARREST_GAINS \
	        --emit-header src/cast/gains_$$d.h; done; \
	echo "gains-tables: rewrote $(GAINS_TABLES)"

# (the header records its own command line, so the check writes the same relative path)
check-gains-tables: $(GAINS_TOOL)
	@rm -rf $(GEN)/check && mkdir -p $(GEN)/check/src/cast
	@set -e; for d in $(GAINS_DESIGNS); do \
	    (cd $(GEN)/check && $(abspath $(GAINS_TOOL)) --preset $$d --strategy both \
	        --prefix ARREST_GAINS --emit-header src/cast/gains_$$d.h); \
	    cmp src/cast/gains_$$d.h $(GEN)/check/src/cast/gains_$$d.h; done; \
	echo "check-gains-tables: $(GAINS_TABLES) are what arrest-gains writes"

test-gains: $(GAINS_TOOL)
	sh test/cli/test_gains.sh $(GAINS_TOOL)
