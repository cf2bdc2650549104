#!/usr/bin/env python3
"""lcm_inject.py: hostile datagrams of LCM's UDP multicast format for arrest-listen --lcm.

An encoder of its own (struct, big endian, the field order of msg/arrest_estimate.lcm and
msg/arrest_sweep.lcm), independent of liblcm and of the C receiver; the type fingerprints are
read from an LCM event log that arrest-replay --lcm-log wrote (no network needed for that).

  lcm_inject.py send KIND EST_LOG SWEEP_LOG [GROUP PORT]
      KIND estimate | sweep: send the hostile datagrams of that channel's test to the group
      (default 239.255.76.67 7667, TTL 0) and print what a correct receiver must count:
      "refused=N undecodable=N malformed=N disordered=N" (the listener's stderr lines).
      NETWORK SAFETY: only inside the private network namespace (test/cli/netns.sh).
  lcm_inject.py corpus DIR EST_LOG SWEEP_LOG
      write the fuzz seed corpus of fuzz_lcmudp (records [sender][len16][datagram]).
"""
import math
import os
import socket
import struct
import sys

MAGIC_SHORT = 0x4C433032
MAGIC_LONG = 0x4C433033
LOG_MAGIC = 0xEDA1DA01
NAN = float("nan")
BINS = 200


def log_payloads(path):
    """{channel: first payload} of an LCM event log."""
    out = {}
    with open(path, "rb") as f:
        data = f.read()
    pos = 0
    while pos + 28 <= len(data):
        magic, _num, _ts, chlen, dlen = struct.unpack_from(">IqqII", data, pos)
        if magic != LOG_MAGIC:
            raise SystemExit("%s: not an LCM log at byte %d" % (path, pos))
        ch = data[pos + 28:pos + 28 + chlen].decode()
        out.setdefault(ch, data[pos + 28 + chlen:pos + 28 + chlen + dlen])
        pos += 28 + chlen + dlen
    return out


def ns(t):
    return int(t * 1e9) if math.isfinite(t) else 0


def estimate(fp, sweep_id=0, t_s=0.0, reals=None, n_valid=100, n_clusters=2, period=0,
             robot=0, has_truth=0, truth=(NAN, NAN, NAN)):
    """An arrest_msg.estimate_t: fingerprint, then the fields in declaration order."""
    r = [1.0] * 16 if reals is None else reals  # d_obs_m .. duration_s
    q = [10.0, 5.0, 0.5, 0.5, 0.0, 0.0, 1.0, 1.0, 2.0]  # mean_cluster_deg .. cost_mean
    b = fp + struct.pack(">iqqdi", robot, sweep_id, ns(t_s), t_s, period)
    b += struct.pack(">16d", *r) + struct.pack(">ii", n_valid, n_clusters)
    b += struct.pack(">9d", *q) + struct.pack(">iiii", 0, 0, 2, 1)
    b += struct.pack(">b3d3d", has_truth, *truth, NAN, NAN, NAN)
    return b


def sweep(fp, sweep_id=0, t_s=1.0, t_first=0.0, counts=None, first=-180.0, robot=0,
          v_f=0.0, turn=0.0, truth=(NAN, NAN, NAN), has_truth=0):
    """An arrest_msg.sweep_t with every bin at counts[k] samples of -60 dBm."""
    c = [1] * BINS if counts is None else counts
    sums = [-60 * k for k in c]
    means = [-60.0 if k > 0 else NAN for k in c]
    b = fp + struct.pack(">iqqddiddii", robot, sweep_id, ns(t_s), t_s, t_first, BINS,
                         first, 360.0 / BINS, sum(1 for k in c if k > 0), sum(c))
    b += struct.pack(">200i", *c) + struct.pack(">200i", *sums) + struct.pack(">200d", *means)
    b += struct.pack(">ddbb3d", v_f, turn, 0, has_truth, *truth)
    return b


def short(ch, payload, seq=1):
    return struct.pack(">II", MAGIC_SHORT, seq) + ch + b"\0" + payload


def frag(seq, size, off, no, n, body, ch=None):
    h = struct.pack(">IIIIHH", MAGIC_LONG, seq, size, off, no, n)
    return h + (ch + b"\0" if ch is not None else b"") + body


def fragments(ch, payload, seq, step=1400):
    """A message as LCM fragments it (fragment 0 carries the channel)."""
    parts = [payload[i:i + step] for i in range(0, len(payload), step)]
    return [frag(seq, len(payload), i * step, i, len(parts), p, ch if i == 0 else None)
            for i, p in enumerate(parts)]


def wire_hostile(ch):
    """Datagrams the wire layer must refuse (each counted once as refused)."""
    d = [
        # liblcm 1.3.1: offset + size wraps in 32 bits, its receive thread writes out of bounds
        frag(7, 100000, 0xFFFFFFF0, 0, 2, b"A" * 200, ch),
        frag(8, 3000, 0xFFFFFFF0, 1, 2, b"B" * 200),       # offset past the message
        frag(9, 3000, 2900, 1, 2, b"C" * 200),             # runs past the message's end
        frag(10, 3000, 0, 2, 2, b"D" * 100),               # fragment number >= count
        frag(11, 3000, 0, 0, 0, b"E" * 100, ch),           # no fragments
        frag(12, 0, 0, 0, 1, b"", ch),                     # empty message
        frag(13, 3000, 5, 0, 2, b"F" * 100, ch),           # fragment 0 not at offset 0
        short(b"A" * 200, b"\0" * 20),                     # channel longer than LCM allows
        struct.pack(">II", MAGIC_SHORT, 3) + ch,           # channel never terminated
        b"LC0", b"", struct.pack(">I", MAGIC_LONG) + b"\0" * 8,   # shorter than headers
        b"LC04" + b"\0" * 40,                              # unknown magic
    ]
    return d


