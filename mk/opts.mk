# mk/opts.mk: the tools' shared option tables (cli/common/cliopt.c) and their unit test.
#
#   test/test_cliopt.c   a table gives the getopt table, the defaults, the checked parsing (exit 2
#                        with cliutil.h's messages) and the --help lines; one of the unit tests
#                        (make unit, every variant), under 1 s
#
# Included before mk/tests.mk (UNIT_TESTS is read there); the objects come from mk/tools.mk's rule.

UNIT_TESTS += test_cliopt
TEST_EXTRA_test_cliopt = $(O)/cli/common/cliopt.o $(O)/cli/common/cliutil.o $(O)/cli/common/csv.o
