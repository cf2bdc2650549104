# mk/recscan.mk: arrest-record --scan, reception-time binning on the host (cli/record/record_scan.c,
# docs/record.md "Reception-time binning").
#
#   make test-record-scan   a simulated radio MCU on a pty in real time ($(O)/rec/record_radio,
#                           test/cli/record_radio.c): every row within 1 bin of the antenna's step
#                           when the beacon was heard, with retransmissions, duplicates and a full
#                           queue (test/cli/test_record_scan.sh, ~30 s)

REC_RADIO := $(O)/rec/record_radio

$(REC_RADIO): test/cli/record_radio.c test/cli/pty_raw.h $(LIB) $(wildcard include/arrest/*.h) mk/recscan.mk
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $< $(LIB) $(LDLIBS) -o $@

.PHONY: test-record-scan
test-record-scan: $(O)/bin/arrest-record $(REC_RADIO)
	@sh test/cli/test_record_scan.sh $(O)/bin $(REC_RADIO)

TEST_TARGETS += test-record-scan
