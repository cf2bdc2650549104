#!/usr/bin/python3
"""Regenerate the seed corpora of the fuzz targets under test/fuzz/corpus/ (docs/reliability.md).

    /usr/bin/python3 test/fuzz/make_corpus.py [BINDIR]      (from the repository root)

Text targets get small slices of the shipped files: traces/*.csv (a few sweeps, every k-th row),
traces/pattern-model.csv, gains/*.problem. The binary targets get little programs in the
format their harness reads (test/fuzz/fuzz_link.c, fuzz_tracker.c), built from the frames of
test/vectors/hdlc_vectors.h' generator conventions (an independent HDLC/CRC implementation
below). fuzz_lcmlog gets LCM event logs written by BINDIR/arrest-replay --lcm-log (default
build/bin) from a slice of traces/open-sparse.csv: no network is used (--lcm-log alone never
creates an LCM instance). Every file stays below 8 KB.
"""
import os
import shutil
import struct
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, "test", "fuzz", "corpus")
BINS = 200


def out_dir(name):
    d = os.path.join(OUT, name)
    if os.path.isdir(d):
        shutil.rmtree(d)
    os.makedirs(d)
    return d


def write(d, name, data):
    if isinstance(data, str):
        data = data.encode()
    assert len(data) <= 8192, (name, len(data))
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def trace_slice(path, sweeps, every=1, limit=7000, keep_comments=True):
    """Header plus the rows of the first `sweeps` sweeps, every `every`-th row of each."""
    lines = open(os.path.join(ROOT, path)).read().splitlines(True)
    out = []
    header = None
    seen = []
    count = {}
    for ln in lines:
        if ln.startswith("#"):
            if keep_comments and header is None and len(out) < 2:
                out.append(ln[:200].rstrip("\n") + "\n")
            continue
        if header is None:
            header = ln
            out.append(ln)
            cols = ln.strip().split(",")
            si = cols.index("sweep")
            continue
        s = ln.split(",")[si]
        if s not in count:
            if len(seen) == sweeps:
                break
            seen.append(s)
            count[s] = 0
        count[s] += 1
        if (count[s] - 1) % every == 0:
            out.append(ln)
    text = "".join(out)
    while len(text.encode()) > limit:
        out.pop()
        text = "".join(out)
    return text


def fcs16(data):
    """CRC-16/X.25, bitwise (independent of src/firmware/hdlc.c)."""
    crc = 0xFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ 0x8408 if crc & 1 else crc >> 1
    return crc ^ 0xFFFF


def hdlc_frame(kind, seq, payload=b""):
    ctrl = {0: (seq << 1) | 0x10, 1: (seq << 5) | 0x01, 2: (seq << 5) | 0x09}[kind]
    body = bytes([0xFF, ctrl]) + payload
    f = fcs16(body)
    body += bytes([f & 0xFF, f >> 8])
    out = bytearray([0x7E])
    for b in body:
        if b in (0x7E, 0x7D):
            out += bytes([0x7D, b ^ 0x20])
        else:
            out.append(b)
    out.append(0x7E)
    return bytes(out)


def link_data(ctr, msg, syn=False, nonce=0x11111111):
    """A data frame with the link header of arrest/link.h: flags (SYN), counter, nonce."""
    hdr = struct.pack("<BHI", 1 if syn else 0, ctr & 0xFFFF, nonce)
    return hdlc_frame(0, ctr & 7, hdr + msg)


def link_ack(kind, ctr, nonce=0x11111111):
    """An ACK (kind 1) or RESYNC (kind 2) naming frame ctr of session nonce."""
    return hdlc_frame(kind, ctr & 7, struct.pack("<HI", ctr & 0xFFFF, nonce))


def raw_ops(data):
    """fuzz_link ops 0..2 carrying raw line bytes: op = ((n - 1) << 3) | 0, n <= 32."""
    out = bytearray()
    for i in range(0, len(data), 32):
        chunk = data[i:i + 32]
        out.append(((len(chunk) - 1) << 3) | 0)
        out += chunk
    return bytes(out)


def rssi_msg(sweep_id, index, flags, rssi, lqi, t):
    return struct.pack("<BBHHBhBI", 1, 3, sweep_id, index, flags, rssi, lqi, t)


