# mk/linkdelay.mk: arrest-emulate's serial-link model (--link-loss, --bin-by; sim/link_delay.c,
# docs/emulation.md "The serial link").
#
#   make test-emulate-link   reception-time binning through a lossy link matches no link,
#                            arrival-time binning degrades (test/cli/test_emulate_link.sh, ~10 s)

.PHONY: test-emulate-link
test-emulate-link: $(EMU_BIN)
	@PYTHON=$(PYTHON) sh test/cli/test_emulate_link.sh $(EMU_BIN)

TEST_TARGETS += test-emulate-link
