# mk/firmware.mk: firmware modules tests, cross build, on-target test (issue 6).
