# arrest.mk: libarrest's source lists, one per layer. Included by the top-level Makefile and by
# the ports (RIOT external module; mbed's CMake reads them through
# `make -s -f arrest.mk arrest-print-src` or `arrest-print-fw-src`).
#
#   ARREST_DIR        directory of this file (set automatically)
#   ARREST_CORE_SRC   src/core: types, error strings, rng (libc/libm only)
#   ARREST_CANE_SRC   src/cane: sweep, pattern, distance, angle of arrival (uses core)
#   ARREST_CAST_SRC   src/cast: speed, LQG, compiled-in gains, tracker (uses core, cane)
#   ARREST_FW_SRC     src/firmware: HDLC, link, protocol, frames, scan, ranging, cycle
#                     (uses core, cane, cast and the platform callbacks)
#   ARREST_HOST_SRC   src/host: the offline Riccati solver (uses core); never in a firmware image
#   ARREST_SRC        the portable library: core + cane + cast + firmware
#   ARREST_INC        include directory
#
# A firmware image that runs no estimator (the RIOT radio and beacon applications) needs only
# ARREST_CORE_SRC and ARREST_FW_SRC's link modules; the linker drops what is not referenced.

ARREST_DIR := $(patsubst %/,%,$(dir $(lastword $(MAKEFILE_LIST))))

ARREST_CORE_NAMES := types strerror rng
ARREST_CANE_NAMES := sweep sweep_stats pattern pattern_load distance calib aoa aoa_once aoa_ref aoa_fast aoa_sse2 aoa_avx2 motion motion_timing
ARREST_CAST_NAMES := speed lqg lqg_model gains tracker paper follow observe
ARREST_FW_NAMES := frames hdlc link proto clock antenna scan ranging move cycle store
ARREST_HOST_NAMES := dare_mat dare_eig dare_check dare_solve dare_design

ARREST_CORE_SRC := $(patsubst %,$(ARREST_DIR)/src/core/%.c,$(ARREST_CORE_NAMES))
ARREST_CANE_SRC := $(patsubst %,$(ARREST_DIR)/src/cane/%.c,$(ARREST_CANE_NAMES))
ARREST_CAST_SRC := $(patsubst %,$(ARREST_DIR)/src/cast/%.c,$(ARREST_CAST_NAMES))
ARREST_FW_SRC := $(patsubst %,$(ARREST_DIR)/src/firmware/%.c,$(ARREST_FW_NAMES))
ARREST_HOST_SRC := $(patsubst %,$(ARREST_DIR)/src/host/%.c,$(ARREST_HOST_NAMES))
ARREST_SRC := $(ARREST_CORE_SRC) $(ARREST_CANE_SRC) $(ARREST_CAST_SRC) $(ARREST_FW_SRC)
ARREST_INC := $(ARREST_DIR)/include

# Not the default goal of a makefile that includes this one first.
.PHONY: arrest-print-src arrest-print-fw-src
ifeq ($(.DEFAULT_GOAL),)
arrest-print-src:
	@echo $(ARREST_SRC)
arrest-print-fw-src:
	@echo $(ARREST_CORE_SRC) $(ARREST_FW_SRC)
.DEFAULT_GOAL :=
else
arrest-print-src:
	@echo $(ARREST_SRC)
arrest-print-fw-src:
	@echo $(ARREST_CORE_SRC) $(ARREST_FW_SRC)
endif
