# mk/dds.mk: the ROS 2 mode and DDS Security of the DDS publisher (docs/publishing.md,
# docs/security.md), tested against the PyPI cyclonedds binding of the project venv.
#
#   make test-ros2       --ros2 option errors, arrest-listen --ros2 byte for byte, and
#                        test/cli/test_ros2.py (types derived from ros2/arrest_msgs/msg/*.msg)
#
# Every DDS process of these tests runs inside a private network namespace (test/cli/netns.sh).
# The tests need a build with Cyclone DDS (MW_DDS=1); without it they are not added.

# The project's Python environment (scripts/install-deps.sh makes it; `make deps`)
VENV_PY := build/venv/bin/python

.PHONY: test-ros2
test-ros2: tools
	@sh test/cli/test_ros2.sh $(MW_BIN) $(VENV_PY)

ifeq ($(MW_DDS),1)
TEST_TARGETS += test-ros2
endif
