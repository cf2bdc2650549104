# mk/silriot.mk: software in the loop with the RIOT applications (docs/firmware.md, "Software in
# the loop").
#
#   make sil-riot RIOTBASE=/path/to/RIOT   the controller's logic (controller.c, unchanged) in
#        real time against the RIOT native radio and beacon over socket_zep, inside a private
#        network namespace (test/silriot/sil-riot.sh); ~26 s plus the native builds; output in
#        $(O)/sil-riot/. Without RIOTBASE: skipped with a message. Not in make test: it needs an
#        SDK checkout and runs in real time, so it fails on an overloaded machine (25 of 25 passed
#        at load 1.6-4.6 once the native idle sleep stopped losing signals, docs/firmware.md).

SIL_RIOT_BIN := $(O)/sil/arrest-sil-riot

$(SIL_RIOT_BIN): test/silriot/sil_riot.c test/cli/pty_raw.h ports/mbed/controller/controller.c \
                 ports/mbed/controller/controller.h $(LIB) $(wildcard include/arrest/*.h) mk/silriot.mk
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -Iports/mbed/controller test/silriot/sil_riot.c \
	    ports/mbed/controller/controller.c $(LIB) $(LDLIBS) -o $@

.PHONY: sil-riot
sil-riot: $(SIL_RIOT_BIN)
	@if [ -z "$(RIOTBASE)" ]; then \
	    echo "sil-riot: skipped: set RIOTBASE to a RIOT checkout (make sil-riot RIOTBASE=...)"; \
	else \
	    RIOTBASE=$(abspath $(RIOTBASE)) sh test/silriot/sil-riot.sh $(abspath $(SIL_RIOT_BIN)) \
	        $(abspath $(O))/sil-riot; \
	fi
