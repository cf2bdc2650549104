test-cli:
	@echo "no CLI tests yet"
