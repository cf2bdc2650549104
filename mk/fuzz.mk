# mk/fuzz.mk: reliability (docs/reliability.md): libFuzzer targets, sensor and link
# fault tests, the soak run, the tools on bad input, the load test.
#
#   make fuzz            build the fuzz targets (clang, libFuzzer + ASan + UBSan) and run each for
#                        FUZZ_SECONDS (default 60), after replaying its regression inputs
#   make fuzz-smoke      the same for FUZZ_SMOKE_SECONDS (default 5) each: part of make test
#   make fuzz-known      replay test/fuzz/known-bugs/ (inputs of reported, unfixed bugs): expected
#                        to fail until they are fixed; then move them to test/fuzz/regressions/
#   make fuzz-build      only build them, into $(FUZZ_O)/fuzz/ (FUZZ_TARGETS=... to choose)
#   make test-faults     the sensor and link fault tests (test/test_faults.c) at their short
#                        length (SOAK_PERIODS=20000 tracker periods); part of make test
#   make soak            the same with SOAK_PERIODS=1000000 (override: make soak SOAK_PERIODS=N)
#   make test-badinput   every tool on unreadable, wrong-type and full outputs, SIGPIPE, SIGINT
#                        (test/cli/test_tools_badinput.sh): part of make test
#   make load            1,000,000 sweeps replayed and published over DDS and LCM to listeners,
#                        inside the private network namespace (test/cli/test_load.sh);
#                        LOAD_SWEEPS=N for another length
#   make test-load-short the same with 20,000 sweeps: part of make test
#
# Included before mk/tools.mk and mk/tests.mk (UNIT_TESTS and TEST_TARGETS are appended here).
# The fuzz build is a recursive make of this Makefile with O=$(FUZZ_O) CC=clang and the
# sanitizers in SAN, so the library and the tool sources are compiled with the fuzz
# instrumentation into their own objects; the rules for the targets themselves are below (they
# use only variables of the top-level Makefile: O, CC, CFLAGS_TOOL, LIB, HOST_OBJ, LDLIBS). DDS is
# left out of the fuzz build (MW_DDS=0: the stub); LCM is in when installed (fuzz_lcmlog).

UNIT_TESTS += test_faults

FUZZ_O ?= build/fuzz
FUZZ_CC ?= clang
FUZZ_SECONDS ?= 60
FUZZ_SMOKE_SECONDS ?= 5
# the instrumented builds on both cores (the runs themselves are timed, one after the other)
FUZZ_JOBS ?= -j2
# -fno-sanitize-recover: an UBSan report aborts, so libFuzzer keeps the input as a crash
FUZZ_SAN := -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all \
    -fno-omit-frame-pointer
FUZZ_LINK := -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all

ifeq ($(origin MW_LCM),command line)
FUZZ_LCM := $(MW_LCM)
else ifeq ($(MIDDLEWARE),0)
FUZZ_LCM := 0
else
FUZZ_LCM := $(shell pkg-config --exists lcm && command -v lcm-gen >/dev/null 2>&1 && echo 1 \
    || echo 0)
endif

FUZZ_TARGETS ?= trace pattern calib gains link tracker store $(if $(filter 1,$(FUZZ_LCM)),lcmlog)
FUZZ_BINS = $(patsubst %,$(FUZZ_O)/fuzz/fuzz_%,$(FUZZ_TARGETS))

