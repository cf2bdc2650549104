# mk/middleware.mk: publishing over Cyclone DDS and LCM (docs/publishing.md).
#
# Include it before mk/tools.mk: the arrest-replay link line there uses MW_REPLAY_OBJ and
# MW_LDLIBS, which must be set by then.
#
#   MIDDLEWARE=0   build without DDS and LCM even when installed: the publishers are stubs and
#                  --publish dds|lcm fails with a message naming the package to install (exit 2)
#   MW_DDS=0|1, MW_LCM=0|1   force one middleware off (or on); by default each is on when
#                  pkg-config finds it (CycloneDDS + idlc; lcm + lcm-gen)
#
# Message types are generated at build time by each middleware's own compiler, from msg/:
# idlc into $(O)/gen-dds, lcm-gen -c into $(O)/gen-lcm.
#
# Targets: arrest-listen (part of `tools`), test-publish (appended to TEST_TARGETS). Every DDS or
# LCM process of the tests runs inside a private network namespace (test/cli/netns.sh): at their
# defaults both middlewares multicast on the machine's real interface.

MIDDLEWARE ?= 1
MW_BIN := $(O)/bin
MW_GEN_DDS := $(O)/gen-dds
MW_GEN_LCM := $(O)/gen-lcm
MW_IDL := msg/arrest.idl
# ROS 2 mode (--ros2): the DDS form of ros2/arrest_msgs (docs/publishing.md)
MW_IDL_ROS2 := msg/arrest_msgs.idl
MW_LCM_TYPES := estimate sweep

ifeq ($(MIDDLEWARE),0)
MW_DDS := 0
MW_LCM := 0
else
ifeq ($(origin MW_DDS),undefined)
MW_DDS := $(shell pkg-config --exists CycloneDDS && command -v idlc >/dev/null 2>&1 \
    && echo 1 || echo 0)
endif
ifeq ($(origin MW_LCM),undefined)
MW_LCM := $(shell pkg-config --exists lcm && command -v lcm-gen >/dev/null 2>&1 \
    && echo 1 || echo 0)
endif
endif

