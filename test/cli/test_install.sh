#!/bin/sh
# make install / make uninstall into a scratch prefix (mk/install.mk, scripts/install.sh).
# Usage: test/cli/test_install.sh MAKE O      (run from the repository root)
set -u
MAKE_CMD=${1:?usage: test_install.sh MAKE O}
O=${2:?}
T=$(mktemp -d /tmp/arrest-install-test.XXXXXX)
trap 'rm -rf "$T"' EXIT
P=$T/prefix
pass=0
fails=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }

# files that are not ours, where ours go: uninstall must leave them
mkdir -p "$P/bin" "$P/share/man/man1" "$P/include" "$P/lib/pkgconfig"
for f in bin/other-tool share/man/man1/other.1 include/other.h lib/pkgconfig/other.pc; do
    echo "not libarrest's" >"$P/$f"
done
(cd "$P" && find . -type f | sort) >"$T/before"

if $MAKE_CMD --no-print-directory O="$O" install PREFIX="$P" >"$T/install.out" 2>&1; then ok; else
    bad "make install: $(tail -5 "$T/install.out")"; fi
M=$P/share/arrest/MANIFEST
# the manifest lists exactly the files that appeared
(cd "$P" && find . -type f | sed 's|^\./||' | sort) >"$T/after"
sed 's|^\./||' "$T/before" | sort >"$T/before.rel"
comm -13 "$T/before.rel" "$T/after" >"$T/new"
sort "$M" >"$T/manifest" 2>/dev/null
cmp -s "$T/new" "$T/manifest" && ok || bad "MANIFEST differs from the files installed: \
$(diff "$T/new" "$T/manifest" | head -5 | tr '\n' ' ')"

# every tool built is installed, answers --version, has a man page
tools=$(ls "$O/bin")
[ -n "$tools" ] || bad "no tools in $O/bin"
for t in $tools arrest-gains; do
    if [ -x "$P/bin/$t" ] && "$P/bin/$t" --version >/dev/null 2>&1; then ok; else
        bad "$t not installed or --version fails"; fi
    page=$P/share/man/man1/$t.1
    if grep -q '^\.TH' "$page" 2>/dev/null && grep -q "^$t \\\\- " "$page" &&
        grep -q '^\.SH DESCRIPTION' "$page"; then ok; else
        bad "$t: man page missing or without NAME/DESCRIPTION"; fi
done
# the message definitions and the ROS 2 package, unchanged
for f in msg/* $(find ros2/arrest_msgs -type f); do
    cmp -s "$f" "$P/share/arrest/$f" && ok || bad "share/arrest/$f missing or different"
done
grep -q "^prefix=$P\$" "$P/lib/pkgconfig/arrest.pc" && ok || bad "arrest.pc prefix"

# an outside consumer, built with pkg-config only (no path into the source tree)
mkdir -p "$T/consumer"
cat >"$T/consumer/main.c" <<'EOF'
#include <stdio.h>
#include "arrest/arrest.h"
int main(void)
{
    static arrest_pattern_t p;
    arrest_err_t e = arrest_pattern_model(&p);
    arrest_real_t w = arrest_wrap_deg(ARREST_R(370.0));
    printf("libarrest %s: pattern %s, wrap(370) = %.1f\n", ARREST_VERSION, arrest_strerror(e),
           (double)w);
    return e == ARREST_OK && w > ARREST_R(9.99) && w < ARREST_R(10.01) ? 0 : 1;
}
EOF
export PKG_CONFIG_PATH="$P/lib/pkgconfig"
flags=$(pkg-config --cflags --libs arrest 2>"$T/pc.err")
if (cd "$T/consumer" && ${CC:-cc} -std=c99 main.c $flags -o consumer 2>"$T/cc.err") &&
    "$T/consumer/consumer" >"$T/consumer.out" &&
    grep -q "pattern ARREST_OK: success, wrap(370) = 10.0" "$T/consumer.out"; then
    ok
    echo "  outside consumer: $(cat "$T/consumer.out") (pkg-config: $flags)"
else
    bad "outside consumer: $(cat "$T/pc.err" "$T/cc.err" "$T/consumer.out" | head -c 400)"
fi
# the installed tools work outside the tree: a synthetic trace through the installed replay
if (cd "$T" && "$P/bin/arrest-synth" --seed 3 --sweeps 5 >trace.csv 2>/dev/null &&
    "$P/bin/arrest-replay" --d0 3 --pref -40 trace.csv >est.csv 2>/dev/null) &&
    [ "$(grep -vc '^#' "$T/est.csv")" = 6 ]; then ok; else
    bad "installed arrest-synth | arrest-replay did not give 5 estimates"; fi

# DESTDIR: staged under DESTDIR, arrest.pc names the final prefix
if $MAKE_CMD --no-print-directory O="$O" install-lib DESTDIR="$T/stage" PREFIX=/opt/arrest \
    >"$T/stage.out" 2>&1 && grep -q '^prefix=/opt/arrest$' \
    "$T/stage/opt/arrest/lib/pkgconfig/arrest.pc" && [ -f "$T/stage/opt/arrest/lib/libarrest.a" ]
then ok; else bad "DESTDIR install: $(tail -3 "$T/stage.out")"; fi

# uninstall: exactly the files that were not ours remain, our directories are gone
if $MAKE_CMD --no-print-directory O="$O" uninstall PREFIX="$P" >"$T/un.out" 2>&1; then ok; else
    bad "make uninstall: $(tail -3 "$T/un.out")"; fi
(cd "$P" && find . -type f | sort) >"$T/left"
cmp -s "$T/before" "$T/left" && ok || bad "after uninstall: $(diff "$T/before" "$T/left" | head -5 |
    tr '\n' ' ')"
[ ! -d "$P/include/arrest" ] && [ ! -d "$P/share/arrest" ] && ok ||
    bad "uninstall left include/arrest or share/arrest"
# a second uninstall has nothing to remove: an error, nothing touched
$MAKE_CMD --no-print-directory O="$O" uninstall PREFIX="$P" >"$T/un2.out" 2>&1 &&
    bad "a second uninstall succeeded" || ok

echo "test_install: $pass passed, $fails failed"
[ "$fails" = 0 ]
