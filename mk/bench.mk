# mk/bench.mk: benchmarks (issue 8). Never part of make test; numbers go to docs/performance.md.
#
#   make bench          all of the below, printed with the machine's description
#   make bench-host     estimator throughput on this machine (fast path vs reference, medians)
#   make bench-target   instructions per decision period on a Cortex-M3 (QEMU -icount)
#   make bench-replay   arrest-replay end to end on a generated trace of BENCH_SWEEPS sweeps
BENCH_RUNS ?= 5
BENCH_SWEEPS ?= 100000
BENCH_O := $(O)/bench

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

.PHONY: bench bench-host bench-target bench-replay bench-machine
bench-machine:
	@echo "== machine: $$(uname -srm); $$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $$(nproc) cores; load $$(cut -d' ' -f1-3 /proc/loadavg)"

bench-host: $(BENCH_O)/bench_host
	@$< $(BENCH_RUNS)

bench-target: $(BENCH_ELF)
	@timeout $(QEMU_TIMEOUT) $(QEMU) $(QEMU_FLAGS) -kernel $(BENCH_ELF)

bench-replay: tools
	@if [ ! -s $(BENCH_O)/replay-$(BENCH_SWEEPS).csv ]; then mkdir -p $(BENCH_O); \
	    echo "bench-replay: generating $(BENCH_SWEEPS) sweeps (arrest-synth, open environment)"; \
	    $(BIN)/arrest-synth --env open --sweeps $(BENCH_SWEEPS) --seed 7 > $(BENCH_O)/replay-$(BENCH_SWEEPS).csv; fi
	@rows=$$(wc -l < $(BENCH_O)/replay-$(BENCH_SWEEPS).csv); \
	for i in $$(seq $(BENCH_RUNS)); do \
	    s=$$(date +%s%N); $(BIN)/arrest-replay --eta 2 --pref -40 $(BENCH_O)/replay-$(BENCH_SWEEPS).csv > /dev/null; \
	    e=$$(date +%s%N); echo $$(( (e - s) / 1000000 )); done | sort -n | \
	awk -v n=$(BENCH_SWEEPS) -v rows=$$rows '{ t[NR] = $$1 } END { m = t[int((NR + 1) / 2)]; \
	    printf "bench-replay: %d sweeps, %d rows: median %d ms over %d runs = %.0f sweeps/s, %.2f M rows/s\n", \
	    n, rows, m, NR, n / (m / 1000.0), rows / (m / 1000.0) / 1e6 }'

bench: bench-machine bench-host bench-target bench-replay
