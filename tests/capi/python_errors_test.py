#!/usr/bin/env python3
"""The Python module's error path: a failed C call raises StabnetError with
the C status and the library's message naming the call; timeouts are None,
bounded; nothing aborts. Usage: python_errors_test.py DOMAIN PARTITION (the
partition used is PARTITION-<pid>: two test suites at once never share it)"""

import ctypes
import os
import sys
import time

import stabnet

failures = []


def expect_error(what, code, words, f, *args):
    try:
        f(*args)
    except stabnet.StabnetError as e:
        ok = e.code == code and all(w in e.message for w in words)
        print("%s %s: %s" % ("ok  " if ok else "FAIL", what, e))
        if not ok:
            failures.append(what)
        return
    print("FAIL %s: no error raised" % what)
    failures.append(what)


domain, partition = int(sys.argv[1]), "%s-%d" % (sys.argv[2], os.getpid())
if stabnet.version() != "0.3.0":
    failures.append("version " + stabnet.version())
expect_error("domain 999", stabnet.E_INVALID_ARGUMENT, ["stabnet_participant_open", "domain_id"],
             stabnet.Participant, 999, partition, True)
with stabnet.Participant(domain=domain, partition=partition, local_only=True) as p:
    plant = p.plant("py-errors-plant")
    t0 = time.monotonic()
    got = plant.wait_run(timeout_s=0.3)
    waited = time.monotonic() - t0
    ok = got is None and 0.25 <= waited <= 2.0 and "no PREPARE for plant py-errors-plant" in stabnet.last_message()
    print("%s wait_run(0.3) -> %r after %.3f s: %s" % ("ok  " if ok else "FAIL", got, waited, stabnet.last_message()))
    if not ok:
        failures.append("timeout")
    expect_error("exchange before start", stabnet.E_STATE, ["stabnet_plant_exchange", "no run started"],
                 plant.exchange, stabnet.PlantState(), 0.1)
    stab = p.stabilizer("py-errors-stab", "none")
    expect_error("serve before accept", stabnet.E_STATE, ["stabnet_stabilizer_serve", "no run accepted"],
                 stab.serve, lambda s: 0.0, 0.1)
    expect_error("a missing scenario key", stabnet.E_NOT_FOUND, ["cosim.nothing"],
                 stabnet.scenario_number, "cosim: {timeout: 10}", "cosim.nothing")
    # A handle the library never issued, then a closed one.
    stray = stabnet.Plant.__new__(stabnet.Plant)
    stray._h = ctypes.c_void_p(12345)
    expect_error("a stray handle", stabnet.E_BAD_HANDLE, ["stabnet_plant_wait_run", "not a live stabnet_plant handle"],
                 stray.wait_run, 0.1)
    h = plant._h
    plant.close()
    closed = stabnet.Plant.__new__(stabnet.Plant)
    closed._h = h
    expect_error("a closed handle", stabnet.E_BAD_HANDLE, ["already closed"], closed.wait_run, 0.1)
print("%d failures" % len(failures))
sys.exit(1 if failures else 0)
