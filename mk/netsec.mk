# mk/netsec.mk: hostile input at the network edge and the writers' output (docs/reliability.md,
# R1-R11 and B5).
#
#   make test-lcm-hostile  arrest-listen --lcm against hostile LCM datagrams (malformed LC02/LC03,
#                          liblcm's out-of-bounds fragment, amplifying and out-of-range Sweeps,
#                          non-finite Estimates) and then real traffic, inside the private
#                          network namespace (test/cli/test_lcm_hostile.sh); part of make test
#   make fuzz-long         every libFuzzer target for FUZZ_LONG_SECONDS (default 600) each
#
# Included after mk/fuzz.mk (FUZZ_TARGETS, FUZZ_LD, FUZZ_LCM_OBJ) and before mk/tests.mk.

# The datagram receiver of arrest-listen --lcm (cli/lcm_wire.c and the subscriber of
# cli/publish_lcm.c with arrest-listen's sinks).
ifeq ($(FUZZ_LCM),1)
FUZZ_TARGETS += lcmudp
endif
$(O)/fuzz/fuzz_lcmudp: test/fuzz/fuzz_lcmudp.c cli/publish/listen.c $(FUZZ_HDR) $(FUZZ_LCM_OBJ) \
    $(FUZZ_CLI_LIB) $(LIB)
	@mkdir -p $(dir $@)
	$(FUZZ_LD) $< $(FUZZ_LCM_OBJ) $(FUZZ_CLI_LIB) $(LIB) $(LDLIBS) $$(pkg-config --libs lcm) -o $@

FUZZ_LONG_SECONDS ?= 600
.PHONY: fuzz-long test-lcm-hostile
fuzz-long: fuzz-build
	@$(FUZZ_RUN) --seconds $(FUZZ_LONG_SECONDS) $(FUZZ_TARGETS)

test-lcm-hostile: tools
	@sh test/cli/netns.sh sh test/cli/test_lcm_hostile.sh $(MW_BIN)

TEST_TARGETS += test-lcm-hostile

# Every writer's output read back by arrest-replay, under hostile input too
# (test/cli/test_writers.sh; record_hostile: CRC-valid frames with far-apart sweep ids).
$(O)/rec/record_hostile: test/cli/record_hostile.c $(LIB) $(wildcard include/arrest/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $< $(LIB) $(LDLIBS) -o $@

.PHONY: test-writers
test-writers: tools $(O)/rec/record_hostile $(GAINS_TOOL)
	@sh test/cli/test_writers.sh $(O)/bin $(O)/rec/record_hostile $(GAINS_TOOL)

TEST_TARGETS += test-writers
