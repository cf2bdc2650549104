# mk/ports.mk: the RIOT and mbed ports. Include it after mk/tools.mk (it needs BIN)
# and before mk/tests.mk (it adds to TEST_TARGETS).
#
# Needs no SDK:
#   $(BIN)/arrest-radio-host   the controller's end of the radio application's serial line, on a
#                              host (ports/riot/tools/arrest-radio-host.c); part of `tools`
#   test-ports-host            it decodes and ACKs the RSSI frame example of docs/firmware.md
#                              (TEST_TARGETS)
#
# Need an SDK checkout outside the repository (nothing here downloads one). The SDK's make runs
# without this make's command-line variables (CC, O, REAL... mean other things to RIOT):
#   make riot-apps RIOTBASE=/path/to/RIOT [BOARD=openmote-cc2538] [RIOT_MAKEFLAGS=...]
#        the beacon, radio and rangemote applications; outputs in $(O)/riot/<app>/<board>/
#        (Cortex-M boards offline: RIOT_MAKEFLAGS='PKG_SOURCE_LOCAL_CMSIS=...
#        PKG_SOURCE_LOCAL_MPALAND_PRINTF=...', see ports/riot/README.md)
#   make riot-native-demo RIOTBASE=/path/to/RIOT
#        the three applications on native over ZEP + arrest-radio-host, in a private network
#        namespace (ports/riot/tools/native-demo.sh); output in $(O)/riot-native-demo/
#   make mbed-controller MBED_OS_PATH=/path/to/mbed-os [GREENTEA_CLIENT=/path] [MBED_TOOLS=...]
#        mbed-tools configure + CMake + Ninja for LPC1768 / GCC_ARM into $(O)/mbed-controller/

PORTS_HOST := $(BIN)/arrest-radio-host

$(PORTS_HOST): ports/riot/tools/arrest-radio-host.c $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $^ $(LDLIBS) -o $@

TOOLS += $(PORTS_HOST)
tools: $(PORTS_HOST)

TEST_TARGETS += test-ports-host

RIOT_APPS := beacon radio rangemote
BOARD ?= openmote-cc2538
RIOT_MAKEFLAGS ?=
MBED_TOOLS ?= mbed-tools
MBED_BUILD ?= $(abspath $(O))/mbed-controller
GREENTEA_CLIENT ?=

.PHONY: test-ports-host riot-apps riot-native-demo mbed-controller
test-ports-host: $(PORTS_HOST)
	@sh ports/riot/tools/test-radio-host.sh $(PORTS_HOST)

riot-apps:
	@test -n "$(RIOTBASE)" || { echo "riot-apps: set RIOTBASE to a RIOT checkout" >&2; exit 2; }
	@set -e; for app in $(RIOT_APPS); do \
	    env -u MAKEFLAGS -u MFLAGS $(MAKE) -C ports/riot/$$app \
	        RIOTBASE=$(abspath $(RIOTBASE)) BOARD=$(BOARD) \
	        BINDIRBASE=$(abspath $(O))/riot/$$app $(RIOT_MAKEFLAGS); \
	done

riot-native-demo:
	@test -n "$(RIOTBASE)" || { echo "riot-native-demo: set RIOTBASE" >&2; exit 2; }
	RIOTBASE=$(abspath $(RIOTBASE)) sh ports/riot/tools/native-demo.sh \
	    $(abspath $(O))/riot-native-demo

mbed-controller:
	@test -n "$(MBED_OS_PATH)" || { echo "mbed-controller: set MBED_OS_PATH" >&2; exit 2; }
	$(MBED_TOOLS) configure -m LPC1768 -t GCC_ARM -p ports/mbed/controller \
	    --mbed-os-path $(abspath $(MBED_OS_PATH)) -o $(MBED_BUILD)
	cmake -S ports/mbed/controller -B $(MBED_BUILD) -G Ninja \
	    -DMBED_PATH=$(abspath $(MBED_OS_PATH)) \
	    $(if $(GREENTEA_CLIENT),\
	        -DFETCHCONTENT_SOURCE_DIR_GREENTEA-CLIENT=$(abspath $(GREENTEA_CLIENT)))
	cmake --build $(MBED_BUILD)
