# The Leader's RangeMote, RF side (Section IX-B, step 4-5): answers the TrackBot's REQ with RDY
# and its GO with exactly one RF packet and, on a board, a trigger pulse for the ultrasound
# transmitter. A test peer for the radio application's ranging role; the Leader's motion
# control, which the prototype's RangeMote also carried, is not here.
#
#   make RIOTBASE=/path/to/RIOT [BOARD=...] [RANGEMOTE_ADDR=52:4d] [TRACKBOT_ADDR=54:42] \
#        [PING_PIN='GPIO_PIN(PORT_A,2)'] [PING_PULSE_US=20]
#
# See ../README.md.

APPLICATION = arrest_rangemote

# The library layers this application runs (arrest.mk): the radio glue only needs core.
export ARREST_RIOT_LAYERS := CORE

include $(CURDIR)/../arrest-riot.mk

PING_PIN ?=
PING_PULSE_US ?= 20
ifneq (,$(PING_PIN))
  FEATURES_REQUIRED += periph_gpio
  CFLAGS += '-DARREST_RANGEMOTE_PING_PIN=$(PING_PIN)' -DARREST_RANGEMOTE_PING_US=$(PING_PULSE_US)
endif

include $(RIOTBASE)/Makefile.include
