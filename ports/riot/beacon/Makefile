# ARREST Leader beacon (Section VI-A): raw 802.15.4 frames on channel 26 at 7 dBm, unicast to the
# TrackBot, BEACON_RATE packets/s (default 200, the prototype Leader's rate).
#
#   make RIOTBASE=/path/to/RIOT [BOARD=openmote-cc2538|openmote-b|native] \
#        [BEACON_RATE=200] [TRACKBOT_ADDR=54:42] [BEACON_CHANNEL=26] [BEACON_POWER=7] \
#        [BEACON_ACK_REQ=0]
#
# See ../README.md.

APPLICATION = arrest_beacon

# The library layers this application runs (arrest.mk): the radio glue only needs core.
export ARREST_RIOT_LAYERS := CORE

include $(CURDIR)/../arrest-riot.mk

BEACON_RATE ?= 200
BEACON_CHANNEL ?= 26
BEACON_POWER ?= 7
# 0: no link-layer ACK requests. A beacon is a sample: retransmissions would repeat samples and
# stretch the rate whenever the TrackBot is away on the ranging channel.
BEACON_ACK_REQ ?= 0
CFLAGS += -DARREST_BEACON_RATE=$(BEACON_RATE)
CFLAGS += -DARREST_BEACON_CHANNEL=$(BEACON_CHANNEL)
CFLAGS += -DARREST_BEACON_POWER=$(BEACON_POWER)
CFLAGS += -DARREST_BEACON_ACK_REQ=$(BEACON_ACK_REQ)

include $(RIOTBASE)/Makefile.include
include $(RIOTMAKE)/default-radio-settings.inc.mk
