# mk/tools.mk: host tools in cli/ (arrest-replay ...) and their end-to-end tests.
BIN := $(O)/bin
CLI_COMMON := $(O)/cli/csv.o $(O)/cli/stats.o $(O)/cli/patternfile.o $(O)/cli/replay_out.o

$(O)/cli/%.o: cli/%.c $(wildcard cli/*.h) $(wildcard include/arrest/*.h) $(GEN)/arrest_gains_table.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -c $< -o $@

$(BIN)/arrest-replay: $(O)/cli/replay.o $(CLI_COMMON) $(HOST_OBJ) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $^ $(LDLIBS) -o $@

TOOLS += $(BIN)/arrest-replay
tools: $(TOOLS)

test-cli: tools
	@sh test/cli/test_replay.sh $(BIN)

$(BIN)/arrest-sizes: $(O)/cli/sizes.o $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $^ $(LDLIBS) -o $@

TOOLS += $(BIN)/arrest-sizes
tools: $(BIN)/arrest-sizes

.PHONY: sizes
sizes: $(BIN)/arrest-sizes
	@$(BIN)/arrest-sizes
