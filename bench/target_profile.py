#!/usr/bin/env python3
"""Instructions by function of a Cortex-M3 profile image (bench/target_profile.sh).

Usage: target_profile.py SYMBOLS TRACE
SYMBOLS: `arm-none-eabi-nm -n --defined-only` of the image; TRACE: QEMU's `-singlestep -d
exec,nochain` log (one line per executed instruction). Counts the instructions between each
call of tic() and the next of toc(), reports the largest such window: by function, and with the
library helpers (libgcc's soft float, libm, memset, ...) charged to the library function that
called them.
"""
import bisect
import collections
import re
import sys

HELPER = re.compile(r'^(__|memset$|memcpy$|memmove$|[a-z0-9_]*f$|arrest_isfinite$)')
TRACE = re.compile(r'Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/')


def main():
    if len(sys.argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    syms = []
    with open(sys.argv[1]) as f:
        for line in f:
            parts = line.split()
            if len(parts) >= 3 and parts[1] in 'tTwW':
                syms.append((int(parts[0], 16), parts[2]))
    syms.sort()
    addrs = [a for a, _ in syms]
    where = {n: a for a, n in syms}
    if 'tic' not in where or 'toc' not in where:
        sys.stderr.write('target_profile: no tic/toc symbol (not a profile image)\n')
        return 1

    def name(pc):
        i = bisect.bisect_right(addrs, pc) - 1
        return syms[i][1] if i >= 0 else '?'

    windows = []
    on = False
    own = collections.Counter()
    charged = collections.Counter()
    last = '?'
    with open(sys.argv[2]) as f:
        for line in f:
            m = TRACE.search(line)
            if not m:
                continue
            pc = int(m.group(1), 16) & ~1
            if pc == where['tic']:
                on, own, charged, last = True, collections.Counter(), collections.Counter(), '?'
                continue
            if pc == where['toc'] and on:
                windows.append((sum(own.values()), own, charged))
                on = False
                continue
            if on:
                fn = name(pc)
                own[fn] += 1
                if HELPER.match(fn) and last != '?':
                    charged[last] += 1
                else:
                    last = fn
                    charged[fn] += 1
    if not windows:
        sys.stderr.write('target_profile: no measured window in the trace\n')
        return 1
    total, own, charged = max(windows, key=lambda w: w[0])
    print('target_profile: %d windows, the largest %d instructions' % (len(windows), total))
    print('  %-40s %9s %6s   %-34s %9s' % ('with helpers charged to the caller', 'instr', '%',
                                           'by function', 'instr'))
    a = charged.most_common(25)
    b = own.most_common(25)
    for i in range(max(len(a), len(b))):
        left = ' ' * 57
        if i < len(a):
            left = '%-40s %9d %5.1f%%' % (a[i][0], a[i][1], 100.0 * a[i][1] / total)
        right = '%-34s %9d' % b[i] if i < len(b) else ''
        print('  ' + left + '   ' + right)
    return 0


if __name__ == '__main__':
    sys.exit(main())
