#!/bin/sh
# End-to-end tests of arrest-gains: exit codes and messages, --json, --emit-header, problem files.
#
# Usage: sh test/cli/test_gains.sh [PATH/TO/arrest-gains]     (from the repository root)
# Environment: CC (compiles the emitted headers, default cc), PYTHON (default /usr/bin/python3,
# Debian's, with numpy: checks the JSON and compares it with test/vectors/dare_arrest.txt).
set -u

TOOL=${1:-build/host/arrest-gains}
CC=${CC:-cc}
PYTHON=${PYTHON:-/usr/bin/python3}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/test_gains.XXXXXX") || exit 1
trap 'rm -rf "$TMP"' EXIT INT TERM

fails=0
count=0

fail() {
    echo "FAIL: $*"
    fails=$((fails + 1))
}

# run EXPECTED_STATUS ARGS...: runs the tool, output in $TMP/out and $TMP/err
run() {
    want=$1
    shift
    count=$((count + 1))
    "$TOOL" "$@" >"$TMP/out" 2>"$TMP/err"
    got=$?
    if [ "$got" != "$want" ]; then
        fail "arrest-gains $* exited $got, expected $want; stderr: $(cat "$TMP/err")"
        return 1
    fi
    return 0
}

# expect_err TEXT: stderr contains TEXT (fixed string)
expect_err() {
    if ! grep -qF -- "$1" "$TMP/err"; then
        fail "stderr lacks '$1': $(cat "$TMP/err")"
    fi
}

# usage ARGS...: a usage error: exit 2, one line + the "Try" line on stderr, nothing on stdout
usage() {
    if run 2 "$@"; then
        expect_err "Try 'arrest-gains --help' for more information."
        if [ "$(wc -l <"$TMP/err")" -ne 2 ]; then
            fail "usage error of '$*' is not two lines: $(cat "$TMP/err")"
        fi
        if [ -s "$TMP/out" ]; then
            fail "usage error of '$*' wrote to stdout"
        fi
    fi
}

# refused STATUS-1 MESSAGE ARGS...: exit 1 with MESSAGE on stderr and nothing on stdout
refused() {
    msg=$1
    shift
    if run 1 "$@"; then
        expect_err "$msg"
        if [ -s "$TMP/out" ]; then
            fail "refusal of '$*' wrote to stdout"
        fi
    fi
}

[ -x "$TOOL" ] || { echo "test_gains: $TOOL is not executable (make $TOOL)"; exit 1; }

# --- help, version, usage errors (exit 2) ---------------------------------------------------
if run 0 --help; then
    grep -q "^Usage: arrest-gains" "$TMP/out" || fail "--help: no Usage line on stdout"
    [ -s "$TMP/err" ] && fail "--help wrote to stderr"
fi
if run 0 --version; then
    grep -q "^arrest-gains" "$TMP/out" || fail "--version: no version on stdout"
fi
usage
usage --bogus
usage -x
usage --strategy
usage --strategy sometimes --preset emulation
usage --dt abc --vl-max 1
usage --dt 1 --vl-max 1 --vf-max fast
usage --dt 1
usage --preset nowhere
usage --preset emulation --dt 2
usage --problem gains/emulation-optimistic.problem --strategy pragmatic
usage --preset emulation extra-argument
usage --preset emulation --max-iter 0
usage --preset emulation --prefix 1BAD
usage --preset emulation --print-problem
usage --preset emulation --strategy optimistic --print-problem --json

# --- refusals of the ARREST model (exit 1) ----------------------------------------------------
PRAG="pragmatic S_WW of eq. (15) is indefinite when v_F^max <= v_L^max"
refused "$PRAG" --dt 1 --vl-max 1 --vf-max 1 --strategy pragmatic
refused "$PRAG (singular when equal): v_F^max = 0.5 m/s, v_L^max = 1 m/s" \
    --dt 1 --vl-max 1 --vf-max 0.5 --strategy pragmatic
refused "$PRAG" --dt 1 --vl-max 1 --vf-max 0.9          # default: both strategies
run 0 --dt 1 --vl-max 1 --vf-max 0.9 --strategy optimistic # optimistic S_WW ignores v_F^max
refused "dt = -1 is invalid: it must be finite and > 0" --dt -1 --vl-max 1
usage --dt 1 --vl-max nan --vf-max 2    # an option value must be a finite number
expect_err "--vl-max: 'nan' is not a finite number"
refused "control DARE did not converge in 1 doubling steps" --preset emulation --max-iter 1

