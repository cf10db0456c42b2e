#!/usr/bin/env python3
"""Writes the shipped QoS profiles without the shared-memory transport in the
local profile, so that every sample crosses UDP on the loopback (where the
packet-loss test drops and the security test captures).

  udp_only_qos.py SHIPPED_QOS_XML OUT_XML
"""
import re
import sys

text = open(sys.argv[1]).read()
# The local profile's list of transports it uses, not the descriptor.
used = re.compile(r"(<userTransports>.*?)\s*<transport_id>stabnet_shm</transport_id>(.*?</userTransports>)", re.S)
out, n = used.subn(r"\1\2", text)
if n != 1:
    sys.exit("the shipped QoS file's local profile does not list stabnet_shm in userTransports once")
open(sys.argv[2], "w").write(out)
