# mk/install.mk: MCAP recordings (their end-to-end test), make install / uninstall with man pages,
# the float/double ABI guard and the command-line conventions of every tool (docs/install.md,
# docs/mcap.md).

# ---- make install / uninstall ----
#   make install PREFIX=/usr/local [DESTDIR=...]   everything below; make install-lib: only the
#   library, headers and arrest.pc. Each install writes PREFIX/share/arrest/MANIFEST, the list of
#   its files; make uninstall PREFIX=... removes exactly those (scripts/install.sh).
#
#   bin/                      every tool of `make tools` and arrest-gains
#   lib/libarrest.a, lib/pkgconfig/arrest.pc (Cflags carry -DARREST_USE_DOUBLE of a double build)
#   include/arrest/*.h
#   share/man/man1/*.1        generated from each tool's --help by help2man
#   share/arrest/msg/         the IDL and LCM message definitions outside clients need
#   share/arrest/ros2/arrest_msgs/   the ROS 2 interface package (colcon build it in a workspace)

ARREST_VERSION_STR := $(shell sed -n 's/^\#define ARREST_VERSION "\(.*\)"/\1/p' include/arrest/types.h)
INSTALL_ROOT = $(DESTDIR)$(PREFIX)
INSTALL_TOOLS = $(sort $(TOOLS) $(EMU_BIN) $(REC_BIN) $(SYNTH_BIN)) $(GAINS_TOOL)
INSTALL_HEADERS = $(filter-out include/arrest/dare.h,$(wildcard include/arrest/*.h))
MAN_DIR = $(O)/man
MAN_PAGES = $(patsubst %,$(MAN_DIR)/%.1,$(notdir $(INSTALL_TOOLS)))
INSTALL_SH := sh scripts/install.sh

# the NAME line of each man page
MANDESC_arrest-replay := replay an RSSI trace through the ARREST estimator and controller
MANDESC_arrest-listen := receive what arrest-replay publishes over DDS or LCM and print it
MANDESC_arrest-synth := write a synthetic ARREST RSSI trace from a seedable channel model
MANDESC_arrest-emulate := closed-loop Leader/TrackBot emulation of the ARREST paper
MANDESC_arrest-record := record an RSSI trace from the radio MCU's framed serial stream
MANDESC_arrest-sizes := print the size of every libarrest state struct of this build
MANDESC_arrest-radio-host := the controller end of the ARREST serial link, on a host
MANDESC_arrest-gains := solve the LQG design's Riccati equations and print the gains
MANDESC_arrest-pattern := learn the antenna's gain pattern from calibration spins

define MAN_RECIPE
	@mkdir -p $(dir $@)
	@command -v help2man >/dev/null || { echo "man pages: help2man missing (make deps)"; exit 1; }
	help2man --no-info --no-discard-stderr --version-string=$(ARREST_VERSION_STR) \
	    --name="$(or $(MANDESC_$(notdir $(basename $@))),a libarrest tool)" --output=$@.tmp $<
	@mv $@.tmp $@
endef
$(MAN_DIR)/%.1: $(BIN)/%
	$(MAN_RECIPE)
$(MAN_DIR)/arrest-gains.1: $(GAINS_TOOL)
	$(MAN_RECIPE)

$(O)/arrest.pc: arrest.pc.in
	@mkdir -p $(dir $@)
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@CFLAGS@|$(REALDEF)|' $< > $@

.PHONY: man install install-lib uninstall test-install
man: $(MAN_PAGES)
# arrest.pc depends on PREFIX: always remade
$(O)/arrest.pc: FORCE
FORCE:

INSTALL_LIB_FILES = \
	$(INSTALL_SH) put $(INSTALL_ROOT) 644 lib $(LIB) && \
	$(INSTALL_SH) put $(INSTALL_ROOT) 644 lib/pkgconfig $(O)/arrest.pc && \
	$(INSTALL_SH) put $(INSTALL_ROOT) 644 include/arrest $(INSTALL_HEADERS)

install-lib: $(LIB) $(O)/arrest.pc
	@$(INSTALL_SH) begin $(INSTALL_ROOT) && $(INSTALL_LIB_FILES) && $(INSTALL_SH) end $(INSTALL_ROOT)

install: $(LIB) $(O)/arrest.pc tools $(GAINS_TOOL) man
	@$(INSTALL_SH) begin $(INSTALL_ROOT) && $(INSTALL_LIB_FILES) && \
	$(INSTALL_SH) put $(INSTALL_ROOT) 755 bin $(INSTALL_TOOLS) && \
	$(INSTALL_SH) put $(INSTALL_ROOT) 644 share/man/man1 $(MAN_PAGES) && \
	$(INSTALL_SH) tree $(INSTALL_ROOT) msg share/arrest/msg && \
	$(INSTALL_SH) tree $(INSTALL_ROOT) ros2/arrest_msgs share/arrest/ros2/arrest_msgs && \
	$(INSTALL_SH) end $(INSTALL_ROOT)

uninstall:
	@$(INSTALL_SH) uninstall $(INSTALL_ROOT)

# install into a scratch prefix beside files that are not ours, build and run an outside consumer
# with pkg-config, check the man pages, uninstall: only the files that were not ours remain
test-install:
	@sh test/cli/test_install.sh "$(MAKE)" $(O)

TEST_TARGETS += test-install

# the project venv of scripts/install-deps.sh (the `mcap` reader)
VENV_PY ?= build/venv/bin/python

.PHONY: test-mcap
# arrest-replay/arrest-listen --mcap read back by the official reader (test/cli/test_mcap.sh runs
# itself inside a private network namespace)
test-mcap: tools
	@PY=$(VENV_PY) sh test/cli/test_mcap.sh $(BIN)

TEST_TARGETS += test-mcap

.PHONY: test-abi
# a double program against the float library (and the reverse) must fail to link, naming the cause
ABI_DOUBLE_O := build/double
test-abi: $(LIB)
	@$(MAKE) --no-print-directory O=$(ABI_DOUBLE_O) REAL=double lib >/dev/null
	@CC="$(CC)" sh test/cli/test_abi.sh $(LIB) $(ABI_DOUBLE_O)/libarrest.a include $(GEN)

TEST_TARGETS += test-abi

.PHONY: test-conventions
# --help/--version/unknown options of every tool, closed pipes (141), SIGTERM/SIGINT (143/130),
# "-" for standard input (test/cli/test_conventions.sh runs itself in a private namespace)
test-conventions: tools $(GAINS_TOOL)
	@sh test/cli/test_conventions.sh $(BIN) $(GAINS_TOOL)

TEST_TARGETS += test-conventions
