# mk/install.mk: MCAP recordings (their end-to-end test), make install / uninstall with man pages,
# the float/double ABI guard and the command-line conventions of every tool (docs/install.md,
# docs/mcap.md).

# the project venv of scripts/install-deps.sh (the `mcap` reader)
VENV_PY ?= build/venv/bin/python

.PHONY: test-mcap
# arrest-replay/arrest-listen --mcap read back by the official reader (test/cli/test_mcap.sh runs
# itself inside a private network namespace)
test-mcap: tools
	@PY=$(VENV_PY) sh test/cli/test_mcap.sh $(BIN)

TEST_TARGETS += test-mcap

.PHONY: test-abi
# a double program against the float library (and the reverse) must fail to link, naming the cause
ABI_DOUBLE_O := build/double
test-abi: $(LIB)
	@$(MAKE) --no-print-directory O=$(ABI_DOUBLE_O) REAL=double lib >/dev/null
	@CC="$(CC)" sh test/cli/test_abi.sh $(LIB) $(ABI_DOUBLE_O)/libarrest.a include $(GEN)

TEST_TARGETS += test-abi