def overlap_pair(ch):
    """Two fragments that overlap: the first is stored, the second refused (reassembly dropped)."""
    return [frag(20, 3000, 0, 0, 3, b"G" * 1500, ch), frag(20, 3000, 1000, 1, 3, b"H" * 1000)]


def estimate_set(fp, ch):
    """(datagrams, expected counts) of the Estimate channel's hostile test."""
    dg = wire_hostile(ch) + overlap_pair(ch)
    refused = len(wire_hostile(ch)) + 1
    bad_fp = estimate(b"\x12" * 8)
    good = estimate(fp)
    undec = [short(ch, bad_fp), short(ch, good[:-9]), short(ch, good + b"\0" * 4)]
    dg += undec
    # decodable but not what arrest-replay can print (R9)
    inf_r = [1.0] * 16
    inf_r[0] = math.inf
    nan_r = [1.0] * 16
    nan_r[13] = NAN
    bad_values = [estimate(fp, reals=inf_r), estimate(fp, reals=nan_r),
                  estimate(fp, n_valid=-5), estimate(fp, n_valid=65531),
                  estimate(fp, t_s=math.inf), estimate(fp, sweep_id=-3),
                  estimate(fp, sweep_id=3000000000), estimate(fp, has_truth=1,
                                                          truth=(math.inf, 0.0, 0.0))]
    dg += [short(ch, m, 30 + i) for i, m in enumerate(bad_values)]
    return dg, {"refused": refused, "undecodable": len(undec), "malformed": len(bad_values),
                "disordered": 0}


def sweep_set(fp, ch):
    """(datagrams, expected counts) of the Sweep channel's hostile test; every hostile Sweep
    comes before the real ones and must be refused, so the trace written is the real one."""
    dg = wire_hostile(ch) + overlap_pair(ch)
    refused = len(wire_hostile(ch)) + 1
    bad = [
        sweep(fp, counts=[65535] * BINS),          # R2: 13.1 M rows from one message
        sweep(fp, counts=[101] * BINS),            # 20,200 samples: more than a sweep holds
        sweep(fp, t_s=math.inf),                   # R4: times
        sweep(fp, t_s=NAN, t_first=NAN),
        sweep(fp, t_s=1.0, t_first=2.0),
        sweep(fp, sweep_id=-1),                    # R4: ids outside the trace's range
        sweep(fp, sweep_id=3000000000),
        sweep(fp, first=179.0),                    # R4: angle 197 degrees
        sweep(fp, first=-180.5),
        sweep(fp, turn=400.0), sweep(fp, v_f=math.inf),
        sweep(fp, has_truth=1, truth=(1e308, 0.0, 0.0)),
    ]
    seq = 100
    for m in bad:
        dg += fragments(ch, m, seq)
        seq += 1
    return dg, {"refused": refused, "undecodable": 0, "malformed": len(bad), "disordered": 0}


def fingerprints(est_log, sweep_log):
    e = log_payloads(est_log)["ARREST_ESTIMATE"][:8]
    s = log_payloads(sweep_log)["ARREST_SWEEP"][:8]
    return e, s


def send(kind, est_log, sweep_log, group="239.255.76.67", port=7667):
    if os.environ.get("ARREST_NETNS") != "1":
        raise SystemExit("lcm_inject.py: refusing to send outside the private network namespace"
                         " (test/cli/netns.sh)")
    fe, fs = fingerprints(est_log, sweep_log)
    dg, exp = (estimate_set(fe, b"ARREST_ESTIMATE") if kind == "estimate"
               else sweep_set(fs, b"ARREST_SWEEP"))
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    for d in dg:
        s.sendto(d, (group, int(port)))
    print(" ".join("%s=%d" % kv for kv in exp.items()))


def record(sender, d):
    return struct.pack(">BH", sender, len(d)) + d


def corpus(out, est_log, sweep_log):
    fe, fs = fingerprints(est_log, sweep_log)
    os.makedirs(out, exist_ok=True)
    seeds = {}
    de, _ = estimate_set(fe, b"ARREST_ESTIMATE")
    ds, _ = sweep_set(fs, b"ARREST_SWEEP")
    seeds["hostile-estimate"] = b"".join(record(i % 3, d) for i, d in enumerate(de))
    seeds["hostile-sweep"] = b"".join(record(i % 3, d) for i, d in enumerate(ds))
    seeds["estimates"] = b"".join(record(0, short(b"ARREST_ESTIMATE", estimate(fe, sweep_id=i,
                                                                              t_s=i)))
                                  for i in range(3))
    good = fragments(b"ARREST_SWEEP", sweep(fs), 1) + fragments(b"ARREST_SWEEP",
                                                               sweep(fs, 1, 2.0, 1.0), 2)
    seeds["sweeps"] = b"".join(record(0, d) for d in good)
    # two senders interleaved, one fragment reordered
    a = fragments(b"ARREST_SWEEP", sweep(fs, 5, 6.0, 5.0, robot=1), 9)
    b = fragments(b"ARREST_SWEEP", sweep(fs, 5, 6.0, 5.0, robot=2), 9)
    seeds["interleaved"] = (record(1, a[2]) + record(2, b[0]) + record(1, a[0]) +
                            record(2, b[1]) + record(1, a[1]) + record(2, b[2]))
    for name, data in seeds.items():
        with open(os.path.join(out, name), "wb") as f:
            f.write(data)


def main(argv):
    if len(argv) >= 4 and argv[0] == "send":
        send(argv[1], argv[2], argv[3], *argv[4:6])
    elif len(argv) == 4 and argv[0] == "corpus":
        corpus(argv[1], argv[2], argv[3])
    else:
        sys.stderr.write(__doc__)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
