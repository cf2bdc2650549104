# RIOT external module "arrest": libarrest itself, compiled by RIOT's build system.
#
# The source lists come from the repository's arrest.mk (one list per layer), the lists every
# build uses; nothing is repeated here. ARREST_RIOT_LAYERS picks the layers an application runs
# (default: all of the portable library; the linker drops what is not referenced). The sources
# stay in src/<layer>/: vpath finds them, and RIOT's Makefile.base puts the objects under
# $(BINDIR)/arrest/ (never into the source tree). No host code (src/host/) is ever compiled.

ARREST_ROOT := $(abspath $(CURDIR)/../../../..)
include $(ARREST_ROOT)/arrest.mk

ARREST_RIOT_LAYERS ?= CORE CANE CAST FW
ARREST_RIOT_SRC := $(foreach l,$(ARREST_RIOT_LAYERS),$(ARREST_$(l)_SRC))
SRC := $(notdir $(ARREST_RIOT_SRC))
vpath %.c $(sort $(dir $(ARREST_RIOT_SRC)))

include $(RIOTBASE)/Makefile.base

# arrest.mk defines a helper target (arrest-print-src) before Makefile.base defines "all":
# RIOT builds each module with a plain "make -C <dir>", so name the default goal explicitly.
.DEFAULT_GOAL := all
