# mk/tools.mk: host tools in cli/ (arrest-replay ...) and their end-to-end tests.
BIN := $(O)/bin
TOOLS :=

tools: $(TOOLS)

test-cli:
	@echo "test-cli: no CLI tests yet"
