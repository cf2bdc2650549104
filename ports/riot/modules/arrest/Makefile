# RIOT external module "arrest": libarrest itself, compiled by RIOT's build system.
#
# The source list comes from the repository's arrest.mk (ARREST_SRC), the one list every build
# uses; nothing is repeated here. The sources stay in src/: vpath finds them, and RIOT's
# Makefile.base puts the objects under $(BINDIR)/arrest/ (never into the source tree).

ARREST_ROOT := $(abspath $(CURDIR)/../../../..)
include $(ARREST_ROOT)/arrest.mk

SRC := $(notdir $(ARREST_SRC))
vpath %.c $(ARREST_DIR)/src

include $(RIOTBASE)/Makefile.base

# arrest.mk defines a helper target (arrest-print-src) before Makefile.base defines "all":
# RIOT builds each module with a plain "make -C <dir>", so name the default goal explicitly.
.DEFAULT_GOAL := all
