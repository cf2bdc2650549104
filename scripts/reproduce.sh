#!/bin/sh
# reproduce.sh: the emulation studies behind the claims of the paper's Section VII (the summary
# table "Summary of Emulation Results", Fig. 6 (a)-(b), the absolute distance statistics, the
# error CDFs of Fig. 7) and of Section X-B (controlled estimation errors), run with arrest-emulate;
# writes docs/reproduction.md (paper vs ours, one row per claim) and the figures in docs/figures/.
#
# Usage: scripts/reproduce.sh          (make reproduce)
# Environment: EMU (the tool, default build/bin/arrest-emulate), JOBS (parallel jobs, default 2),
#   PYTHON (default /usr/bin/python3, standard library only), OUT (intermediate results, default
#   build/reproduce), DOC (default docs/reproduction.md), FIG (default docs/figures), RUNS and
#   PERIODS (per setting and strategy, default 20 x 500), REPORT_ONLY=1 (redraw the figures and
#   rewrite the report from the results already in OUT). The emulator is never tuned to the paper:
#   every setting below is the tool's default (docs/emulation.md) unless the study is about it.
#
# Studies that outgrow one machine run in shards, each on any machine, then merge:
#   scripts/reproduce.sh --shard I/N     run shard I of N (studies I, I + N, I + 2N, ... of the
#                                        list below) into OUT (default build/reproduce-shard-I-of-N);
#                                        no figures, no report
#   scripts/reproduce.sh --merge DIR...  collect the N shards' results into OUT, check that every
#                                        study is there once with the same RUNS and PERIODS, then
#                                        draw the figures and write DOC as an unsharded run would
# The report does not depend on how the studies were split (docs/emulation.md, "Studies on a
# cluster": GNU parallel and Slurm job arrays).
# Exit status: 0 done; 1 a study or the report failed; 2 bad usage or shards that do not fit.
set -eu

SHARD=""
MERGE=""
case "${1:-}" in
    --shard)
        SHARD=${2:-}
        si=${SHARD%/*}
        sn=${SHARD#*/}
        case "$si/$sn" in
            */*/* | /* | */ | *[!0-9/]*) si=0 ;;
        esac
        if [ $# -ne 2 ] || [ -z "$si" ] || [ -z "$sn" ] || [ "$si" -lt 1 ] ||
            [ "$si" -gt "$sn" ]; then
            echo "reproduce: --shard I/N with 1 <= I <= N" >&2
            exit 2
        fi
        OUT=${OUT:-build/reproduce-shard-$si-of-$sn}
        ;;
    --merge)
        shift
        if [ $# -eq 0 ]; then
            echo "reproduce: --merge DIR..." >&2
            exit 2
        fi
        MERGE="$*"
        ;;
    "") ;;
    *)
        echo "usage: scripts/reproduce.sh [--shard I/N | --merge DIR...]" >&2
        exit 2
        ;;
esac

EMU=${EMU:-build/bin/arrest-emulate}
JOBS=${JOBS:-2}
PYTHON=${PYTHON:-/usr/bin/python3}
OUT=${OUT:-build/reproduce}
DOC=${DOC:-docs/reproduction.md}
FIG=${FIG:-docs/figures}
RUNS=${RUNS:-20}
PERIODS=${PERIODS:-500}

if [ ! -x "$EMU" ]; then
    echo "reproduce: $EMU not built (make tools)" >&2
    exit 1
fi
mkdir -p "$OUT" "$FIG"
start=$(date +%s)
if [ -n "$MERGE" ]; then
    REPORT_ONLY=1
