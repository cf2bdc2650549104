# mk/sil.mk: software in the loop (docs/firmware.md, "Software in the loop").
#
#   make sil              the controller's application logic (ports/mbed/controller/controller.c,
#                         unchanged) built for the host, in closed loop with a simulated radio MCU
#                         (the real serial protocol) and the emulator's world: 300 decision periods
#                         at v_L^max = 1 m/s, line-of-sight channel; reports P(d <= 5 m) and the
#                         distance figures, fails below SIL_MIN_P
#   make test-sil-faults  the fault tests: link cut, main-loop hang, radio reset mid-scan, stepper
#                         late by 200 ms
#
# Variables: SIL_SEEDS (first seed, default 1), SIL_RUNS (1), SIL_PERIODS (300), SIL_MIN_P (0.99).

# a test rig, not an installed tool: not in $(O)/bin
SIL_BIN := $(O)/sil/arrest-sil
SIL_SRC := $(wildcard test/sil/*.c) ports/mbed/controller/controller.c $(wildcard sim/*.c)
SIL_HDR := $(wildcard test/sil/*.h) ports/mbed/controller/controller.h $(wildcard sim/*.h)
SIL_SEEDS ?= 1
SIL_RUNS ?= 1
SIL_PERIODS ?= 300
SIL_MIN_P ?= 0.99

$(SIL_BIN): $(SIL_SRC) $(SIL_HDR) $(HOST_OBJ) $(LIB) $(wildcard include/arrest/*.h) mk/sil.mk
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -Itest/sil -Iports/mbed/controller $(SIL_SRC) $(HOST_OBJ) $(LIB) \
	    $(LDLIBS) -o $@

.PHONY: sil test-sil-faults
sil: $(SIL_BIN)
	$(SIL_BIN) --seed $(SIL_SEEDS) --runs $(SIL_RUNS) --periods $(SIL_PERIODS) --min-p $(SIL_MIN_P)

test-sil-faults: $(SIL_BIN)
	$(SIL_BIN) --fault all

TEST_TARGETS += sil test-sil-faults

# arrest-record --config against a simulated MCU on a pty (test/cli/record_mcu.c)
REC_MCU := $(O)/rec/record_mcu

$(REC_MCU): test/cli/record_mcu.c test/cli/pty_raw.h $(LIB) $(wildcard include/arrest/*.h) mk/sil.mk
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $< $(LIB) $(LDLIBS) -o $@

.PHONY: test-record-config
test-record-config: $(O)/bin/arrest-record $(REC_MCU)
	REC=$(O)/bin/arrest-record MCU=$(REC_MCU) sh test/cli/test_record_config.sh

TEST_TARGETS += test-record-config