# --- problem files ----------------------------------------------------------------------------
# A valid 3-state problem (the emulation optimistic design) with one line changed by sed.
BASE=gains/emulation-optimistic.problem
[ -f "$BASE" ] || { echo "test_gains: $BASE missing (run from the repository root)"; exit 1; }
variant() { # variant NAME SED-SCRIPT
    sed "$2" "$BASE" >"$TMP/$1.problem"
}
# line numbers of the matrix headers in $BASE
line_of() {
    grep -n "^$1 " "$BASE" | cut -d: -f1
}
QLINE=$(line_of Q)
ALINE=$(line_of A)

variant nonsym "$((QLINE + 1))s/.*/10 0.5 0/"
refused "$TMP/nonsym.problem:$((QLINE + 1)): Q is not symmetric: Q(1,2) = 0.5 but Q(2,1) = 0" \
    --problem "$TMP/nonsym.problem"
variant nan "$((ALINE + 1))s/.*/1 nan 0/"
refused "$TMP/nan.problem:$((ALINE + 1)): A(1,2) is not finite (nan)" --problem "$TMP/nan.problem"
variant inf "$(($(line_of S_WW) + 3))s/.*/0 0 inf/"
refused "inf.problem:$(($(line_of S_WW) + 3)): S_WW(3,3) is not finite (inf)" \
    --problem "$TMP/inf.problem"
# only theta is actuated: d and v_rel cannot be controlled
variant nostab "$(($(line_of B) + 1)),$(($(line_of B) + 2))s/.*/0 0 0/"
refused "(A, B) is not stabilisable: an uncontrollable mode has |lambda| = 1" \
    --problem "$TMP/nostab.problem"
# only theta is observed
variant nodet "$(($(line_of C) + 1)),$(($(line_of C) + 2))s/.*/0 0 0/"
refused "(A, C) is not detectable: an unobservable mode has |lambda| = 1" \
    --problem "$TMP/nodet.problem"
variant notpd "$(($(line_of S_WW) + 2))s/.*/0 -2 0/"
refused "S_WW is not positive definite (smallest eigenvalue -2)" --problem "$TMP/notpd.problem"
variant notpsd "$(($(line_of Q) + 2))s/.*/0 -0.1 0/"
refused "$TMP/notpsd.problem:$QLINE: Q is not positive semi-definite" \
    --problem "$TMP/notpsd.problem"
SW=$(line_of S_WW)
variant badsize "${SW}s/.*/S_WW diag 2/; $((SW + 1))s/.*/4 2/; $((SW + 2)),\$d"
refused "S_WW is 2x2 but must be 3x3" --problem "$TMP/badsize.problem"
# syntax errors: file:line: message
variant unknown "$(line_of H)s/^H /R /"
refused "$TMP/unknown.problem:$(line_of H): unknown name 'R'" --problem "$TMP/unknown.problem"
variant short "$((ALINE + 2))s/.*/0 1/"
refused "$TMP/short.problem:$((ALINE + 2)): A: wrong number of elements on this row (2)" \
    --problem "$TMP/short.problem"
variant word "$((ALINE + 2))s/.*/0 one 0/"
refused "$TMP/word.problem:$((ALINE + 2)): 'one' is not a number" --problem "$TMP/word.problem"
sed '/^S_ZZ/,$d' "$BASE" >"$TMP/missing.problem"
refused "$TMP/missing.problem: matrix S_ZZ is missing" --problem "$TMP/missing.problem"
refused "$TMP/nonexistent.problem: cannot open" --problem "$TMP/nonexistent.problem"
# shorthands, comments, standard input
cat >"$TMP/scalar.problem" <<'EOF'
# the theta row of eq. (5): X = P = golden ratio
design theta-row   # trailing comment
A 1 1
1
B 1 1
-1
C eye 1
Q diag 1
1
H eye 1
S_ZZ eye 1
S_WW eye 1
EOF
# two modes 1.1e-7 apart, nearly parallel inputs: no double-precision solution; refused
cat >"$TMP/illcond.problem" <<'EOF'
A 2 2
2.5818698 0
0 2.58186991
B 2 1
1
1.00000861
C eye 2
Q diag 2
0.489 0.489
H diag 1
0.0311
S_ZZ eye 2
S_WW eye 2
EOF
refused "control DARE: relative residual " --problem "$TMP/illcond.problem"
expect_err "exceeds 1e-08: too ill-conditioned for double precision"
usage --preset emulation --max-residual 0
usage --preset emulation --max-residual x
if run 0 --problem - --json <"$TMP/scalar.problem"; then
    grep -q '"X": \[\[1.618033988749894' "$TMP/out" || fail "theta row: X is not the golden ratio"
fi

