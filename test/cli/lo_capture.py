"""lo_capture.py: capture every frame on the loopback interface of the current (private)
network namespace into a pcap file, with a raw AF_PACKET socket (tcpdump cannot drop its
privileges inside an unprivileged user namespace). Stops after SECONDS or on SIGTERM/SIGINT.

Usage: python3 lo_capture.py OUT.pcap SECONDS
Prints "lo_capture: N frames, B bytes, D dropped" on stderr at the end (D: frames the kernel
dropped because the socket's buffer was full, PACKET_STATISTICS; a capture that proves absence
needs D = 0). Only inside test/cli/netns.sh.
"""
import os
import signal
import socket
import struct
import sys
import time

ETH_P_ALL = 0x0003
SOL_PACKET = 263
PACKET_STATISTICS = 6


def main():
    out, seconds = sys.argv[1], float(sys.argv[2])
    if os.environ.get('ARREST_NETNS') != '1':
        sys.exit('lo_capture: run it inside test/cli/netns.sh only')
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 24)
    s.bind(('lo', 0))
    s.getsockopt(SOL_PACKET, PACKET_STATISTICS, 8)  # reading resets the counters
    s.settimeout(0.2)
    n = size = 0
    end = time.monotonic() + seconds
    with open(out, 'wb') as f:
        # pcap global header: magic, v2.4, tz 0, sigfigs 0, snaplen 262144, linktype 1 (Ethernet)
        f.write(struct.pack('<IHHiIII', 0xa1b2c3d4, 2, 4, 0, 0, 262144, 1))
        # readiness mark for the caller
        f.flush()
        print('lo_capture: capturing', file=sys.stderr, flush=True)
        while not stop and time.monotonic() < end:
            try:
                frame = s.recv(262144)
            except socket.timeout:
                continue
            except InterruptedError:
                continue
            t = time.time()
            f.write(struct.pack('<IIII', int(t), int((t % 1) * 1e6), len(frame), len(frame)))
            f.write(frame)
            n += 1
            size += len(frame)
    _, drops = struct.unpack('II', s.getsockopt(SOL_PACKET, PACKET_STATISTICS, 8))
    print('lo_capture: %d frames, %d bytes, %d dropped' % (n, size, drops), file=sys.stderr)


if __name__ == '__main__':
    main()