def link_corpus():
    d = out_dir("link")
    hdr = bytes([0x0D, 50, 0, 10])  # 5 retries, NACK on, rto 51 ms, boot nonce 0, scan 300 ms
    # a stream of good RSSI records in data frames, ACKs and NACKs, clock ticks between
    stream = bytearray()
    for i in range(6):
        stream += link_data(i, rssi_msg(1, (i * 37) % BINS, 1, -60 - i, 200, 1000 + i), i == 0)
    stream += link_data(3, rssi_msg(1, 3, 1, -60, 200, 1003))  # a replay: refused
    stream += link_ack(1, 0, 0) + hdlc_frame(2, 1) + link_ack(2, 0, 0)
    write(d, "records", hdr + raw_ops(bytes(stream)) + bytes([5, 0x40, 0x00]))
    # the same with line damage: a flipped bit, an abort (7D 7E), a runt, a bad address, noise
    dmg = bytearray(link_data(0, rssi_msg(1, 5, 1, -70, 100, 7), True))
    dmg[5] ^= 0x04
    noisy = (b"\x11\x22" + bytes(dmg) + b"\x7E\x01\x02\x7E" + b"\x7E\xFF\x7D\x7E" +
             link_data(1, b"\x7E\x7D\x7E") +
             bytes([0x7E, 0xFE, 0x10, 0x00, 0x00, 0x7E]) + bytes(range(40)))
    write(d, "damaged", hdr + raw_ops(noisy))
    # every message id once, through op 4 (the harness encodes the frame), then an overlong frame
    prog = bytearray(hdr)
    for mid in range(1, 8):
        size = {1: 7, 2: 3, 3: 12, 4: 2, 5: 5, 6: 8, 7: 10}[mid]
        prog += bytes([4 | ((mid - 1) << 3)]) + bytes(range(1, size + 1))
        prog += bytes([0, mid & 7, 0])
    prog += raw_ops(b"\x7E\xFF\x10" + bytes(80) + b"\x7E")
    write(d, "messages", bytes(prog))
    # outgoing sends, a failing UART, ACK of the outstanding frame, timeouts and retries
    prog = bytearray(hdr)
    prog += bytes([6 | (10 << 3)]) + bytes([7]) + raw_ops(link_ack(1, 0, 0))
    prog += bytes([6 | (3 << 3)]) + bytes([5, 0x60, 0x00]) * 8
    write(d, "sends", bytes(prog))
    write(d, "timed", timed_seed(hdr))


def timed_seed(hdr):
    """TIME_RESP answers (the clock estimate), then untagged-step records binned by their time,
    10 ms clock ticks (op 5) between them; a second answer far off (a restarted radio)."""
    stream = bytearray(raw_ops(link_data(0, struct.pack("<BBHII", 1, 9, 0, 0, 5000), True)))
    for i in range(1, 12):
        rec = rssi_msg(1, i, 0, -50 - i, 200, 5000 + 10 * i - 3)
        stream += raw_ops(link_data(i, rec)) + bytes([5, 10, 0x00])
    stream += raw_ops(link_data(4, struct.pack("<BBHII", 1, 9, 1, 100, 90), True, 0x22222222))
    return hdr + bytes(stream)


def tracker_corpus():
    d = out_dir("tracker")
    # header: c0 (strategy | method << 2 | metric << 4 | refine << 5 | comp << 6 | mpc << 7), c1
    # (k - 1 | spacing << 3), eps byte, seed u32, eta byte, pref byte
    def head(strategy, method, mpc=0, comp=0, refine=0):
        c0 = strategy | (method << 2) | (refine << 5) | (comp << 6) | (mpc << 7)
        return bytes([c0, 2 | (5 << 3), 10]) + struct.pack("<I", 7) + bytes([64, 160])

    def leader(beta, power, gap=0, phase=0, speed=40, obstacle=0):
        return bytes([2 | (obstacle << 3), speed, beta, power, gap, phase])

    for strategy in range(3):
        body = b"".join(leader(128 + 3 * n, 120 - n, gap=0x45 if n % 3 else 0) for n in range(20))
        write(d, "leader-%d" % strategy, head(strategy, 2) + body)
    # a mix: sparse arbitrary samples, stuck RSSI, floor/saturation, external observations,
    # predict-only periods, reported turns, MPC with obstacles
    body = bytearray()
    for n in range(12):
        body += leader(100 + n, 110, gap=0xE7, phase=n, obstacle=n % 2)
        body += bytes([0, 40, 6]) + bytes([(k * 33) % 256 for k in range(24)])
        body += bytes([3, 40, 0]) + bytes([3, 40, 255])
        body += bytes([4, 40]) + struct.pack("<HH", 3000 + 100 * n, 40000)
        body += bytes([6, 40]) + bytes([7, 0, 120])
    write(d, "mixed", head(1, 2, mpc=1, comp=1, refine=1) + bytes(body))
    body = bytearray()
    for n in range(10):
        body += bytes([5, 0x80]) + struct.pack("<fff", 1e30, 2.0, float("nan"))
        body += bytes([2, 0x80]) + struct.pack("<f", 3.4e38) + bytes([20, 100, 0, 0])
        body += bytes([0x87, 0]) + struct.pack("<f", float("inf"))
    write(d, "extremes", head(0, 0) + bytes(body))


