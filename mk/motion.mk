# mk/motion.mk: motion-aware sensing and the robust filter (docs/model.md, "Motion during the
# scan", "Robust filter"): the unit test of src/cane/motion.c and of the tracker's extensions.
# Included before mk/tests.mk, which builds and runs every UNIT_TESTS entry.

UNIT_TESTS += test_motion
