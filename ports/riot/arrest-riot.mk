# ports/riot/arrest-riot.mk: what the beacon and radio applications share. Each application
# Makefile sets APPLICATION, includes this file, then $(RIOTBASE)/Makefile.include.
#
# Variables (make command line or environment):
#   RIOTBASE        a RIOT checkout (required; kept outside this repository)
#   BOARD           openmote-cc2538 (default), openmote-b, native (native32/native64)
#   TRACKBOT_ADDR   the TrackBot's 802.15.4 short address (default 54:42): the radio application
#                   takes it, the beacon application sends to it
#   RANGEMOTE_ADDR  the Leader's RangeMote short address (default 52:4d), the TDoA exchange peer
#   LEADER_ADDR     the Leader's beacon short address (default 4c:45): the beacon sets it, the radio
#                   application accepts beacons from it only
#   BINDIRBASE      build directory (default <repo>/build/riot/<application>: the repository's
#                   ignored build/ tree, never next to the sources)

ARREST_ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))/../..)

ifeq (,$(RIOTBASE))
  $(error RIOTBASE is not set: give the path of a RIOT checkout, e.g. make RIOTBASE=$$HOME/RIOT)
endif
ifeq (,$(wildcard $(RIOTBASE)/Makefile.include))
  $(error RIOTBASE=$(RIOTBASE) is not a RIOT checkout (no Makefile.include))
endif

BOARD ?= openmote-cc2538
BINDIRBASE ?= $(ARREST_ROOT)/build/riot/$(APPLICATION)

EXTERNAL_MODULE_DIRS += $(ARREST_ROOT)/ports/riot/modules
USEMODULE += arrest
USEMODULE += arrest_riot

# The 802.15.4 interface, raw link layer only (no 6LoWPAN, no IPv6).
USEMODULE += netdev_default
USEMODULE += auto_init_gnrc_netif
USEMODULE += gnrc_netif_single

ifneq (,$(filter native native32 native64,$(BOARD)))
  # native: a ZEP socket stands in for the radio (dist/tools/zep_dispatch forwards the frames
  # between instances); the hello lets the dispatcher know a node that only listens.
  USEMODULE += socket_zep
  USEMODULE += socket_zep_hello
  # the idle sleep without RIOT native's lost wake-up (modules/arrest_native_idle)
  USEMODULE += arrest_native_idle
endif
ifeq (openmote-b,$(BOARD))
  # the OpenMote-B's default radio is the AT86RF215; the prototype's is the CC2538's own
  USEMODULE += cc2538_rf
endif

TRACKBOT_ADDR ?= 54:42
RANGEMOTE_ADDR ?= 52:4d
LEADER_ADDR ?= 4c:45
CFLAGS += -DARREST_RIOT_LEADER_ADDR=\"$(LEADER_ADDR)\"
CFLAGS += -DARREST_RIOT_TRACKBOT_ADDR=\"$(TRACKBOT_ADDR)\"
CFLAGS += -DARREST_RIOT_RANGEMOTE_ADDR=\"$(RANGEMOTE_ADDR)\"

# Start-up on channel 26 (the beacons' channel); the radio application switches to 25 for
# ranging when the controller asks.
DEFAULT_CHANNEL ?= 26

DEVELHELP ?= 1
QUIET ?= 1