# ---- rules of the fuzz binaries: used by the recursive make (O = $(FUZZ_O)) ----
FUZZ_HDR := test/fuzz/fuzz_common.h test/fuzz/fuzz_listen.h $(wildcard include/arrest/*.h) $(wildcard cli/*/*.h sim/*.h)
FUZZ_CFLAGS = $(CFLAGS_TOOL) -Itest/fuzz
FUZZ_LD = $(CC) $(FUZZ_CFLAGS) $(FUZZ_LINK)
# The tools' helper modules (every cli/*/*.c and sim/*.c without a main, but the middleware back
# ends, which mk/middleware.mk compiles with their own flags), as an archive: a target links what
# it uses, and a helper added later needs no change here. Objects: tools.mk's object rules.
FUZZ_CLI_MODS := $(filter-out cli/publish/publish_dds.c cli/publish/publish_lcm.c, \
    $(shell grep -L '^int main' cli/*/*.c sim/*.c))
FUZZ_CLI_LIB := $(O)/fuzz/libarrest-cli.a
$(FUZZ_CLI_LIB): $(patsubst %.c,$(O)/%.o,$(FUZZ_CLI_MODS))
	@mkdir -p $(dir $@)
	rm -f $@
	$(AR) rcs $@ $^

$(O)/fuzz/fuzz_trace: test/fuzz/fuzz_trace.c $(FUZZ_HDR) $(FUZZ_CLI_LIB) $(LIB)
	@mkdir -p $(dir $@)
	$(FUZZ_LD) $< $(FUZZ_CLI_LIB) $(LIB) $(LDLIBS) -o $@

$(O)/fuzz/fuzz_pattern: test/fuzz/fuzz_pattern.c $(FUZZ_HDR) $(FUZZ_CLI_LIB) $(LIB)
	@mkdir -p $(dir $@)
	$(FUZZ_LD) $< $(FUZZ_CLI_LIB) $(LIB) $(LDLIBS) -o $@

# includes cli/replay/replay.c (load_calibration is static there)
$(O)/fuzz/fuzz_calib: test/fuzz/fuzz_calib.c cli/replay/replay.c $(FUZZ_HDR) $(FUZZ_CLI_LIB) $(HOST_OBJ) \
    $(LIB)
	@mkdir -p $(dir $@)
	$(FUZZ_LD) $< $(FUZZ_CLI_LIB) $(HOST_OBJ) $(LIB) $(LDLIBS) -o $@

# includes cli/gains/arrest-gains.c (read_problem is static there)
$(O)/fuzz/fuzz_gains: test/fuzz/fuzz_gains.c cli/gains/arrest-gains.c $(FUZZ_HDR) $(FUZZ_CLI_LIB) \
    $(HOST_OBJ) $(LIB)
	@mkdir -p $(dir $@)
	$(FUZZ_LD) $< $(FUZZ_CLI_LIB) $(HOST_OBJ) $(LIB) $(LDLIBS) -o $@

$(O)/fuzz/fuzz_link: test/fuzz/fuzz_link.c $(FUZZ_HDR) $(LIB)
	@mkdir -p $(dir $@)
	$(FUZZ_LD) $< $(LIB) $(LDLIBS) -o $@

$(O)/fuzz/fuzz_store: test/fuzz/fuzz_store.c $(FUZZ_HDR) $(LIB)
	@mkdir -p $(dir $@)
	$(FUZZ_LD) $< $(LIB) $(LDLIBS) -o $@

$(O)/fuzz/fuzz_tracker: test/fuzz/fuzz_tracker.c $(FUZZ_HDR) $(LIB)
	@mkdir -p $(dir $@)
	$(FUZZ_LD) $< $(LIB) $(LDLIBS) -o $@

# includes cli/publish/listen.c; the LCM back end and its generated types come from mk/middleware.mk's
# rules (MW_LCM=1), the DDS stub likewise (MW_DDS=0)
FUZZ_LCM_OBJ := $(O)/cli/publish/publish_lcm.o $(O)/cli/publish/publish_dds-stub.o \
    $(O)/mw/lcm_arrest_msg_estimate_t.o $(O)/mw/lcm_arrest_msg_sweep_t.o
$(O)/fuzz/fuzz_lcmlog: test/fuzz/fuzz_lcmlog.c cli/publish/listen.c $(FUZZ_HDR) $(FUZZ_LCM_OBJ) \
    $(FUZZ_CLI_LIB) $(LIB)
	@mkdir -p $(dir $@)
	$(FUZZ_LD) $< $(FUZZ_LCM_OBJ) $(FUZZ_CLI_LIB) $(LIB) $(LDLIBS) $$(pkg-config --libs lcm) -o $@

# ---- top-level targets ----
.PHONY: fuzz fuzz-smoke fuzz-known fuzz-build test-faults soak test-badinput load test-load-short

FUZZ_MAKE = $(MAKE) --no-print-directory -f $(firstword $(MAKEFILE_LIST)) O=$(FUZZ_O) \
    CC=$(FUZZ_CC) OPT="-O1 -g" SAN="$(FUZZ_SAN)" MW_DDS=0 MW_LCM=$(FUZZ_LCM) REAL=$(REAL)
FUZZ_RUN = sh test/fuzz/run.sh --bin $(FUZZ_O)/fuzz --work $(FUZZ_O)/work

fuzz-build:
	@command -v $(FUZZ_CC) >/dev/null 2>&1 || { echo "fuzz: needs $(FUZZ_CC) and" \
	    "libclang-rt-14-dev (make deps)"; exit 1; }
	@$(FUZZ_MAKE) $(FUZZ_JOBS) $(FUZZ_BINS)

fuzz: fuzz-build
	@$(FUZZ_RUN) --seconds $(FUZZ_SECONDS) $(FUZZ_TARGETS)

fuzz-smoke: fuzz-build
	@$(FUZZ_RUN) --smoke --seconds $(FUZZ_SMOKE_SECONDS) $(FUZZ_TARGETS)

fuzz-known: fuzz-build
	@$(FUZZ_RUN) --known $(FUZZ_TARGETS)

# The fault tests: the unit-test binary of this variant, at a given length.
SOAK_PERIODS ?= 1000000
test-faults: $(O)/test/test_faults
	ARREST_SOAK_PERIODS=20000 $(O)/test/test_faults

soak: $(O)/test/test_faults
	@echo "soak: $(SOAK_PERIODS) tracker periods (Pragmatic; Optimistic + MPC and Baseline" \
	    "a quarter each)"
	@start=$$(date +%s); ARREST_SOAK_PERIODS=$(SOAK_PERIODS) $(O)/test/test_faults && \
	    echo "soak: passed in $$(($$(date +%s) - start)) s"

test-badinput: tools gains-tool $(O)/rec/record_feed
	@sh test/cli/test_tools_badinput.sh $(O)/bin $(HOSTBIN)/arrest-gains

LOAD_SWEEPS ?= 1000000
load: tools
	@LOAD_SWEEPS=$(LOAD_SWEEPS) sh test/cli/netns.sh sh test/cli/test_load.sh $(O)/bin

test-load-short: tools
	@LOAD_SWEEPS=20000 sh test/cli/netns.sh sh test/cli/test_load.sh $(O)/bin

TEST_TARGETS += fuzz-smoke test-faults test-badinput test-load-short

# The fault tests of reported, unfixed bugs (test_faults.c, FAULTS_KNOWN_BUGS): expected to fail
# until fixed; not part of make test.
.PHONY: test-faults-known
$(O)/test/test_faults-known: test/test_faults.c test/testutil.h $(LIB) $(HOST_OBJ)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -DFAULTS_KNOWN_BUGS -Itest $< $(HOST_OBJ) $(LIB) -lcmocka -lm -o $@

test-faults-known: $(O)/test/test_faults-known
	-ARREST_SOAK_PERIODS=2000 $(O)/test/test_faults-known