# --- --json -----------------------------------------------------------------------------------
if [ -x "$PYTHON" ] && "$PYTHON" -c "import numpy" 2>/dev/null; then
    for design in emulation prototype; do
        for s in optimistic pragmatic; do
            run 0 --preset $design --strategy $s --json && cp "$TMP/out" "$TMP/$design-$s.json"
            run 0 --problem gains/$design-$s.problem --json &&
                cp "$TMP/out" "$TMP/$design-$s.file.json"
        done
    done
    run 0 --preset emulation --json && cp "$TMP/out" "$TMP/both.json"
    count=$((count + 1))
    if ! "$PYTHON" - "$TMP" <<'EOF'
import json, sys
import numpy as np
tmp = sys.argv[1]
KEYS = ["X", "P", "K", "L", "residual_control", "residual_filter", "rho_control", "rho_filter"]
# the committed scipy vectors (test/vectors/README-dare.md)
ref = {}
for line in open("test/vectors/dare_arrest.txt"):
    w = line.split()
    if not w or w[0].startswith("#"):
        continue
    if w[0] == "case":
        cur = ref.setdefault((w[1], w[2]), {})
    elif len(w) > 3:
        r, c = int(w[1]), int(w[2])
        cur[w[0]] = np.array([float(x) for x in w[3:]]).reshape(r, c)
bad = 0
for (design, s), want in sorted(ref.items()):
    got = json.load(open("%s/%s-%s.json" % (tmp, design, s)))
    fromfile = json.load(open("%s/%s-%s.file.json" % (tmp, design, s)))
    missing = [k for k in KEYS if k not in got]
    if missing:
        print("FAIL: --json lacks keys %s" % missing); bad += 1; continue
    for k in ("K", "L", "X", "P"):
        g = np.array(got[k]); r = want[k]
        tol = 1e-9 * np.maximum(abs(r), 1e-6 * abs(r).max())
        if g.shape != r.shape or (abs(g - r) > tol).any():
            print("FAIL: %s/%s %s differs from scipy by %g" % (design, s, k, abs(g - r).max()))
            bad += 1
        if fromfile[k] != got[k]:
            print("FAIL: %s/%s %s from gains/%s-%s.problem differs from the preset"
                  % (design, s, k, design, s)); bad += 1
    for k in ("rho_control", "rho_filter"):
        if not got[k] < 1:
            print("FAIL: %s/%s %s = %g" % (design, s, k, got[k])); bad += 1
    for k in ("residual_control", "residual_filter"):
        if not got[k] <= 1e-12:
            print("FAIL: %s/%s %s = %g" % (design, s, k, got[k])); bad += 1
both = json.load(open(tmp + "/both.json"))
if sorted(both) != ["optimistic", "pragmatic"] or any(k not in both["pragmatic"] for k in KEYS):
    print("FAIL: --json for both strategies: keys %s" % sorted(both)); bad += 1
sys.exit(1 if bad else 0)
EOF
    then
        fail "--json checks (above)"
    fi
else
    echo "test_gains: $PYTHON with numpy not found: JSON only checked with grep"
    if run 0 --preset emulation --strategy optimistic --json; then
        for k in X P K L residual_control residual_filter rho_control rho_filter; do
            grep -q "\"$k\":" "$TMP/out" || fail "--json lacks key $k"
        done
    fi
fi

# --- shipped problem files are what the presets print -----------------------------------------
for design in emulation prototype; do
    for s in optimistic pragmatic; do
        if run 0 --preset $design --strategy $s --print-problem; then
            cmp -s "$TMP/out" gains/$design-$s.problem ||
                fail "gains/$design-$s.problem differs from --print-problem: regenerate it"
        fi
    done
done

