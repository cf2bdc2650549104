# mk/dds.mk: the ROS 2 mode and DDS Security of the DDS publisher (docs/publishing.md,
# docs/security.md), tested against the PyPI cyclonedds binding of the project venv.
#
#   make test-ros2       --ros2 option errors, arrest-listen --ros2 byte for byte, and
#                        test/cli/test_ros2.py (types derived from ros2/arrest_msgs/msg/*.msg)
#   make test-security   --dds-security with a fresh demo PKI (scripts/dds-pki.sh): the ground
#                        station hears every estimate of an authenticated robot and nothing from
#                        participants without a certificate, of another CA, with permissions for
#                        another topic or speaking for another robot; no plaintext on lo
#
# Every DDS process of these tests runs inside a private network namespace (test/cli/netns.sh).
# The tests need a build with Cyclone DDS (MW_DDS=1); without it they are not added.

# The project's Python environment (scripts/install-deps.sh makes it; `make deps`)
VENV_PY := build/venv/bin/python

.PHONY: test-ros2 test-security
test-ros2: tools
	@sh test/cli/test_ros2.sh $(MW_BIN) $(VENV_PY)

test-security: tools $(O)/test/dds_inject
	@sh test/cli/test_security.sh $(MW_BIN) $(O)/test/dds_inject

ifeq ($(MW_DDS),1)
TEST_TARGETS += test-ros2 test-security
endif

# The hostile participant of test-security (test/cli/dds_inject.c)
MW_INJECT := $(O)/test/dds_inject
$(MW_INJECT): test/cli/dds_inject.c $(O)/cli/common/replay_out.o $(O)/cli/common/csv.o \
    $(O)/cli/common/cliutil.o $(MW_REPLAY_OBJ) $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_TOOL) -Icli/publish $^ $(LDLIBS) $(MW_LDLIBS) -o $@
