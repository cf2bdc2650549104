"""pcap_values.py: how many of a replay's published values appear in plaintext in a capture.

Usage: python3 pcap_values.py CAPTURE.pcap REPLAY.csv float|double
For every row of arrest-replay's CSV, the d_est_m value as the Estimate message carries it (a
little-endian IEEE double: the float build's value widened exactly) is searched for in the raw
capture bytes; prints "FOUND of ROWS" on stdout. Used by test_security.sh: 0 under DDS Security
(payload encrypted), all of them without (the control that shows the search works).
"""
import csv
import struct
import sys


def main():
    cap, replay, real = sys.argv[1], sys.argv[2], sys.argv[3]
    with open(cap, 'rb') as f:
        data = f.read()
    with open(replay) as f:
        rows = list(csv.DictReader(f))
    found = 0
    for r in rows:
        v = float(r['d_est_m'])
        if real == 'float':
            v = struct.unpack('<f', struct.pack('<f', v))[0]
        if struct.pack('<d', v) in data:
            found += 1
    print('%d of %d' % (found, len(rows)))


if __name__ == '__main__':
    main()
