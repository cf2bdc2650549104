# mk/synth.mk: arrest-synth and the shipped traces (issue 4).
