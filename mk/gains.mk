# mk/gains.mk: the library's compiled-in gain table.
# TEMPORARY: generated with scipy until cli/arrest-gains exists (issue 3); the macro names are the
# contract src/gains.c relies on.
GAINS_ARGS_emulation := 1 1 1.8
GAINS_ARGS_prototype := 4 0.055555555555555556 0.10

$(GEN)/arrest_gains_table.h: scripts/gains_table_scipy.py mk/gains.mk
	@mkdir -p $(dir $@)
	$(PYTHON) scripts/gains_table_scipy.py $(GAINS_ARGS_$(GAINS_DESIGN)) $(GAINS_DESIGN) $@
