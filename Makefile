# libarrest top-level Makefile.
#
#   make                 build/libarrest.a and the host tools (float build)
#   make test            install missing Debian packages, then every test: float, double, clang,
#                        ASan+UBSan builds, symbol checks, end-to-end tool tests
#   make demo            install missing packages, build, run the main job on a shipped trace
#   make install PREFIX=/usr/local   library, headers, arrest.pc, tools, man pages, msg/ and
#                        ros2/arrest_msgs/ under share/arrest/ (mk/install.mk); make uninstall
#
# Variables: O (output directory, default build), REAL (float|double), CC, GAINS_DESIGN
# (emulation|prototype: which shipped design the library's default gains carry).

O ?= build
REAL ?= float
PREFIX ?= /usr/local
GAINS_DESIGN ?= emulation
# Debian's python3 (numpy/scipy come from apt, not from a pyenv or venv on PATH)
PYTHON ?= /usr/bin/python3

include arrest.mk

# Generated files and the host gains tool are shared by every variant.
GEN := build/gen
HOSTBIN := build/host

STRICT := -std=c99 -pedantic -Wall -Wextra -Werror -Wconversion -Wshadow -Wdouble-promotion
OPT ?= -O2 -g
ifeq ($(REAL),double)
REALDEF := -DARREST_USE_DOUBLE
else
REALDEF :=
endif
# Which committed gain table src/cast/gains.c compiles in (src/cast/gains_<design>.h).
ifeq ($(GAINS_DESIGN),prototype)
GAINSDEF := -DARREST_GAINS_PROTOTYPE
else
GAINSDEF :=
endif
SAN ?=
CFLAGS_LIB := $(STRICT) $(OPT) $(REALDEF) $(GAINSDEF) $(SAN) -I$(ARREST_INC) $(EXTRA_CFLAGS)
# Tools and tests: C99 + POSIX, same warnings minus -pedantic's objections to POSIX headers.
CFLAGS_TOOL := -std=c99 -D_POSIX_C_SOURCE=200809L -Wall -Wextra -Werror -Wshadow $(OPT) $(REALDEF) \
    $(SAN) -I$(ARREST_INC) -I$(GEN) -Icli/common -Icli/publish -Isim $(EXTRA_CFLAGS)
LDLIBS := -lm

LIB := $(O)/libarrest.a
LIB_OBJ := $(patsubst $(ARREST_DIR)/src/%.c,$(O)/obj/%.o,$(ARREST_SRC))
HOST_OBJ := $(patsubst $(ARREST_DIR)/src/%.c,$(O)/obj/%.o,$(ARREST_HOST_SRC))

.PHONY: all lib tools test unit deps install clean check-symbols variants
all: lib tools

lib: $(LIB)

$(O)/obj/%.o: src/%.c $(wildcard include/arrest/*.h) $(wildcard src/*/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_LIB) -c $< -o $@

$(LIB): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@
	$(AR) rcs $@ $^

deps:
	@scripts/install-deps.sh

# Each fragment owns one area; unit-test lists (UNIT_TESTS) must be complete before tests.mk.
include mk/gains.mk
include mk/synth.mk
include mk/emulate.mk
include mk/sil.mk
include mk/silriot.mk
include mk/firmware.mk
include mk/middleware.mk
include mk/record.mk
include mk/fuzz.mk
include mk/motion.mk
include mk/netsec.mk
include mk/tools.mk
include mk/pattern.mk
include mk/ports.mk
include mk/bench.mk
include mk/dds.mk
include mk/perf.mk
include mk/follow.mk
include mk/linkdelay.mk
include mk/recscan.mk
include mk/install.mk
include mk/opts.mk
include mk/emufast.mk
include mk/replay.mk
include mk/tests.mk
include mk/help.mk

clean:
	rm -rf build