def main():
    bindir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "bin")
    d = out_dir("trace")
    write(d, "open-track", trace_slice("traces/open-track.csv", 4, every=8))
    write(d, "office-sparse", trace_slice("traces/office-sparse.csv", 5, every=4))
    write(d, "home-track", trace_slice("traces/home-track.csv", 3, every=12))
    write(d, "minimal", "t_s,sweep,angle_deg,rssi_dbm\n0,0,-180,-50\n0.1,0,0,-40\n1,1,90,-45\n")
    write(d, "recorder-lqi", "t_s,sweep,angle_deg,rssi_dbm,lqi\n1734567890.995,0,-180.0,-50,180\n"
                             "1734567890.999,0,-178.2,-51,179\n1734567891.004,1,-176.4,-49,181\n")
    write(d, "crlf-bom", "\ufeff# c\r\nsweep,t_s,rssi_dbm,angle_deg,obstacle\r\n"
                         "3,0.5,-61,-179.9,1\r\n3,0.6,-62,179.9,1\r\n")
    d = out_dir("calib")
    for env in ("open", "office", "home", "hallway"):
        write(d, env + "-calib", trace_slice("traces/%s-calib.csv" % env, 4, every=25))
    write(d, "two-distances", "t_s,sweep,angle_deg,rssi_dbm,true_d_m\n0,0,0,-40,1\n"
                              "0.1,0,90,-50,1\n1,1,0,-50,3\n1.1,1,-90,-60,3\n")
    d = out_dir("pattern")
    pat = open(os.path.join(ROOT, "traces", "pattern-model.csv")).read()
    write(d, "model", pat)
    lines = pat.splitlines(True)
    write(d, "coarse", "angle_deg,gain_db\n" + "".join(
        ln for ln in lines[3:] if ln.split(",")[0].lstrip("-").isdigit()
        and int(ln.split(",")[0]) % 15 == 0))
    write(d, "two-points", "# two points\ngain_db,angle_deg\n-3,-180\n0,180\n")
    d = out_dir("gains")
    for f in sorted(os.listdir(os.path.join(ROOT, "gains"))):
        if f.endswith(".problem"):
            write(d, f[:-8], open(os.path.join(ROOT, "gains", f)).read())
    write(d, "scalar", "design scalar-example\nA 1 1\n1\nB 1 1\n-1\nC eye 1\nQ diag 1\n1\n"
                       "H eye 1\nS_ZZ eye 1\nS_WW eye 1\n")
    write(d, "diag2", "A diag 2\n0.9 1.1\nB 2 1\n1\n1\nC 1 2\n1 0\nQ eye 2\nH eye 1\n"
                      "S_ZZ diag 2\n1 0\nS_WW 1 1\n2  # comment\n")
    link_corpus()
    tracker_corpus()
    d = out_dir("lcmlog")
    replay = os.path.join(bindir, "arrest-replay")
    with tempfile.TemporaryDirectory() as tmp:
        tr = os.path.join(tmp, "t.csv")
        with open(tr, "w") as f:
            f.write(trace_slice("traces/open-sparse.csv", 2, every=6))
        for name, extra in (("estimates", []), ("sweeps", ["--publish-sweeps"])):
            log = os.path.join(tmp, name + ".lcm")
            subprocess.run([replay, "--eta", "2", "--pref", "-40", "--lcm-log", log] + extra + [tr],
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            data = open(log, "rb").read()
            if name == "sweeps":
                # keep the first event on each channel: a Sweep is ~3.4 kB
                data = data[:8192]
            write(d, name, data)


if __name__ == "__main__":
    main()
