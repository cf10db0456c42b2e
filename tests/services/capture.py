#!/usr/bin/env python3
"""Counts what crosses one network interface (AF_PACKET, needs root) and
which of the given byte strings appear in any frame, until STOP_FILE exists
or SECONDS pass; then writes a JSON summary. The security test uses it to
show that a run's names and topics are on the wire in plain text without
DDS Security and nowhere with it.

  capture.py IFACE OUT_JSON STOP_FILE SECONDS MARKER...

A MARKER "hex:0011..." is the bytes it spells (e.g. a double as it goes on
the wire), any other the text itself.
"""
import json
import os
import socket
import struct
import sys
import time

iface, out_json, stop_file, seconds = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
names = sys.argv[5:]
markers = [bytes.fromhex(m[4:]) if m.startswith("hex:") else m.encode() for m in names]
sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))  # every protocol
sock.bind((iface, 0))
# A receive buffer large enough for a whole run: with the default (about
# 200 kB, a few hundred frames) a capture that lost the CPU for a moment on
# a loaded machine dropped frames, and once all that held a marker (ctest
# -j2, 2026-12-18). SO_RCVBUFFORCE (33) passes rmem_max as root; the kernel's
# own count of dropped frames is reported (PACKET_STATISTICS).
SO_RCVBUFFORCE, SOL_PACKET, PACKET_STATISTICS = 33, 263, 6
try:
    sock.setsockopt(socket.SOL_SOCKET, SO_RCVBUFFORCE, 256 << 20)
except OSError:
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 256 << 20)
rcvbuf = sock.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF)
sock.getsockopt(SOL_PACKET, PACKET_STATISTICS, 8)  # read (and so reset) the counters before the run
sock.settimeout(0.2)
frames = 0
total = 0
udp_frames = 0
hits = {n: 0 for n in names}
# The first frames that held each marker, for whoever reads a failure.
examples = {n: [] for n in names}
# Ready: the caller waits for this file before it starts the services.
open(out_json + ".ready", "w").close()
deadline = time.monotonic() + seconds
while time.monotonic() < deadline and not os.path.exists(stop_file):
    try:
        frame = sock.recv(65536)
    except socket.timeout:
        continue
    frames += 1
    total += len(frame)
    # Ethernet + IPv4 (+ UDP, protocol 17): count the frames DDS uses.
    if len(frame) > 23 and frame[12:14] == b"\x08\x00" and frame[23] == 17:
        udp_frames += 1
    for n, m in zip(names, markers):
        if m in frame:
            hits[n] += 1
            if len(examples[n]) < 2:
                examples[n].append(frame[:600].decode("latin-1"))
# struct tpacket_stats: packets delivered, packets dropped (buffer full).
_, dropped = struct.unpack("II", sock.getsockopt(SOL_PACKET, PACKET_STATISTICS, 8))
json.dump({"interface": iface, "frames": frames, "bytes": total, "udp_frames": udp_frames, "hits": hits,
           "kernel_drops": dropped, "receive_buffer_bytes": rcvbuf, "examples": examples},
          open(out_json, "w"), indent=1)
