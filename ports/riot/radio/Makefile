# ARREST TrackBot radio application (the OpenMote on the antenna platform): per-beacon RSSI
# records to the controller MCU over HDLC on the UART, and the radio side of the TDoA exchange.
#
#   make RIOTBASE=/path/to/RIOT [BOARD=openmote-cc2538|openmote-b|native] \
#        [TRACKBOT_ADDR=54:42] [RANGEMOTE_ADDR=52:4d] [RADIO_UART=0] \
#        [ULTRASOUND_PIN='GPIO_PIN(PORT_A,2)'] [ULTRASOUND_FLANK=GPIO_RISING]
#
# See ../README.md.

APPLICATION = arrest_radio

# On the boards stdio is off (see below): DEVELHELP's messages would go nowhere.
ifeq (,$(filter native native32 native64,$(BOARD)))
  DEVELHELP ?= 0
endif

# The library layers this application runs (arrest.mk): the link, protocol and ranging modules and
# the sweep bins they use; no estimator, no tracker, no gains.
export ARREST_RIOT_LAYERS := CORE CANE FW

include $(CURDIR)/../arrest-riot.mk

FEATURES_REQUIRED += periph_uart
# the link's boot nonce (a new session on every boot): the CC2538's and native's random source
FEATURES_REQUIRED += periph_hwrng
USEMODULE += tsrb
# Hardware watchdog where the board has one (the CC2538 does; native does not)
FEATURES_OPTIONAL += periph_wdt
# The stored configuration (tracking channel, Leader and TrackBot addresses) in two flash pages
# (radio_io.c); reserved at link time where the flash is in the address space (the CC2538)
FEATURES_REQUIRED += periph_flashpage
FEATURES_OPTIONAL += periph_flashpage_in_address_space

# UART to the controller MCU (115200 8N1). The OpenMotes have one UART: on the boards it carries
# the HDLC link and stdio is switched off; on native it is the tty given with -c, and stdio
# (the terminal) shows the counters.
RADIO_UART ?= 0
CFLAGS += -DARREST_RADIO_UART=$(RADIO_UART)
ifneq (,$(filter native native32 native64,$(BOARD)))
  RADIO_REPORT ?= 1
else
  USEMODULE += stdio_null
  RADIO_REPORT ?= 0
endif
CFLAGS += -DARREST_RADIO_REPORT=$(RADIO_REPORT)

# Ultrasound receiver output (the MaxSonar on the platform, Section IX-B) as an edge interrupt.
# Empty: no ultrasound input; every exchange then ends NO_PING.
ULTRASOUND_PIN ?=
ULTRASOUND_FLANK ?= GPIO_RISING
ifneq (,$(ULTRASOUND_PIN))
  FEATURES_REQUIRED += periph_gpio_irq
  CFLAGS += '-DARREST_RADIO_US_PIN=$(ULTRASOUND_PIN)' -DARREST_RADIO_US_FLANK=$(ULTRASOUND_FLANK)
endif

include $(RIOTBASE)/Makefile.include
include $(RIOTMAKE)/default-radio-settings.inc.mk
