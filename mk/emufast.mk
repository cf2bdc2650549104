# mk/emufast.mk: arrest-emulate's screened approximations (sim/emu_fastmath.h) and its
# concurrent-scan stages (sim/emu_scan.h).
#
#   UNIT_TESTS += test_emu_fastmath   their error bounds against libm, and the screened bins
#                                     against libm's (test/test_emu_fastmath.c, ~2 s)
#   UNIT_TESTS += test_emu_scan       the stages, AVX2 and portable, against the per-bin
#                                     computation (test/test_emu_scan.c, ~2 s)
#
# Included before mk/tests.mk (it appends to UNIT_TESTS).

UNIT_TESTS += test_emu_fastmath test_emu_scan
TEST_EXTRA_test_emu_fastmath := sim/synth_rng.c sim/synth_pattern.c
$(O)/test/test_emu_fastmath: sim/emu_fastmath.h sim/synth_pattern.h sim/synth_rng.h
TEST_EXTRA_test_emu_scan := sim/emu_scan.c sim/synth_rng.c sim/synth_pattern.c
$(O)/test/test_emu_scan: sim/emu_scan.h sim/emu_fastmath.h sim/synth_pattern.h sim/synth_rng.h
