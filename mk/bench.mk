# mk/bench.mk: benchmarks. Never part of make test; numbers go to docs/performance.md.
#
#   make bench          all of the below, printed with the machine's description
#   make bench-host     estimator throughput on this machine: every SIMD path of the fast path
#                       against the reference and the numpy batched-FFT peer (bench/), medians
#   make bench-target   instructions per decision period on a Cortex-M3 (QEMU -icount)
#   make bench-target-profile  the same by function for one case (BENCH_PROFILE_CASE, 0-based;
#                       default the worst), from QEMU's instruction trace (bench/target_profile.sh)
#   make bench-replay   arrest-replay end to end on a generated trace of BENCH_SWEEPS sweeps,
#                       against the previous version (BENCH_BASE_REV) timed alternately
#   make bench-publish  estimates/s published over DDS (reliable) and LCM to one arrest-listen,
#                       inside a private network namespace, against the replay without publishing
#                       (bench/bench_publish.sh; BENCH_PUB_SWEEPS, BENCH_PUB_BEACON_HZ,
#                       BENCH_PUB_DEPTHS, BENCH_PUB_LCM, BENCH_PUB_DOMAIN, BENCH_PUB_ROBOT)
#   make bench-emulate  arrest-emulate's periods per second of CPU on four workloads, against the
#                       previous version (BENCH_EMU_BASE_REV) timed alternately; -j 2 against -j 1
#   make bench-reproduce  the wall time of make reproduce's whole study (report and figures into
#                       the bench folder, compared with the committed ones)
#   make bench-footprint  Cortex-M3 flash of the estimator (CANE+CAST) and of the whole library,
#                       RAM per tracker, worst-case stack of arrest_tracker_step, heap
#                       (bench/footprint.sh; FP_STRICT=1 fails when a target is missed)
BENCH_RUNS ?= 5
BENCH_SWEEPS ?= 100000
BENCH_O := $(O)/bench
BENCH_PUB_SWEEPS ?= 100000
BENCH_PUB_BEACON_HZ ?= 4
BENCH_PUB_DEPTHS ?= 0 10
BENCH_PUB_LCM ?= 1
BENCH_PUB_DOMAIN ?= 0
BENCH_PUB_ROBOT ?= 3
# the estimator's modules (what they need is added by symbol closure) and the firmware ones
FP_SEED ?= sweep pattern distance aoa aoa_fast motion speed lqg gains tracker observe
FP_FIRMWARE ?= hdlc link proto scan ranging move platform
FP_TEXT_TARGET ?= 16384
FP_RAM_TARGET ?= 2048
FP_STACK_TARGET ?= 1024
FP_STRICT ?= 0

$(BENCH_O)/bench_host: bench/bench_host.c $(LIB)
	@mkdir -p $(dir $@)
	$(CC) -std=c99 -D_POSIX_C_SOURCE=200809L -O2 $(REALDEF) -I$(ARREST_INC) -I$(GEN) $< $(LIB) -lm -o $@

BENCH_ELF := $(CROSS_O)/bench/target_bench.elf
$(BENCH_ELF): bench/target_bench.c test/target/startup.c $(TARGET_LD) $(CROSS_LIB)
	@mkdir -p $(dir $@)
	$(CROSS_CC) -std=c99 -Wall -Wextra $(CROSS_ARCH) -O2 -ffunction-sections -fdata-sections $(REALDEF) \
	    -I$(ARREST_INC) -I$(GEN) bench/target_bench.c test/target/startup.c $(CROSS_LIB) -lm \
	    -nostartfiles -T $(TARGET_LD) --specs=nano.specs --specs=rdimon.specs -u _printf_float \
	    -Wl,--gc-sections -o $@

$(BENCH_O)/linestamp: bench/linestamp.c
	@mkdir -p $(dir $@)
	$(CC) -std=c99 -D_POSIX_C_SOURCE=200809L -O2 -Wall -Wextra $< -o $@

.PHONY: bench bench-host bench-target bench-target-profile bench-replay bench-machine
.PHONY: bench-publish bench-footprint bench-emulate bench-reproduce
bench-machine:
	@sh bench/machine.sh

bench-host: bench-machine $(BENCH_O)/bench_host
	@sh bench/machine.sh run $(BENCH_O)/bench_host $(BENCH_RUNS) "$(PYTHON) bench/aoa_numpy_peer.py" \
	    $(BENCH_O)

# bench_host on an emulated AVX-512 processor (Bochs; scripts/avx512-emulated.sh): instructions
# per estimate of every path, AVX-512 included, by the emulator's instruction clock (not in
# `make bench`: about 5 minutes, and a count, not a rate of this machine)
.PHONY: bench-avx512-emulated
bench-avx512-emulated: $(BENCH_O)/bench_host
	@sh scripts/avx512-emulated.sh count $(O) $(O)/avx512-count

