#!/usr/bin/env python3
"""bench_emulate.py: arrest-emulate's speed in emulated periods per second of CPU, on the four
workloads of docs/performance.md (the paper's tracker and the default one, each with the snapshot
and the concurrent scan; 10 runs x 500 periods at eight speed ratios, three strategies sharing the
draws: up to 120,000 periods each), RUNS times each, alternating with the previous version (BASE,
optional) so that the ratio means something on a shared machine. Also checks that the output does
not change from run to run and that `-j 2` writes the same bytes as `-j 1`.

A period is one step of one strategy's closed loop: the sum of "steps" over the feasible results
of the output. CPU time is user + system of the emulator (getrusage of the children); each run is
one process on one core, so periods per second of CPU is the speed per core. Prints medians, the
same-run ratio to BASE, and the verdict against 100,000 periods/s per core (every workload).

Usage: bench/bench_emulate.py EMU RUNS [BASE]     (run from the repository's top: the workloads
       read traces/open-calib.csv)
Exit status: 0 done (whatever the verdict); 1 a run failed, the output changed between runs, or
`-j 2` differs from `-j 1`; 2 bad usage.
"""
import json
import resource
import statistics
import subprocess
import sys
import time

TARGET = 100000.0
COMMON = ["--vf-ratio", "1:2.4:0.2", "--runs", "10", "--periods", "500"]
WORKLOADS = [
    ("--paper, snapshot scan", ["--paper", "-s", "optimistic,pragmatic,baseline"]),
    ("--paper, concurrent scan",
     ["--paper", "-s", "optimistic,pragmatic,baseline", "--scan", "concurrent"]),
    ("default tracker, snapshot scan", ["-s", "optimistic,pragmatic,blended"]),
    ("default tracker, concurrent scan",
     ["-s", "optimistic,pragmatic,blended", "--scan", "concurrent"]),
]


def fail(msg):
    print("bench-emulate: FAILED: " + msg)
    sys.exit(1)


def run(cmd):
    """(stdout, CPU seconds, wall seconds) of one run of cmd"""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, check=False)
    except OSError as e:
        fail("%s: %s" % (cmd[0], e.strerror))
    t1 = time.monotonic()
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        fail("%s exited %d: %s" % (" ".join(cmd), p.returncode,
                                   p.stderr.decode(errors="replace").strip()[:300]))
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return p.stdout, cpu, t1 - t0


def periods(out):
    """the emulated periods of an output: "steps" summed over the feasible results"""
    n = 0
    for line in out.decode().splitlines():
        rec = json.loads(line)
        if rec.get("feasible"):
            n += int(rec["steps"])
    return n


def main(argv):
    if len(argv) not in (3, 4) or not argv[2].isdigit() or int(argv[2]) < 1:
        print("usage: bench/bench_emulate.py EMU RUNS [BASE]", file=sys.stderr)
        return 2
    emu, runs = argv[1], int(argv[2])
    base = argv[3] if len(argv) == 4 and argv[3] else None
    print("bench-emulate: %s, %d runs each%s; workloads: %s" %
          (emu, runs, ", alternating with " + base if base else "", " ".join(COMMON)))
    worst = None
    for name, args in WORKLOADS:
        new_rate, base_rate, ratio = [], [], []
        first = None
        base_same = None
        n = 0
        for _ in range(runs):
            out, cpu, _wall = run([emu] + args + COMMON)
            if first is None:
                first = out
                n = periods(out)
                if n == 0:
                    fail("%s: no feasible result" % name)
            elif out != first:
                fail("%s: the output differs from the first run's" % name)
            new_rate.append(n / cpu)
            if base:
                bout, bcpu, _bwall = run([base] + args + COMMON)
                base_same = bout == first if base_same is None else base_same and bout == first
                base_rate.append(periods(bout) / bcpu)
                ratio.append(new_rate[-1] / base_rate[-1])
        med = statistics.median(new_rate)
        worst = med if worst is None else min(worst, med)
        line = "  %-34s %7d periods: median %8.0f periods/s of CPU (runs %s)" % (
            name, n, med, " ".join("%.0f" % r for r in new_rate))
        if base:
            line += "; previous %8.0f, ratio %.2fx (median of per-run ratios %.2fx), %s" % (
                statistics.median(base_rate), med / statistics.median(base_rate),
                statistics.median(ratio), "same bytes" if base_same else "output differs")
        print(line)
    # -j 2 runs the settings in two processes: the same bytes as -j 1
    name, args = WORKLOADS[2]
    one, _cpu1, wall1 = run([emu] + args + COMMON)
    two, _cpu2, wall2 = run([emu, "-j", "2"] + args + COMMON)
    if one != two:
        fail("%s: the output of -j 2 differs from -j 1's" % name)
    print("bench-emulate: %s with -j 2: the same bytes as -j 1; wall %.2f s against %.2f s (%.2fx)"
          % (name, wall2, wall1, wall1 / wall2 if wall2 > 0 else 0.0))
    print("bench-emulate: target >= %.0f periods/s of CPU per core on every workload: %s "
          "(slowest median %.0f)" % (TARGET, "met" if worst >= TARGET else "NOT met", worst))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
