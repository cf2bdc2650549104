# arrest.mk: the one list of libarrest's sources. Included by the top-level Makefile and by the
# ports (RIOT external module; mbed's CMake reads the same list through
# `make -s -f arrest.mk arrest-print-src`).
#
#   ARREST_DIR       directory of this file (set automatically)
#   ARREST_SRC       portable library sources: firmware and host
#   ARREST_HOST_SRC  host-only sources (Riccati solver): never linked into firmware images
#   ARREST_INC       include directory

ARREST_DIR := $(patsubst %/,%,$(dir $(lastword $(MAKEFILE_LIST))))

ARREST_SRC_NAMES := types sweep pattern distance aoa speed lqg gains tracker frames rng \
    hdlc link proto scan ranging move
ARREST_SRC := $(patsubst %,$(ARREST_DIR)/src/%.c,$(ARREST_SRC_NAMES))
ARREST_HOST_SRC := $(ARREST_DIR)/src/dare.c
ARREST_INC := $(ARREST_DIR)/include

# Not the default goal of a makefile that includes this one first.
.PHONY: arrest-print-src
ifeq ($(.DEFAULT_GOAL),)
arrest-print-src:
	@echo $(ARREST_SRC)
.DEFAULT_GOAL :=
else
arrest-print-src:
	@echo $(ARREST_SRC)
endif