# Generated code is compiled without the tools' -Werror: it is not ours to fix.
MW_GEN_CFLAGS = -std=c99 -D_POSIX_C_SOURCE=200809L $(OPT) $(SAN) $(EXTRA_CFLAGS)
MW_CLI_DEPS = cli/publish/publish.h cli/common/replay_out.h $(wildcard include/arrest/*.h) \
    $(GAINS_TABLES)

MW_REPLAY_OBJ := $(O)/cli/publish/publish.o $(O)/cli/publish/publish_mcap.o $(O)/cli/publish/mcap.o
MW_LDLIBS :=

ifeq ($(MW_DDS),1)
MW_DDS_CFLAGS := $(shell pkg-config --cflags CycloneDDS)
MW_LDLIBS += $(shell pkg-config --libs CycloneDDS)
MW_REPLAY_OBJ += $(O)/cli/publish/publish_dds.o $(O)/mw/dds_arrest.o $(O)/mw/dds_arrest_msgs.o
# DDS Security plugins: Debian keeps them in a private directory beside libddsc
MW_DDS_SECLIB := $(firstword $(wildcard $(shell pkg-config --variable=libdir \
    CycloneDDS)/libddsc0debian))

# idlc -o DIR msg/NAME.idl -> DIR/NAME.{c,h}
$(MW_GEN_DDS)/%.c $(MW_GEN_DDS)/%.h &: msg/%.idl
	@mkdir -p $(MW_GEN_DDS)
	idlc -o $(MW_GEN_DDS) $<

$(O)/mw/dds_%.o: $(MW_GEN_DDS)/%.c $(MW_GEN_DDS)/%.h
	@mkdir -p $(dir $@)
	$(CC) $(MW_GEN_CFLAGS) $(MW_DDS_CFLAGS) -I$(MW_GEN_DDS) -c $< -o $@

$(O)/cli/publish/publish_dds.o: cli/publish/publish_dds.c $(MW_CLI_DEPS) $(MW_GEN_DDS)/arrest.h \
    $(MW_GEN_DDS)/arrest_msgs.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -DARREST_MW_DDS=1 -DARREST_DDS_SECURITY_LIBDIR='"$(MW_DDS_SECLIB)"' \
	    $(MW_DDS_CFLAGS) -I$(MW_GEN_DDS) -c $< -o $@
else
MW_REPLAY_OBJ += $(O)/cli/publish/publish_dds-stub.o

$(O)/cli/publish/publish_dds-stub.o: cli/publish/publish_dds.c $(MW_CLI_DEPS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -DARREST_MW_DDS=0 -c $< -o $@
endif

ifeq ($(MW_LCM),1)
MW_LCM_CFLAGS := $(shell pkg-config --cflags lcm)
MW_LDLIBS += $(shell pkg-config --libs lcm)
MW_LCM_C := $(patsubst %,$(MW_GEN_LCM)/arrest_msg_%_t.c,$(MW_LCM_TYPES))
MW_LCM_H := $(MW_LCM_C:.c=.h)
MW_REPLAY_OBJ += $(O)/cli/publish/publish_lcm.o $(O)/cli/publish/lcm_wire.o $(O)/cli/publish/lcm_sock.o \
    $(patsubst %,$(O)/mw/lcm_arrest_msg_%_t.o,$(MW_LCM_TYPES))

# one .lcm file, one struct: msg/arrest_<type>.lcm -> arrest_msg_<type>_t.{c,h}
$(MW_GEN_LCM)/arrest_msg_%_t.c $(MW_GEN_LCM)/arrest_msg_%_t.h: msg/arrest_%.lcm
	@mkdir -p $(MW_GEN_LCM)
	lcm-gen -c --c-cpath $(MW_GEN_LCM) --c-hpath $(MW_GEN_LCM) $<

$(O)/mw/lcm_%.o: $(MW_GEN_LCM)/%.c $(MW_LCM_H)
	@mkdir -p $(dir $@)
	$(CC) $(MW_GEN_CFLAGS) $(MW_LCM_CFLAGS) -I$(MW_GEN_LCM) -c $< -o $@

$(O)/cli/publish/publish_lcm.o: cli/publish/publish_lcm.c $(MW_CLI_DEPS) $(MW_LCM_H)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -DARREST_MW_LCM=1 $(MW_LCM_CFLAGS) -I$(MW_GEN_LCM) -c $< -o $@
else
MW_REPLAY_OBJ += $(O)/cli/publish/publish_lcm-stub.o

$(O)/cli/publish/publish_lcm-stub.o: cli/publish/publish_lcm.c $(MW_CLI_DEPS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -DARREST_MW_LCM=0 -c $< -o $@
endif

# Common publisher code and arrest-listen (own rules: tools.mk's pattern rule comes later).
$(O)/cli/publish/publish.o: cli/publish/publish.c $(MW_CLI_DEPS) cli/common/csv.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -c $< -o $@

$(O)/cli/publish/listen.o: cli/publish/listen.c $(MW_CLI_DEPS) cli/common/csv.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -c $< -o $@

$(MW_BIN)/arrest-listen: $(O)/cli/publish/listen.o $(O)/cli/common/replay_out.o $(O)/cli/common/csv.o \
    $(O)/cli/common/cliutil.o $(O)/cli/common/cliopt.o $(MW_REPLAY_OBJ) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) $^ $(LDLIBS) $(MW_LDLIBS) -o $@

TOOLS += $(MW_BIN)/arrest-listen
tools: $(MW_BIN)/arrest-listen

.PHONY: test-publish test-publish-nomw
# The end-to-end publishing tests of this build, inside a private network namespace (netns.sh
# also gives Cyclone a loopback-only configuration); then, when this build has a middleware, the
# same tests of a build without (they check the "install cyclonedds-dev" error).
test-publish: tools
	@sh test/cli/netns.sh sh test/cli/test_publish.sh $(MW_BIN)
ifneq ($(MW_DDS)$(MW_LCM),00)
	@$(MAKE) --no-print-directory -f $(firstword $(MAKEFILE_LIST)) test-publish-nomw
endif

test-publish-nomw:
	$(MAKE) --no-print-directory -f $(firstword $(MAKEFILE_LIST)) O=$(O)/nomw MIDDLEWARE=0 tools
	@sh test/cli/test_replay.sh $(O)/nomw/bin
	@sh test/cli/netns.sh sh test/cli/test_publish.sh $(O)/nomw/bin

TEST_TARGETS += test-publish
