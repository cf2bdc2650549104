# mk/follow.mk: the tracker's following behaviour (stand-off, hold, turn discipline, lost-Leader
# mode, filtered v_L^e, Blended), docs/model.md "Following behaviour".
#
#   make unit          also runs test/test_follow.c
#
# Included before mk/tests.mk (it appends to UNIT_TESTS).

UNIT_TESTS += test_follow
