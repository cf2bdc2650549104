#!/bin/sh
# The float/double ABI guard (arrest/types.h): a program built for one real type links only
# against a library of that type; the mismatch fails at link time with a message naming it.
# Usage: test/cli/test_abi.sh FLOAT_LIB DOUBLE_LIB INCLUDE_DIR GEN_DIR     (CC, CXX: compilers)
set -u
FLIB=${1:?usage: test_abi.sh FLOAT_LIB DOUBLE_LIB INCLUDE_DIR GEN_DIR}
DLIB=${2:?}
INC=${3:?}
GEN=${4:?}
CC=${CC:-cc}
CXX=${CXX:-c++}
T=$(mktemp -d /tmp/arrest-abi-test.XXXXXX)
trap 'rm -rf "$T"' EXIT
pass=0
fails=0
cat >"$T/consumer.c" <<'CEOF'
#include <stdio.h>
#include "arrest/arrest.h"
int main(void)
{
    /* 370 deg wraps to 10 deg: garbage if the library's arrest_real_t were another type */
    arrest_real_t w = arrest_wrap_deg(ARREST_R(370.0));
    printf("%s %.1f\n", sizeof(arrest_real_t) == sizeof(double) ? "double" : "float", (double)w);
    return w > ARREST_R(9.99) && w < ARREST_R(10.01) ? 0 : 1;
}
CEOF
# links NAME CFLAGS LIB WANT: compile + link with the compiler in $cc, run; WANT "double"/"float"
links() {
    # shellcheck disable=SC2086
    if $cc $2 -I"$INC" -I"$GEN" "$T/consumer.c" -x none "$3" -lm -o "$T/$1" 2>"$T/$1.err" &&
        "$T/$1" >"$T/$1.out" && grep -q "^$4 10.0$" "$T/$1.out"; then
        pass=$((pass + 1))
    else
        echo "FAIL: $1: a matching build did not link and run: $(head -c 300 "$T/$1.err")"
        fails=$((fails + 1))
    fi
}
# refuses NAME CFLAGS LIB SYMBOL: the link must fail, the linker naming SYMBOL
refuses() {
    # shellcheck disable=SC2086
    if $cc $2 -I"$INC" -I"$GEN" "$T/consumer.c" -x none "$3" -lm -o "$T/$1" 2>"$T/$1.err"; then
        echo "FAIL: $1: a mismatched build linked (it would compute with the wrong type)"
        fails=$((fails + 1))
    elif grep -q "undefined reference to .$4" "$T/$1.err"; then
        pass=$((pass + 1))
        echo "  $1: $(grep -m1 'undefined reference' "$T/$1.err" | sed 's/.*undefined/undefined/')"
    else
        echo "FAIL: $1: the link failed without naming $4: $(head -c 300 "$T/$1.err")"
        fails=$((fails + 1))
    fi
}
TAG=arrest_abi_needs_libarrest_built_with_real
for cc in "$CC -std=c99 -x c" "$CXX -x c++"; do
    name=$(echo "$cc" | awk '{ print $1 }' | tr -c 'a-z0-9+\n' '_')
    links "$name-float" "" "$FLIB" float
    links "$name-double" "-DARREST_USE_DOUBLE" "$DLIB" double
    refuses "$name-double-on-float" "-DARREST_USE_DOUBLE" "$FLIB" "${TAG}_double_and_"
    refuses "$name-float-on-double" "" "$DLIB" "${TAG}_float_and_"
done
echo "test_abi: $pass passed, $fails failed"
[ "$fails" = 0 ]