fi
if [ "${REPORT_ONLY:-0}" != 1 ] || [ -n "$MERGE" ]; then
rm -f "$OUT"/*.csv "$OUT"/*.err "$OUT"/shard

# the paper's tracker (--paper: no stand-off, no following behaviour) and its three strategies
C="--paper -s optimistic,pragmatic,baseline --seed 1 --runs $RUNS --periods $PERIODS --format csv"
CTRL="--paper -s optimistic,pragmatic,baseline --seed 1 --runs $((RUNS / 2 > 0 ? RUNS / 2 : 1))"
CTRL="$CTRL --periods $PERIODS --format csv"
# the extended tracker (the default of every tool: motion compensation, robust filter, following
# behaviour), set beside the paper's tracker in the report's last section
X="-s optimistic,pragmatic,baseline --seed 1 --runs $RUNS --periods $PERIODS --format csv"

# One study per line: NAME ARGS... -> $OUT/NAME.csv. The longest first, for the two cores.
cat > "$OUT/jobs" <<EOF
fig6b-snap $C --vl-max 1 --vf-ratio 1:4:0.1
fig6b-conc $C --scan concurrent --vl-max 1 --vf-ratio 1:4:0.1
thr2-snap $C --vl-max 2 --vf-ratio 1:2.4:0.1
thr2-conc $C --scan concurrent --vl-max 2 --vf-ratio 1:2.4:0.1
thr3-snap $C --vl-max 3 --vf-ratio 1:2.4:0.1
thr3-conc $C --scan concurrent --vl-max 3 --vf-ratio 1:2.4:0.1
fig6a-snap $C --vl-max 0.5:5:0.5 --vf-ratio 1.8
fig6a-conc $C --scan concurrent --vl-max 0.5:5:0.5 --vf-ratio 1.8
ext-fig6a-snap $X --vl-max 0.5:5:0.5 --vf-ratio 1.8
ext-fig6a-conc $X --scan concurrent --vl-max 0.5:5:0.5 --vf-ratio 1.8
ctrl-dist $CTRL --vl-max 1 --vf-ratio 1.8 --ctrl-dist-err -5:5:0.5 --ctrl-angle-err 0
ctrl-angle $CTRL --vl-max 1 --vf-ratio 1.8 --ctrl-dist-err 0 --ctrl-angle-err 0:90:5
err-snap $C --vl-max 0.5:3:0.5 --vf-ratio 1.8 --pool --cdf $OUT/err-snap-cdf.csv
err-conc $C --scan concurrent --vl-max 0.5:3:0.5 --vf-ratio 1.8 --pool --cdf $OUT/err-conc-cdf.csv
ext-err-snap $X --vl-max 0.5:3:0.5 --vf-ratio 1.8 --pool
ext-err-conc $X --scan concurrent --vl-max 0.5:3:0.5 --vf-ratio 1.8 --pool
err-model $C --channel model --vl-max 0.5:3:0.5 --vf-ratio 1.8 --pool --cdf $OUT/err-model-cdf.csv
lead-const $C --vl-max 1 --vf-ratio 1:2.4:0.1 --leader-speed-min-frac 1
lead-straight $C --vl-max 1 --vf-ratio 1:2.4:0.1 --leader-speed-min-frac 1 --leader-turn-prob 0 --leader-reverse-prob 0
env-calib-open $C --env open --vl-max 1 --vf-ratio 1.8
env-calib-hallway $C --env hallway --vl-max 1 --vf-ratio 1.8
env-calib-office $C --env office --vl-max 1 --vf-ratio 1.8
env-calib-home $C --env home --vl-max 1 --vf-ratio 1.8
env-model-open $C --channel model --env open --vl-max 1 --vf-ratio 1.8
env-model-hallway $C --channel model --env hallway --vl-max 1 --vf-ratio 1.8
env-model-office $C --channel model --env office --vl-max 1 --vf-ratio 1.8
env-model-home $C --channel model --env home --vl-max 1 --vf-ratio 1.8
EOF
# the list without this run's directory (OUT must not contain '|'): the same for every shard
sed "s|$OUT|@OUT@|g" "$OUT/jobs" > "$OUT/jobs.all"

if [ -n "$MERGE" ]; then
    sh scripts/reproduce_merge.sh "$OUT" "$RUNS" "$PERIODS" $MERGE
fi
if [ -n "$SHARD" ]; then
    awk -v i="$si" -v n="$sn" '(NR - 1) % n == i - 1' "$OUT/jobs" > "$OUT/jobs.shard"
    mv "$OUT/jobs.shard" "$OUT/jobs"
fi
fi
if [ "${REPORT_ONLY:-0}" != 1 ]; then
echo "reproduce: $(wc -l < "$OUT/jobs") studies, $RUNS runs x $PERIODS periods per setting and strategy, $JOBS jobs" >&2
# each job: NAME ARGS -> $OUT/NAME.csv; a failed job leaves $OUT/NAME.err and fails the run
export EMU OUT
if ! xargs -P "$JOBS" -L 1 sh -c 'name=$1; shift
        if "$EMU" "$@" > "$OUT/$name.csv.tmp" 2> "$OUT/$name.err"; then
            mv "$OUT/$name.csv.tmp" "$OUT/$name.csv"; rm -f "$OUT/$name.err"
            echo "reproduce: $name done" >&2
        else
            echo "reproduce: $name FAILED:" >&2; cat "$OUT/$name.err" >&2; exit 255
        fi' sh < "$OUT/jobs"; then
    echo "reproduce: a study failed" >&2
    exit 1
fi
echo "reproduce: studies took $(( $(date +%s) - start )) s" >&2
if [ -n "$SHARD" ]; then
    # what --merge checks: which shard, of how many, of which study list and size
    sum=$(cksum < "$OUT/jobs.all" | cut -d' ' -f1)
    printf '%s %s %s %s %s\n' "$si" "$sn" "$RUNS" "$PERIODS" "$sum" > "$OUT/shard"
    echo "reproduce: shard $si of $sn in $OUT" >&2
    exit 0
fi
fi

# ---- figures -----------------------------------------------------------------------------------
for f in fig6a:fig6a-distance-vs-vl fig6b:fig6b-distance-vs-vf pwithin:p-within-vs-vl \
    threshold:threshold-distance-vs-ratio errors:error-cdfs ctrl:controlled-errors; do
    gp=${f%%:*}
    svg=${f#*:}
    gnuplot -e "dir='$OUT'; out='$FIG/$svg.svg'" "scripts/plots/$gp.gp"
done
echo "reproduce: figures in $FIG/" >&2

# ---- the report -------------------------------------------------------------------------------
"$PYTHON" - "$OUT" "$DOC" "$FIG" "$RUNS" "$PERIODS" <<'PYEOF'
import csv, math, os, sys

out, doc, fig, runs, periods = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
S = ("pragmatic", "optimistic", "baseline")


def load(name):
    with open(os.path.join(out, name + ".csv"), newline="") as f:
        rows = []
        for r in csv.DictReader(f):
            for k, v in list(r.items()):
                if k not in ("strategy", "source", "env", "scan", "note"):
                    r[k] = float(v) if v not in ("", None) else math.nan
            rows.append(r)
        return rows


def cdf(name):
    with open(os.path.join(out, name + "-cdf.csv"), newline="") as f:
        return [r for r in csv.DictReader(f)]


def pick(rows, strategy, **kw):
    for r in rows:
        if r["strategy"] == strategy and all(abs(r[k] - v) < 1e-9 for k, v in kw.items()):
            return r
    return None


def fmt(x, d=2):
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{d}f}"


def pct(x):
    return "–" if x is None or math.isnan(x) else f"{100 * x:.1f} %"


def frac_leq(cdfrows, strategy, col, th):
    """Fraction of samples <= th from the 0.5 %-step quantiles (conservative: the largest quantile
    level whose value is <= th)."""
    best = 0.0
    for r in cdfrows:
        if r["strategy"] == strategy and r[col] != "" and float(r[col]) <= th:
            best = max(best, float(r["percent"]) / 100)
    return best


modes = (("snap", "snapshot"), ("conc", "concurrent"))
R = {n: load(n) for n in ("fig6a-snap", "fig6a-conc", "fig6b-snap", "fig6b-conc", "thr2-snap", "thr2-conc",
                          "thr3-snap", "thr3-conc", "ctrl-dist", "ctrl-angle", "err-snap", "err-conc",
                          "err-model", "lead-const", "lead-straight",
                          "ext-fig6a-snap", "ext-fig6a-conc", "ext-err-snap", "ext-err-conc")}
for e in ("open", "hallway", "office", "home"):
    for c in ("calib", "model"):
        R[f"env-{c}-{e}"] = load(f"env-{c}-{e}")
rows = []  # (id, claim, paper, ours-snapshot, ours-concurrent, verdict-snap, verdict-conc)


def verdict_prob(ours, paper, approx=True):
    """'yes' within 5 percentage points of the paper's value; 'better' above that; 'no' below."""
    if ours is None or math.isnan(ours):
        return "–"
    if ours < paper - 0.05:
        return "no"
    if ours > paper + 0.05:
        return "better than claimed"
    return "yes"


def yn(b):
    return "yes" if b else "no"


# C1 Fig. 6(a): Pragmatic lowest mean distance at every v_L^max (v_F = 1.8 v_L)
def c1(mode):
    rs = R[f"fig6a-{mode}"]
    vls = sorted({r["vl_max_mps"] for r in rs})
    best = []
    for vl in vls:
        m = {s: pick(rs, s, vl_max_mps=vl)["d_mean_m"] for s in S}
        best.append((vl, min(m, key=m.get), m))
    n = sum(1 for _, b, _ in best if b == "pragmatic")
    at1 = next(m for vl, _, m in best if abs(vl - 1) < 1e-9)
    txt = (f"Pragmatic lowest at {n} of {len(vls)} v_L^max values (0.5–5 m/s); at 1 m/s: "
           f"P {at1['pragmatic']:.2f}, O {at1['optimistic']:.2f}, B {at1['baseline']:.2f} m")
    return txt, yn(n == len(vls)) if n in (0, len(vls)) else ("mostly" if n >= len(vls) / 2 else "no")


# C2: Baseline worst (Fig. 6 a-b)
def c2(mode):
    worst = {}
    tot = 0
    for name, key in ((f"fig6a-{mode}", "vl_max_mps"), (f"fig6b-{mode}", "vf_max_mps")):
        rs = R[name]
        for x in sorted({r[key] for r in rs}):
            m = {s: pick(rs, s, **{key: x})["d_mean_m"] for s in S}
            m = {s: v for s, v in m.items() if not math.isnan(v)}
            w = max(m, key=m.get)
            worst[w] = worst.get(w, 0) + 1
            tot += 1
    txt = "highest mean distance: " + ", ".join(f"{s.capitalize()} {worst.get(s, 0)}/{tot}" for s in S)
    return txt, yn(worst.get("baseline", 0) == tot) if worst.get("baseline", 0) in (0, tot) else "partly"


# C3/C4: Pragmatic best for 1.6 < ratio < 3, Optimistic best for ratio >= 3 (v_L^max = 1)
def c34(mode):
    rs = R[f"fig6b-{mode}"]
    mid, hi = [], []
    for r in sorted({r["vf_ratio"] for r in rs}):
        m = {s: pick(rs, s, vf_ratio=r)["d_mean_m"] for s in S}
        m = {s: v for s, v in m.items() if not math.isnan(v)}
        b = min(m, key=m.get)
        if 1.6 + 1e-9 < r < 3 - 1e-9:
            mid.append((r, b, m))
        elif r >= 3 - 1e-9:
            hi.append((r, b, m))
    nmid = sum(1 for _, b, _ in mid if b == "pragmatic")
    lo_p = sum(1 for _, _, m in mid if m["pragmatic"] < m["optimistic"])
    nhi = sum(1 for _, b, _ in hi if b == "optimistic")
    hi_o = sum(1 for _, _, m in hi if m["optimistic"] < m["pragmatic"])
    t3 = (f"ratio 1.7–2.9: Pragmatic best at {nmid}/{len(mid)} (better than Optimistic at {lo_p}/{len(mid)}); "
          "best: " + ", ".join(sorted({b for _, b, _ in mid})))
    t4 = (f"ratio 3–4: Optimistic best at {nhi}/{len(hi)} (better than Pragmatic at {hi_o}/{len(hi)}); "
          "best: " + ", ".join(sorted({b for _, b, _ in hi})))
    v3 = "yes" if nmid == len(mid) else ("Pragmatic beats Optimistic only" if lo_p == len(mid) else "no")
    v4 = "yes" if nhi == len(hi) else ("Optimistic beats Pragmatic only" if hi_o == len(hi) else "no")
    return (t3, v3), (t4, v4)


# C5: v_F = v_L is the worst setting (v_L^max = 1): the smallest feasible ratio has the largest mean
def c5(mode):
    rs = R[f"fig6b-{mode}"]
    out_ = []
    ok = True
    spread = 0.0
    for s in S:
        pts = sorted((r["vf_ratio"], r["d_mean_m"]) for r in rs if r["strategy"] == s and not math.isnan(r["d_mean_m"]))
        lo = pts[0]
        worst = max(pts, key=lambda p: p[1])
        ok = ok and worst[0] == lo[0]
        spread = max(spread, lo[1] / min(p[1] for p in pts) - 1)
        out_.append(f"{s[0].upper()}: {lo[1]:.2f} m at {lo[0]:g} vs min {min(p[1] for p in pts):.2f}")
    if ok and spread < 0.05:
        return "; ".join(out_), "yes, but by < 5 %"
    return "; ".join(out_), yn(ok)


# C6: fails for ratio <= 1.6 (P(d <= 5 m) < 0.95), the same above (means within 10 %)
def c6(mode):
    fails = []
    flat = []
    for vl, name in ((1, f"fig6b-{mode}"), (2, f"thr2-{mode}"), (3, f"thr3-{mode}")):
        rs = [r for r in R[name] if r["vf_ratio"] <= 2.4 + 1e-9]
        for s in S:
            low = [r for r in rs if r["strategy"] == s and r["vf_ratio"] <= 1.6 + 1e-9 and r["feasible"] == 1]
            high = [r for r in rs if r["strategy"] == s and r["vf_ratio"] > 1.6 + 1e-9 and r["feasible"] == 1]
            fails.append(sum(1 for r in low if r["p_within_dth"] < 0.95) == len(low) and
                         all(r["p_within_dth"] >= 0.95 for r in high))
            hm = [r["d_mean_m"] for r in high]
            flat.append(max(hm) <= 1.1 * min(hm))
    pmin = {}
    for vl, name in ((1, f"fig6b-{mode}"), (2, f"thr2-{mode}"), (3, f"thr3-{mode}")):
        low = [r for r in R[name] if r["vf_ratio"] <= 1.6 + 1e-9 and r["feasible"] == 1]
        pmin[vl] = min(r["p_within_dth"] for r in low)
    txt = ("lowest P(d ≤ 5 m) at ratio ≤ 1.6: " + ", ".join(f"v_L^max {vl}: {pct(p)}" for vl, p in pmin.items()) +
           f"; failure pattern in {sum(fails)}/{len(fails)} (v_L^max, strategy) pairs; "
           f"flat (±10 %) above 1.6 in {sum(flat)}/{len(flat)}")
    return txt, yn(all(fails)) if any(fails) == all(fails) else "partly"


# C7: fails if v_L^max > 3 (P < 0.95), C8: within 5 m with P ~ 1 for v_L^max <= 3
def c78(mode):
    rs = R[f"fig6a-{mode}"]
    p = {s: {r["vl_max_mps"]: r["p_within_dth"] for r in rs if r["strategy"] == s} for s in S}
    hi = {s: [v for vl, v in p[s].items() if vl > 3 + 1e-9] for s in S}
    lo = {s: min(v for vl, v in p[s].items() if vl <= 3 + 1e-9) for s in S}
    first_fail = {}
    for s in S:
        ff = [vl for vl, v in sorted(p[s].items()) if v < 0.95]
        first_fail[s] = ff[0] if ff else None
    t7 = ("first v_L^max with P(d ≤ 5 m) < 95 %: " +
          ", ".join(f"{s[0].upper()} {fmt(first_fail[s], 1) if first_fail[s] else 'none ≤ 5'}" for s in S) +
          f"; Pragmatic at 3.5 / 4 / 5 m/s: {pct(p['pragmatic'].get(3.5))} / {pct(p['pragmatic'].get(4.0))} / {pct(p['pragmatic'].get(5.0))}")
    def v7of(ff):
        if ff is None:
            return "no (no failure up to 5 m/s)"
        if 3 < ff <= 3.5 + 1e-9:
            return "yes"
        return ("no: later" if ff > 3 else "no: earlier") + f" (from {fmt(ff, 1)} m/s)"
    v7 = f"Pragmatic {v7of(first_fail['pragmatic'])}; Optimistic {v7of(first_fail['optimistic'])}"
    t8 = "min over v_L^max ≤ 3 m/s: " + ", ".join(f"{s[0].upper()} {pct(lo[s])}" for s in S)
    v8 = "yes" if lo["pragmatic"] >= 0.99 else "no"
    return (t7, v7), (t8, v8)


# C9-C12: error fractions (Pragmatic, pooled over v_L^max 0.5..3)
def cerr(mode):
    r = pick(R[f"err-{mode}"], "pragmatic")
    return {
        "d1": r["derr_within_1m"], "d15": r["derr_within_1_5m"], "a40": r["aerr_within_40deg"],
        "v1": r["verr_within_1mps"], "dmax": r["derr_max_m"],
    }


res = {m: {} for m, _ in modes}
for m, _ in modes:
    res[m]["c1"] = c1(m)
    res[m]["c2"] = c2(m)
    res[m]["c3"], res[m]["c4"] = c34(m)
    res[m]["c5"] = c5(m)
    res[m]["c6"] = c6(m)
    res[m]["c7"], res[m]["c8"] = c78(m)
    e = cerr(m)
    res[m]["c9"] = (pct(e["d1"]), verdict_prob(e["d1"], 0.90))
    res[m]["c10"] = (pct(e["d15"]) + f" (max {e['dmax']:.2f} m)", verdict_prob(e["d15"], 1.0))
    res[m]["c11"] = (pct(e["a40"]), verdict_prob(e["a40"], 0.80))
    res[m]["c12"] = (pct(e["v1"]), verdict_prob(e["v1"], 0.90))
em = cerr("model")

claims = [
    ("c1", "Fig. 6(a), VII-B", "For varying v_L^max at v_F^max = 1.8 v_L^max, the Pragmatic strategy has the lowest average distance (better than Optimistic and Baseline)", "Pragmatic best"),
    ("c2", "Fig. 6, VII-B", "The Baseline performs worst", "Baseline worst"),
    ("c3", "Table row 1, Fig. 6(b)", "Pragmatic performs best for 1.6 v_L^max < v_F^max < 3 v_L^max (v_L^max = 1 m/s)", "Pragmatic best"),
    ("c4", "Table row 1, Fig. 6(b)", "Optimistic performs best for v_F^max ≥ 3 v_L^max", "Optimistic best"),
    ("c5", "VII-B", "v_F^max = v_L^max gives the worst tracking", "worst at ratio 1"),
    ("c6", "VII-B", "For v_F^max ≤ 1.6 v_L^max tracking fails and the distance increases rapidly; above 1.6 the performance stays the same", "threshold 1.6"),
    ("c7", "Table row 2, VII-C", "ARREST fails if v_L^max > 3 m/s (D_th = 5 m)", "fails above 3 m/s"),
    ("c8", "Table row 3, VII-C", "For v_L^max ≤ 3 m/s and v_F^max = 1.8 v_L^max the TrackBot stays within 5 m with probability ≈ 100 %", "≈ 100 %"),
    ("c9", "Table row 4, Fig. 7(a)", "Absolute distance estimation errors < 1 m with probability ≈ 90 %", "≈ 90 %"),
    ("c10", "Table row 4, Fig. 7(a)", "… and < 1.5 m with probability ≈ 100 %", "≈ 100 %"),
    ("c11", "Table row 5, Fig. 7(b)", "Absolute angle estimation errors < 40° with probability ≈ 80 %", "≈ 80 %"),
    ("c12", "Table row 6, Fig. 7(c)", "Absolute speed estimation errors < 1 m/s with probability ≈ 90 %", "≈ 90 %"),
]

# ---- Section X-B ----------------------------------------------------------------------------------
cd = R["ctrl-dist"]
ca = R["ctrl-angle"]
xb = []
# X1: positive distance errors (under-estimation) more detrimental than negative ones
pairs = {s: [] for s in S}
for s in S:
    for r in cd:
        e = r["ctrl_dist_err_m"]
        if r["strategy"] == s and e > 1e-9:
            neg = pick(cd, s, ctrl_dist_err_m=-e)
            pairs[s].append(r["d_mean_m"] > neg["d_mean_m"])
x1 = ", ".join(f"{s[0].upper()} {sum(pairs[s])}/{len(pairs[s])}" for s in S)
x1v = "yes" if all(all(p) for p in pairs.values()) else ("mostly" if sum(map(sum, pairs.values())) >= 0.75 * sum(map(len, pairs.values())) else "no")
xb.append(("x1", "Positive distance errors (d − d^e > 0, under-estimation) are more detrimental than negative ones",
           "yes", f"mean distance at +e above that at −e for {x1}", x1v))
# X2: an optimal (possibly non-zero) average distance error exists
opt = {}
for s in S:
    rs = [r for r in cd if r["strategy"] == s]
    b = min(rs, key=lambda r: r["d_mean_m"])
    opt[s] = (b["ctrl_dist_err_m"], b["d_mean_m"], pick(cd, s, ctrl_dist_err_m=0.0)["d_mean_m"])
xb.append(("x2", "There is an optimal average distance error; it depends on v_L^max and the angle error",
           "optimum exists", "; ".join(f"{s[0].upper()}: best at {opt[s][0]:+g} m ({opt[s][1]:.2f} m vs {opt[s][2]:.2f} at 0)" for s in S),
           "yes (an optimum exists; dependence on v_L^max not studied; " + ("non-zero for " + ", ".join(s for s in S if abs(opt[s][0]) > 1e-9) if any(abs(opt[s][0]) > 1e-9 for s in S) else "at 0 for all") + ")"))
# X3: zero angle error is best
aopt = {s: min((r for r in ca if r["strategy"] == s), key=lambda r: r["d_mean_m"])["ctrl_angle_err_deg"] for s in S}
xb.append(("x3", "The best tracking is obtained with zero average angle error", "at 0°",
           ", ".join(f"{s[0].upper()} best at {aopt[s]:g}°" for s in S), yn(all(v == 0 for v in aopt.values()))))
# X4: tolerates up to 5 m average distance error and 45 deg average angle error
tol_d = {s: [r["ctrl_dist_err_m"] for r in cd if r["strategy"] == s and r["p_within_dth"] >= 0.95] for s in S}
tol_a = {s: max([r["ctrl_angle_err_deg"] for r in ca if r["strategy"] == s and r["p_within_dth"] >= 0.95] or [math.nan]) for s in S}
def span(v):
    return f"[{min(v):+g}, {max(v):+g}] m" if v else "none"
def x4ok(s):
    return max(tol_d[s], default=0) >= 5 - 1e-9 and min(tol_d[s], default=0) <= -5 + 1e-9 and tol_a[s] >= 45
xb.append(("x4", "ARREST tolerates up to 5 m average distance error and 45° average absolute angle error (here: P(d ≤ 5 m) ≥ 95 %)",
           "5 m, 45°",
           "; ".join(f"{s[0].upper()}: distance errors {span(tol_d[s])}, angle errors up to {tol_a[s]:g}°" for s in S),
           "yes" if all(x4ok(s) for s in S) else ", ".join(f"{s.capitalize()} {yn(x4ok(s))}" for s in S)))


def env_table():
    lines = ["| environment | observations | strategy | P(d ≤ 5 m) | mean distance (m) | dist. error < 1 m | angle error < 40° | speed error < 1 m/s | predict-only periods |",
             "|---|---|---|---|---|---|---|---|---|"]
    for e in ("open", "hallway", "office", "home"):
        for c in ("calib", "model"):
            for s in S:
                r = pick(R[f"env-{c}-{e}"], s)
                lines.append(f"| {e} | {'calibration samples' if c == 'calib' else 'channel model'} | {s} | {pct(r['p_within_dth'])} | "
                             f"{fmt(r['d_mean_m'])} | {pct(r['derr_within_1m'])} | {pct(r['aerr_within_40deg'])} | "
                             f"{pct(r['verr_within_1mps'])} | {pct(r['predict_only_frac'])} |")
    return "\n".join(lines)


def lead_table():
    lines = ["| Leader | ratio 1.0 | 1.2 | 1.4 | 1.6 | 1.8 | 2.0 |", "|---|---|---|---|---|---|---|"]
    for name, what in (("fig6b-snap", "default: speed U[0.5, 1]·v_L^max, turns 30 %, reversals 5 %"),
                       ("lead-const", "always at v_L^max, same turns"),
                       ("lead-straight", "always at v_L^max, straight line")):
        for s in S:
            cells = []
            for ratio in (1.0, 1.2, 1.4, 1.6, 1.8, 2.0):
                r = pick(R[name], s, vf_ratio=ratio)
                cells.append("infeasible" if r is None or r["feasible"] == 0 else f"{r['d_mean_m']:.2f} m, {pct(r['p_within_dth'])}")
            lines.append(f"| {what}, {s} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


total_periods = int(sum(r["steps"] for rs in R.values() for r in rs if r["feasible"] == 1 and not math.isnan(r["steps"])))
md = []
md.append("# Reproduction of the paper's emulation results (Section VII, Section X-B)\n")
md.append("Generated by `make reproduce` (`scripts/reproduce.sh`); do not edit by hand. Every number below comes "
          f"from `arrest-emulate` (docs/emulation.md) with its default settings unless a study varies one: "
          f"{runs} runs × {periods} periods of δt = 1 s per setting and strategy, seeds 1–{runs}, the same Leader "
          f"paths and channel randomness for every strategy ({total_periods:,} emulated periods in all); the calibration trace `traces/open-calib.csv` "
          "(synthetic, line of sight) as the Section VII-A sample pool; gains solved for every setting. "
          "The emulator and the library were not tuned to the paper's numbers: where ours differ, the "
          "difference is reported and explained below.\n")
md.append("Two readings of the paper's timing are run side by side. **snapshot** (the tool's default, the "
          "Section VII-A method as written): each period's sweep is synthesised for the configuration "
          "C = (d, θ_rel) at the decision instant. **concurrent** (`--scan concurrent`, Section IV: \"within δt "
          "the TrackBot executes one set of movement control decisions while it also scans RSSI for the "
          "next\"): every sample of the sweep sees the geometry at the moment the antenna passed that bin, "
          "while both robots moved over the last period.\n")
md.append("Verdicts: probabilities agree (\"yes\") when within 5 percentage points of the paper's value; "
          "orderings must hold at every point of the grid; failure means P(d ≤ 5 m) < 95 %.\n")
md.append("## Summary table and Fig. 6\n")
md.append("| # | where | claim | paper | ours: snapshot (default) | holds? | ours: concurrent scan | holds? |")
md.append("|---|---|---|---|---|---|---|---|")
for cid, where, text, paper in claims:
    a, va = res["snap"][cid]
    b, vb = res["conc"][cid]
    md.append(f"| {cid.upper()} | {where} | {text} | {paper} | {a} | **{va}** | {b} | {vb} |")
md.append("")
md.append(f"With the channel model instead of calibration samples (`--channel model --env open`, snapshot): distance "
          f"errors < 1 m {pct(em['d1'])}, < 1.5 m {pct(em['d15'])}, angle errors < 40° {pct(em['a40'])}, speed errors "
          f"< 1 m/s {pct(em['v1'])}.\n")
md.append("## Section X-B: controlled estimation errors\n")
md.append("v_L^max = 1 m/s, v_F^max = 1.8 m/s; observations d^m = d − e_d, e_d ~ N(mean, |mean|²), θ^m = θ + e_θ, "
          "e_θ ~ N(0, (A·√(π/2))²) so that E|e_θ| = A (docs/emulation.md), fed through `arrest_tracker_step_obs`.\n")
md.append("| # | claim | paper | ours | holds? |")
md.append("|---|---|---|---|---|")
for cid, text, paper, ours, v in xb:
    md.append(f"| {cid.upper()} | {text} | {paper} | {ours} | **{v}** |")
md.append("")
md.append("## Figures\n")
for svg, cap in (("fig6a-distance-vs-vl", "Fig. 6(a): mean distance vs v_L^max at v_F^max = 1.8 v_L^max"),
                 ("fig6b-distance-vs-vf", "Fig. 6(b): mean distance vs v_F^max at v_L^max = 1 m/s"),
                 ("threshold-distance-vs-ratio", "The failure threshold: mean distance vs v_F^max/v_L^max for v_L^max = 1, 2, 3 m/s"),
                 ("p-within-vs-vl", "P(d ≤ 5 m) vs v_L^max at v_F^max = 1.8 v_L^max"),
                 ("error-cdfs", "Fig. 7: CDFs of the absolute estimation errors (Pragmatic, v_L^max ≤ 3 m/s, pooled)"),
                 ("controlled-errors", "Section X-B: mean distance vs controlled distance and angle errors")):
    md.append(f"![{cap}](figures/{svg}.svg)\n\n*{cap}.*\n")
md.append("## By environment (v_L^max = 1 m/s, v_F^max = 1.8 m/s, snapshot)\n")
md.append("Calibration samples from `traces/<env>-calib.csv`, or the channel model's preset for the environment "
          "(docs/channel-model.md; the tracker is calibrated on the same file either way).\n")
md.append(env_table() + "\n")
md.append("## The Leader's speed profile and the failure threshold (v_L^max = 1 m/s, snapshot)\n")
md.append("Mean distance and P(d ≤ 5 m) for three Leader models; the paper does not specify its random paths.\n")
md.append(lead_table() + "\n")

# ---- where ours differ, and why ---------------------------------------------------------------
V = {m: {k: v[1] for k, v in res[m].items()} for m, _ in modes}
f6a = {m: {s: pick(R[f"fig6a-{m}"], s, vl_max_mps=1.0)["d_mean_m"] for s in S} for m, _ in modes}
pp = {m: {vl: pick(R[f"fig6a-{m}"], "pragmatic", vl_max_mps=vl)["p_within_dth"] for vl in (3.0, 3.5, 5.0)} for m, _ in modes}
po_ = {m: {vl: pick(R[f"fig6a-{m}"], "optimistic", vl_max_mps=vl)["p_within_dth"] for vl in (3.0, 3.5, 4.0)} for m, _ in modes}
md.append("## Where ours differ from the paper, and why\n")
md.append("The explanations below were written from this table; the verdicts and numbers are recomputed by every run. "
          "If a verdict changes after a change to the library or the emulator, re-read them.\n")
# the calibration pool's bias: each distance's mean sweep power against the pairwise fit (Section VII-A)
def calib_residuals(path):
    sw = {}
    for line in open(path):
        if line.startswith("#") or line.startswith("t_s"):
            continue
        f = line.rstrip("\n").split(",")
        k = int(f[1])
        a = sw.setdefault(k, [0.0, 0, {}, 0.0])
        a[2].setdefault(float(f[2]), []).append(int(f[3]))
        a[3] = float(f[7])
    pts = []
    for k, (_, _, bins, d) in sorted(sw.items()):
        pts.append((d, sum(sum(v) / len(v) for v in bins.values()) / len(bins)))
    etas = [(pi - pj) / (10 * math.log10(dj / di)) for i, (di, pi) in enumerate(pts) for (dj, pj) in pts[i + 1:] if dj != di]
    eta = sum(etas) / len(etas)
    pref = sum(p + 10 * eta * math.log10(d) for d, p in pts) / len(pts)
    by = {}
    for d, p in pts:
        by.setdefault(d, []).append(p - (pref - 10 * eta * math.log10(d)))
    return eta, {d: sum(v) / len(v) for d, v in sorted(by.items())}


ceta, cres = calib_residuals("traces/open-calib.csv")
worst_d = max(cres, key=lambda d: abs(cres[d]))
if V["snap"]["c9"] != "yes" or V["snap"]["c11"] != "yes":
    md.append(f"* **Estimation errors far smaller than the paper's (C9–C11, snapshot).** The Section VII-A method draws every "
              "sample of a sweep independently from the calibration pool and adds independent N(0, 2) noise, so the per-sweep "
              "shadowing and the per-sweep multipath phases of the measured sweeps are averaged away: the sweep mean of ~190 "
              "samples with σ² ≈ 4 + 2 dB² has a standard error of about 0.2 dB, i.e. ~2 % of the distance. What remains is "
              "mainly the bias of each calibration distance's samples against the fitted path loss (η = "
              f"{ceta:.2f}; mean sweep power minus the fit: " + ", ".join(f"{d:g} m {r:+.1f} dB" for d, r in cres.items()) +
              f" in `traces/open-calib.csv`, 3 sweeps per distance), which biases the distance observations near {worst_d:g} m "
              f"by up to {100 * (10 ** (abs(cres[worst_d]) / (10 * ceta)) - 1):.0f} %, and the filter's lag. The TrackBot also "
              f"stays close (mean {f6a['snap']['pragmatic']:.2f} m for Pragmatic at v_L^max = 1 m/s), and distance errors scale "
              "with distance. Our calibration traces are synthetic and line of sight; the paper's were measured in cluttered "
              "indoor and outdoor spaces. The channel model keeps the per-sweep processes and gives larger errors "
              f"({pct(em['d1'])} within 1 m in the open preset, much less in the office preset, see *By environment*). With "
              f"the scan taken while the robots move (concurrent) the errors are of the paper's order or larger "
              f"({res['conc']['c9'][0]} within 1 m, {res['conc']['c11'][0]} within 40°): the geometry changes during the "
              "revolution, which is also the paper's explanation for its angle errors above 40° (\"random direction changes "
              "in the Leader's movements\").\n")
if V["snap"]["c2"] != "yes":
    md.append("* **The Baseline is not the worst (C2).** The library's Baseline (Section VII-B, docs/model.md point 15) turns "
              "to the observed bearing and drives min(v_F^max, d^m/δt): with accurate observations and v_F^max ≥ v_L^max it "
              "arrives where the Leader was, so the distance settles at about one period of Leader travel (≈ 0.75·v_L^max·δt with "
              f"our Leader; {f6a['snap']['baseline']:.2f} m at 1 m/s). The Optimistic LQG assumes a static Leader and keeps "
              f"a steady lag ({f6a['snap']['optimistic']:.2f} m), the paper's own explanation of its weakness at higher speeds. "
              "The paper attributes the Baseline's poor showing to the basic correlation and the missing speed adaptation; with our "
              "line-of-sight calibration pool the basic correlation is as accurate as the weighted method, so only the second "
              "reason is left, and it does not hurt a pursuit that re-aims every second.\n")
clamp = {s: {r["vf_ratio"]: r["clamp_high_frac"] for r in R["fig6b-snap"] if r["strategy"] == s and r["feasible"] == 1} for s in S}
pm = [r["d_mean_m"] for r in R["fig6b-snap"] if r["strategy"] == "pragmatic" and r["feasible"] == 1]
pspread = 100 * (max(pm) / min(pm) - 1)
# concurrent: the smallest ratio from which on Optimistic beats Pragmatic at every grid point
cross = None
for r in sorted({r["vf_ratio"] for r in R["fig6b-conc"]}, reverse=True):
    o, q = pick(R["fig6b-conc"], "optimistic", vf_ratio=r), pick(R["fig6b-conc"], "pragmatic", vf_ratio=r)
    if q["feasible"] == 1 and o["d_mean_m"] < q["d_mean_m"]:
        cross = r
    else:
        break
if V["snap"]["c6"] != "yes" or V["snap"]["c4"] != "yes":
    md.append("* **No failure threshold at v_F^max = 1.6 v_L^max, and no benefit from a faster TrackBot (C4, C6, snapshot).** "
              "Keeping up with our Leader needs a speed of about v_L. The speed command v_F = v_L^e + v_rel^e is limited to "
              "v_F^max (periods with the limit active at ratio 1.2 / 1.4 / 1.8: " +
              "; ".join(f"{s.capitalize()} {' / '.join(pct(clamp[s].get(r, math.nan)) for r in (1.2, 1.4, 1.8))}" for s in S) +
              f"), yet the mean distance hardly changes: Pragmatic's varies by {pspread:.0f} % over ratios 1.1–4. The Optimistic gains depend on v_L^max only (Q_d = 10·v_L^max, Σ_WW^Op constant), so once "
              "the limit is inactive the Optimistic results do not depend on v_F^max at all; the Pragmatic Σ_WW contains "
              "(v_F^max)², but its effect is small here. Even a Leader that always moves at v_L^max in a straight line "
              "(*Leader's speed profile* table) does not make the distance grow at v_F^max = v_L^max: it stays near its initial "
              "value. A collapse below 1.6·v_L^max needs a TrackBot that cannot use its full speed, e.g. if turning took part of "
              "each δt, or a Leader faster than v_L^max; the paper describes neither, and we add neither.\n")
if V["conc"]["c4"] != "no" or V["conc"]["c1"] != "yes":
    md.append("* **The concurrent scan reproduces the mechanism the paper gives for Optimistic beating Pragmatic (C1, C4).** "
              "When the sweep is taken while both robots move, the observations lag and the Pragmatic strategy, which adds the "
              "observed Leader speed to the LQR's command, overshoots past the Leader and oscillates around it; the faster the "
              "TrackBot, the worse (Fig. 6(b), dashed). Optimistic then beats Pragmatic from a ratio of " + (f"{cross:g}" if cross else "–") + " on (the paper: "
              "from 3), but the Baseline beats both, and Pragmatic no longer wins in Fig. 6(a).\n")
if V["snap"]["c7"] != "yes":
    md.append(f"* **No sharp failure above 3 m/s (C7).** With the snapshot scan P(d ≤ 5 m) of the Pragmatic strategy falls "
              f"gradually: {pct(pp['snap'][3.0])} at 3 m/s, {pct(pp['snap'][3.5])} at 3.5 m/s, {pct(pp['snap'][5.0])} at 5 m/s; "
              f"with the concurrent scan it is already {pct(pp['conc'][3.0])} at 3 m/s. The Optimistic strategy, whose lag grows "
              "with the Leader's speed, does fail just above 3 m/s with the snapshot scan ("
              f"{pct(po_['snap'][3.0])} at 3 m/s, {pct(po_['snap'][3.5])} at 3.5, {pct(po_['snap'][4.0])} at 4). The paper's "
              "3 m/s lies between our two timing models; with δt = 1 s and D_th = 5 m the Leader's own travel per period (up to v_L^max·δt) eats into the "
              "margin in both.\n")
md.append("* **What the paper leaves open, and we chose** (docs/emulation.md): the Leader's random paths (speed uniform in "
          "[0.5, 1]·v_L^max, a turn of up to ±90° with probability 0.3 and a full reversal with probability 0.05 per period, "
          "no walls), the initial distance (3 m, random bearing), the timing of the scan (the two models above), the loss "
          "model of the interpolation (lost slots of the calibration sweeps are drawn like samples), and the truth against "
          "which v_L^e is scored (the Leader's velocity over the coming period, projected on the line of sight at the scan).\n")


# ---- the extended tracker beside the paper's ----------------------------------------------------
def side_by_side():
    vls = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
    runs_ = (("paper (`--paper`)", ""), ("extended (default)", "ext-"))
    lines = ["## The extended tracker beside the paper's (extension beyond the paper)\n",
             "The claims above are measured on the paper's tracker (`--paper`). Here the same settings "
             "(v_F^max = 1.8 v_L^max, seeds 1–" + str(runs) + ") run with the tracker's defaults as well "
             "(docs/model.md: motion compensation of the sweep, robust filter, following behaviour with a "
             "stand-off of d* = 1 m; the mean distances include the stand-off), both scan timings. "
             "Errors are pooled over v_L^max = 0.5–3 m/s (Pragmatic); *lowest mean* counts the v_L^max values "
             "0.5–5 m/s at which Pragmatic has the lowest mean distance of the three strategies.\n",
             "| tracker | scan | P(d ≤ 5 m), v_L^max " + " / ".join(f"{v:g}" for v in vls) +
             " m/s | dist. error < 1 m | angle error < 40° | speed error < 1 m/s | Pragmatic lowest mean |",
             "|---|---|---|---|---|---|---|"]
    means = []
    for tname, pre in runs_:
        for m, mname in modes:
            fa = R[f"{pre}fig6a-{m}"]
            e = pick(R[f"{pre}err-{m}"], "pragmatic")
            ps = " / ".join(pct(pick(fa, "pragmatic", vl_max_mps=v)["p_within_dth"]) for v in vls)
            allv = sorted({r["vl_max_mps"] for r in fa})
            best = 0
            for v in allv:
                mm = {s: pick(fa, s, vl_max_mps=v)["d_mean_m"] for s in S}
                best += min(mm, key=mm.get) == "pragmatic"
            lines.append(f"| {tname} | {mname} | {ps} | {pct(e['derr_within_1m'])} | "
                         f"{pct(e['aerr_within_40deg'])} | {pct(e['verr_within_1mps'])} | "
                         f"{best} / {len(allv)} |")
            for s in S:
                means.append(f"| {tname} | {mname} | {s} | " +
                             " | ".join(fmt(pick(fa, s, vl_max_mps=v)["d_mean_m"]) for v in allv) + " |")
    allv = sorted({r["vl_max_mps"] for r in R["fig6a-snap"]})
    lines.append("\nMean distance (m) per strategy and v_L^max (m/s):\n")
    lines.append("| tracker | scan | strategy | " + " | ".join(f"{v:g}" for v in allv) + " |")
    lines.append("|---|---|---|" + "---|" * len(allv))
    lines.extend(means)
    return "\n".join(lines) + "\n"


md.append(side_by_side())
open(doc + ".tmp", "w").write("\n".join(md))
PYEOF
mv "$DOC.tmp" "$DOC"
# FOLLOW_STUDY=1 (make reproduce): the following behaviour's studies and figures, an extension
# beyond the paper, appended (scripts/follow-study.sh, scripts/follow-figures.sh)
if [ "${FOLLOW_STUDY:-0}" = 1 ]; then
    sh scripts/follow-figures.sh "$EMU" "$FIG" >&2
    { echo; sh scripts/follow-study.sh "$EMU" "$OUT/follow"; } > "$DOC.follow"
    cat "$DOC.follow" >> "$DOC" && rm -f "$DOC.follow"
fi
echo "reproduce: wrote $DOC ($(( $(date +%s) - start )) s in all)" >&2
