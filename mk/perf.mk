# mk/perf.mk: the throughput work's checks that are not timings (timings: mk/bench.mk).
#
#   make test-reproduce-shard   scripts/reproduce.sh in 4 shards and merged: the same report and
#                               figures, byte for byte, as one run (a small run)
.PHONY: test-reproduce-shard
test-reproduce-shard: $(EMU_BIN)
	@sh test/cli/test_reproduce_shard.sh $(EMU_BIN) $(O)/test-reproduce-shard

TEST_TARGETS += test-reproduce-shard
