#!/usr/bin/env python3
"""The other side gone: a plant (a made-up swing, standard library only)
takes the run; after step 100 it tells the shell to kill the stabilizer
service (SIGKILL) and waits for it; the next exchange must come back empty
within its timeout, the message naming the step and the silent stabilizer,
and the plant ends the run as aborted with that message. On the way, at
step 50, a state whose time_s is not k h is refused.
Usage: python_gone_test.py DOMAIN PARTITION PLANT_ID STABILIZER_ID FLAG_DIR"""

import math
import os
import sys
import time

import stabnet

domain, partition, plant_id, stabilizer_id, flags = (int(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4],
                                                      sys.argv[5])
with stabnet.Participant(domain=domain, partition=partition, local_only=True) as p:
    plant = p.plant(plant_id)
    run = plant.wait_run(timeout_s=30.0)
    if run is None or not plant.start(timeout_s=30.0):
        print("FAIL no run: " + stabnet.last_message())
        sys.exit(1)
    h = run.exchange_step_s
    s = stabnet.PlantState()
    s.omega_pu, s.vt_pu, s.pe_pu = 1.0, 1.0, 0.9
    u = 0.0
    k = 0
    while k < 1000:
        s.step, s.time_s = k, k * h
        s.dw_pu = 1e-3 * math.sin(2 * math.pi * 1.2 * s.time_s)
        s.omega_pu = 1.0 + s.dw_pu
        if k == 50:
            # A state whose time is not k h (protocol 0.3.0) is refused, and
            # the run goes on with the right one.
            s.time_s = k * h + 1e-3
            try:
                plant.exchange(s, timeout_s=1.0)
                refused = "published"
            except stabnet.StabnetError as e:
                refused = str(e)
            if "not step x exchange step" not in refused:
                print("FAIL a state at t = k h + 1 ms: " + refused)
                sys.exit(1)
            print("ok   a state at t = k h + 1 ms refused: " + refused)
            s.time_s = k * h
        t0 = time.monotonic()
        u = plant.exchange(s, timeout_s=1.0)
        waited = time.monotonic() - t0
        if u is None:
            break
        if k == 100:
            open(os.path.join(flags, "kill"), "w").close()  # the shell kills the stabilizer now
            deadline = time.monotonic() + 20
            while not os.path.exists(os.path.join(flags, "killed")) and time.monotonic() < deadline:
                time.sleep(0.01)
        k += 1
    message = stabnet.last_message()
    ok = (u is None and k == 101 and 0.9 <= waited <= 3.0 and ("step %d" % k) in message and stabilizer_id in message)
    print("%s the stabilizer gone after step 100: exchange of step %d empty after %.2f s: %s" % (
        "ok  " if ok else "FAIL", k, waited, message))
    plant.finish(s, outcome="aborted", reason=message)
sys.exit(0 if ok else 1)