bench-target: bench-machine $(BENCH_ELF)
	@timeout $(QEMU_TIMEOUT) $(QEMU) $(QEMU_FLAGS) -kernel $(BENCH_ELF)

BENCH_PROFILE_CASE ?= 9
bench-target-profile: bench-machine $(CROSS_LIB)
	@CROSS_CC="$(CROSS_CC)" NM="$(CROSS_NM)" QEMU="$(QEMU)" QEMU_FLAGS="$(QEMU_FLAGS)" \
	    PYTHON="$(PYTHON)" CROSS_FLAGS="-std=c99 -Wall -Wextra $(CROSS_ARCH) -O2 \
	    -ffunction-sections -fdata-sections $(REALDEF) -I$(ARREST_INC) -I$(GEN) \
	    bench/target_bench.c test/target/startup.c $(CROSS_LIB) -lm -nostartfiles -T $(TARGET_LD) \
	    --specs=nano.specs --specs=rdimon.specs -u _printf_float -Wl,--gc-sections" \
	    sh bench/target_profile.sh $(BENCH_PROFILE_CASE) $(CROSS_O)/bench

# the previous version timed alternately by bench-replay (a git revision; "" = none)
BENCH_BASE_REV ?= 6c02819
bench-replay: bench-machine tools
	@sh bench/machine.sh run sh bench/bench_replay.sh $(BIN) $(BENCH_O) $(BENCH_SWEEPS) $(BENCH_RUNS) \
	    "$(BENCH_BASE_REV)"

# the previous emulator timed alternately by bench-emulate ("" = none)
BENCH_EMU_BASE_REV ?= c0ce02b
bench-emulate: bench-machine $(EMU_BIN)
	@sh bench/machine.sh run $(PYTHON) bench/bench_emulate.py $(EMU_BIN) $(BENCH_RUNS) \
	    "$$(if [ -n '$(BENCH_EMU_BASE_REV)' ]; then BENCH_PREFIX=bench-emulate sh bench/base_tool.sh \
	    $(BENCH_O) '$(BENCH_EMU_BASE_REV)' arrest-emulate; fi)"

bench-reproduce: bench-machine $(EMU_BIN)
	@sh bench/machine.sh run sh bench/bench_reproduce.sh $(EMU_BIN) $(BENCH_O)/reproduce $(JOBS) \
	    $(PYTHON)

# Every DDS/LCM process runs inside one private network namespace (the script re-executes
# itself through test/cli/netns.sh): never on the machine's network.
bench-publish: bench-machine tools $(BENCH_O)/linestamp
	@BENCH_RUNS=$(BENCH_RUNS) BENCH_PUB_SWEEPS=$(BENCH_PUB_SWEEPS) \
	    BENCH_PUB_BEACON_HZ=$(BENCH_PUB_BEACON_HZ) BENCH_PUB_DEPTHS="$(BENCH_PUB_DEPTHS)" \
	    BENCH_PUB_LCM=$(BENCH_PUB_LCM) BENCH_PUB_DOMAIN=$(BENCH_PUB_DOMAIN) \
	    BENCH_PUB_ROBOT=$(BENCH_PUB_ROBOT) \
	    sh bench/bench_publish.sh $(BIN) $(BENCH_O) $(BENCH_O)/linestamp

# Compiles the library again into $(BENCH_O)/footprint with the flags of `make cross`, adding
# -fstack-usage -fcallgraph-info=su, and checks that the code is the same as `make cross`'s.
bench-footprint: bench-machine $(GAINS_TABLES) $(LIB) $(CROSS_LIB)
	@CROSS_CC="$(CROSS_CC)" FP_CFLAGS="$(CROSS_CFLAGS)" FP_LDARCH="$(CROSS_ARCH)" \
	    FP_CROSS_OBJDIR="$(CROSS_O)/obj" \
	    FP_SRCDIR="$(ARREST_DIR)/src" FP_MODULES="$(ARREST_CORE_NAMES) $(ARREST_CANE_NAMES) $(ARREST_CAST_NAMES) $(ARREST_FW_NAMES)" FP_SEED="$(FP_SEED)" \
	    FP_FIRMWARE="$(FP_FIRMWARE)" FP_HOST_LIB="$(LIB)" FP_TEXT_TARGET=$(FP_TEXT_TARGET) \
	    FP_RAM_TARGET=$(FP_RAM_TARGET) FP_STACK_TARGET=$(FP_STACK_TARGET) FP_STRICT=$(FP_STRICT) \
	    sh bench/footprint.sh $(BENCH_O)/footprint

bench: bench-machine bench-host bench-target bench-replay bench-emulate bench-reproduce bench-publish \
    bench-footprint