# --- --emit-header ----------------------------------------------------------------------------
cat >"$TMP/use.c" <<'EOF'
#include <stdio.h>
#include "arrest/types.h"
#include "table.h"
#include "single.h"
static const arrest_real_t ko[3][3] = ARREST_GAINS_OPTIMISTIC_K;
static const arrest_real_t lo[3][3] = ARREST_GAINS_OPTIMISTIC_L;
static const arrest_real_t kp[3][3] = ARREST_GAINS_PRAGMATIC_K;
static const arrest_real_t lp[3][3] = ARREST_GAINS_PRAGMATIC_L;
static const arrest_real_t ks[3][3] = MY_K;
static const arrest_real_t ls[3][3] = MY_L;
int main(void)
{
    const double phi = 1.6180339887498949;
    double d;
    /* K_33 = 1/phi (optimistic), L_33 = -1/phi (eq. (5) theta row), L row 0 = 0 */
    d = (double)ko[2][2] - (phi - 1.0);
    if (d > 1e-6 || d < -1e-6) return 1;
    d = (double)lo[2][2] + (phi - 1.0);
    if (d > 1e-6 || d < -1e-6) return 2;
    if (lo[0][0] != 0 || lp[0][1] != 0 || kp[0][2] != 0) return 3;
    if (ks[1][1] != kp[1][1] || ls[1][0] != lp[1][0]) return 4;
    if (ARREST_GAINS_DT_S != 4.0 || ARREST_GAINS_VF_MAX_MPS != 0.10) return 5;
    if (ARREST_GAINS_VL_MAX_MPS != 0.10 / 1.8 || MY_VL_MAX_MPS != ARREST_GAINS_VL_MAX_MPS) return 6;
    if (!(ARREST_GAINS_PRAGMATIC_RHO_CONTROL < 1.0 && MY_RHO_FILTER < 1.0)) return 7;
    if (ARREST_GAINS_NX != 3 || MY_RESIDUAL_FILTER > 1e-12) return 8;
    printf("%s %s %s %s\n", ARREST_GAINS_DESIGN, MY_DESIGN, MY_STRATEGY, MY_COMMAND);
    return 0;
}
EOF
if run 0 --preset prototype --emit-header "$TMP/table.h" &&
    run 0 --preset prototype --strategy pragmatic --prefix MY --emit-header "$TMP/single.h"; then
    [ -s "$TMP/out" ] && fail "--emit-header also wrote to stdout"
    grep -q "^#ifndef SINGLE_H" "$TMP/single.h" || fail "single.h: include guard not SINGLE_H"
    grep -qF " *   command:  arrest-gains --preset prototype --strategy pragmatic --prefix MY" \
        "$TMP/single.h" || fail "single.h: no command line in the comment"
    for m in MY_DESIGN MY_STRATEGY MY_DT_S MY_VL_MAX_MPS MY_VF_MAX_MPS MY_RHO_CONTROL \
        MY_RHO_FILTER MY_RESIDUAL_CONTROL MY_RESIDUAL_FILTER MY_COMMAND MY_K MY_L; do
        grep -q "^#define $m " "$TMP/single.h" || fail "single.h lacks $m"
    done
    for real in float double; do
        def=""
        [ $real = double ] && def=-DARREST_USE_DOUBLE
        count=$((count + 1))
        if ! $CC -std=c99 -pedantic -Wall -Wextra -Werror -Wconversion -Wshadow \
            -Wdouble-promotion $def -Iinclude -I"$TMP" "$TMP/use.c" -o "$TMP/use_$real" \
            2>"$TMP/cc.err"; then
            fail "emitted headers do not compile cleanly ($real): $(cat "$TMP/cc.err")"
        elif ! "$TMP/use_$real" >"$TMP/use.out"; then
            fail "emitted headers: check program ($real) failed with status $?"
        elif ! grep -qF "prototype prototype pragmatic arrest-gains --preset prototype" \
            "$TMP/use.out"; then
            fail "emitted headers: macros read back wrong: $(cat "$TMP/use.out")"
        fi
    done
    # deterministic, and '-' writes the same text to stdout
    if run 0 --preset prototype --strategy pragmatic --prefix MY --emit-header "$TMP/single.h"; then
        cp "$TMP/single.h" "$TMP/single2.h"
        run 0 --preset prototype --strategy pragmatic --prefix MY --emit-header "$TMP/single.h"
        cmp -s "$TMP/single.h" "$TMP/single2.h" || fail "--emit-header is not deterministic"
    fi
    ls "$TMP"/single.h.tmp* >/dev/null 2>&1 && fail "--emit-header left a temporary file"
    # an identical header is left untouched (make does not rebuild what includes it)
    touch -t 200001010000 "$TMP/single.h"
    touch -t 200001020000 "$TMP/stamp"
    run 0 --preset prototype --strategy pragmatic --prefix MY --emit-header "$TMP/single.h"
    [ "$TMP/single.h" -nt "$TMP/stamp" ] && fail "--emit-header rewrote an identical header"
    run 0 --preset emulation --strategy pragmatic --prefix MY --emit-header "$TMP/single.h"
    grep -q '^#define MY_DESIGN "emulation"' "$TMP/single.h" || fail "changed header not rewritten"
fi
if run 0 --preset emulation --emit-header -; then
    grep -q "^#define ARREST_GAINS_OPTIMISTIC_K { { ARREST_R(" "$TMP/out" ||
        fail "--emit-header -: no table on stdout"
fi
# a refused problem leaves no header behind
refused "$PRAG" --dt 1 --vl-max 1 --vf-max 1 --emit-header "$TMP/none.h"
[ -e "$TMP/none.h" ] && fail "a refused problem still wrote a header"

echo "test_gains: $count tool runs, $fails failure(s)"
[ "$fails" -eq 0 ]
