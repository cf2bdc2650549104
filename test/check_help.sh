#!/bin/sh
# Every .PHONY target of the Makefile and mk/*.mk appears in `make help` (mk/help.mk).
set -eu
cd "$(dirname "$0")/.."
help=$(make --no-print-directory help)
missing=""
n=0
for t in $(sed -n 's/^\.PHONY: *//p' Makefile mk/*.mk | tr ' ' '\n' | sort -u); do
    case "$t" in arrest-*) continue ;; esac # arrest.mk's helper targets for the ports
    n=$((n + 1))
    printf '%s\n' "$help" | tr ' ,' '\n\n' | grep -qx "$t" || missing="$missing $t"
done
if [ -n "$missing" ]; then
    echo "check-help: not listed by make help (mk/help.mk):$missing"
    exit 1
fi
echo "check-help: all $n phony targets are listed by make help"
