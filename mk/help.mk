# mk/help.mk: `make help`, the targets in groups with one line each. test/check_help.sh checks
# that every .PHONY target of the Makefile and mk/*.mk is listed here (part of make test).

.PHONY: help
help:
	@printf '%s\n' \
	'Build' \
	'  all (default)        build/libarrest.a and the host tools in build/bin/' \
	'  lib                  the library only' \
	'  tools                the host tools (arrest-replay, -listen, -synth, -emulate, -record, ...)' \
	'  gains-tool           the offline Riccati tool build/host/arrest-gains' \
	'  gains-tables         rewrite the committed gain tables src/cast/gains_<design>.h' \
	'  traces               regenerate the shipped synthetic traces (traces/)' \
	'  expected             regenerate test/expected/ from this build (review the diff)' \
	'  sizes                sizeof of every state struct of this build' \
	'  install, uninstall   PREFIX=/usr/local: library, headers, arrest.pc, tools, man pages,' \
	'                       msg/ and ros2/ under share/arrest (docs/install.md); uninstall: exactly that' \
	'  install-lib          the library, headers and arrest.pc only' \
	'  man                  the tools'"'"' man pages from their --help (help2man) in build/man/' \
	'  deps                 install the Debian packages the project needs' \
	'  clean                remove build/' \
	'Test' \
	'  test                 everything below that runs in CI (the README'"'"'s test command)' \
	'  variants             unit tests in every build variant (gcc, double, clang, ASan+UBSan, no SIMD)' \
	'  unit                 the cmocka unit tests of this variant' \
	'  check-symbols        the library references no heap, stdio, exit or assert' \
	'  check-install        install into a scratch prefix and build a consumer with pkg-config' \
	'  check-layers         every include points to its own or a lower layer' \
	'  check-funcsize       function length limits (src/, sim/: 120 lines; cli/: 150)' \
	'  check-help           every make target is listed by make help' \
	'  check-gains-tables   the committed gain tables are what arrest-gains writes' \
	'  check-hdlc-vectors   the committed HDLC vectors are what their generator writes' \
	'  test-cli, test-traces, test-csv-parse, test-replay-double   arrest-replay end to end' \
	'  test-trace-parse     trace reader: fast path against general path, strtod' \
	'  test-gains, test-synth, test-emulate, test-record, test-pattern   each tool end to end' \
	'  test-publish, test-publish-nomw, test-ros2, test-fastdds, test-security, test-lcm-hostile' \
	'                       publishing, in a private network namespace' \
	'  test-mcap            --mcap recordings read back by the official mcap reader (docs/mcap.md)' \
	'  test-install, test-abi, test-conventions   install/uninstall with a pkg-config consumer;' \
	'                       float/double link-time guard; --help/--version, pipes, signals, stdin' \
	'  test-writers         every writer'"'"'s output is read back by arrest-replay' \
	'  test-badinput, test-faults, test-faults-known, fuzz-smoke, fuzz-known, test-load-short' \
	'                       reliability (docs/reliability.md)' \
	'  test-reproduce-shard the study grid in shards merges to the same result' \
	'  test-emulate-link    arrest-emulate --link-loss: reception-time binning holds, arrival degrades' \
	'  test-record-scan     arrest-record --scan: rows within 1 bin of the antenna when heard' \
	'  test-avx512-emulated the AVX-512 kernels and arrest-replay on an emulated AVX-512 processor' \
	'                       (Bochs; scripts/avx512-emulated.sh)' \
	'  cross, test-target   Cortex-M3 cross build with its budget; known answers under QEMU' \
	'  test-target-O0       the same known answers from an unoptimised (debug) build' \
	'  test-ports-host      the ports'"'"' host-side tools' \
	'  sil, test-sil-faults the controller'"'"'s logic in the loop with a simulated radio MCU and the' \
	'                       emulator'"'"'s world (docs/firmware.md); its fault tests' \
	'  test-record-config   arrest-record --config get|set against a simulated MCU on a pty' \
	'  sil-riot             (RIOTBASE=...) the controller'"'"'s logic in real time against the RIOT' \
	'                       native radio and beacon over socket_zep, in a private namespace' \
	'Long runs (not in make test)' \
	'  fuzz, fuzz-long, fuzz-build   libFuzzer targets (docs/reliability.md)' \
	'  soak, load           long fault and load runs' \
	'  reproduce            the emulation studies: rewrites docs/reproduction.md and docs/figures/' \
	'Benchmarks (docs/performance.md)' \
	'  bench                every benchmark below, with the machine line' \
	'  bench-host, bench-replay, bench-publish   host estimator, replay end to end, publishing' \
	'  bench-target, bench-footprint             Cortex-M3 instructions per period; flash, RAM, stack' \
	'  bench-target-profile                      the same by function, one case (BENCH_PROFILE_CASE)' \
	'  bench-emulate, bench-reproduce            emulated periods/s per core; make reproduce timed' \
	'  bench-pattern        arrest-pattern on 100 revolutions (BENCH_PATTERN_REVS)' \
	'  bench-machine        the machine line alone' \
	'  bench-avx512-emulated instructions per estimate of every path, AVX-512 included, on an' \
	'                       emulated AVX-512 processor (Bochs; not in make bench)' \
	'Ports (need RIOTBASE / MBED_OS_PATH, see ports/README.md)' \
	'  riot-apps, riot-native-demo, mbed-controller' \
	'Docs' \
	'  demo                 the README'"'"'s first quick-start command' \
	'  help                 this list'
