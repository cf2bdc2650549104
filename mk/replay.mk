# mk/replay.mk: the trace reader's fast path checked against its general path and strtod.
#
#   make test-trace-parse   test/cli/trace_check.c: 500 random traces (every numeric form, CRLF,
#                           comments, other column orders, lines across read blocks, bad last
#                           rows) and every column with every kind of junk, read by both paths
#                           in lockstep: rows bit for bit, the same messages, numbers equal to
#                           strtod's. Part of test-cli, about 4 s.

$(O)/test/trace_check: test/cli/trace_check.c test/cli/xorshift.h $(O)/cli/common/trace.o \
    $(O)/cli/common/csv.o $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $(filter-out %.h,$^) -lm -o $@
test-cli: test-trace-parse
.PHONY: test-trace-parse
test-trace-parse: $(O)/test/trace_check
	@$<
