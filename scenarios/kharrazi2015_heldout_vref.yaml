# Held-out validation case: a +0.05 pu step of the AVR voltage reference at
# 0.2 s (no fault): a small disturbance that enters at the PSS's summing point.
# The plant of the study scenarios (kharrazi2015_a.yaml: GENROU, static exciter
# KA = 200, TGOV1, double circuit with a local load). Held out: no training or
# identification run (kharrazi2015_training.yaml, kharrazi2015_identification.yaml)
# has this disturbance or operating point, and neither do the study's (a), (b), (c);
# the experiment lists it under validation.held_out. The orchestrator replaces the
# embedded CPSS with the stabilizer under test.
name: kharrazi2015_heldout_vref
description: "Held-out: +0.05 pu step of the AVR voltage reference at 0.2 s"
frequency_Hz: 60

operating_point: {P: 0.9, Q: 0.3, Et: 1.0}   # pu on 2220 MVA

machine:
  model: GENROU
  MVA: 2220
  kV: 24
  H: 3.5        # s
  KD: 0         # pu
  Ra: 0.003     # pu
  Xd: 1.81      # pu
  Xq: 1.76
  Xdp: 0.30
  Xqp: 0.65
  Xdpp: 0.23
  Xqpp: 0.25
  Xl: 0.16
  Tdop: 8.0     # s
  Tqop: 1.0
  Tdopp: 0.03
  Tqopp: 0.07
  saturation: {Asat: 0.031, Bsat: 6.93, psiT1: 0.8}

exciter:  {model: STATIC, KA: 200, TR: 0.02, Efd_max: 7.0, Efd_min: -6.4}
governor: {model: TGOV1, R: 0.05, T1: 0.5, VMAX: 1.2, VMIN: 0.0, T2: 3.0, T3: 10.0, Dt: 0}
pss:      {model: CPSS, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, T3: 0, T4: 0, VSmax: 0.1, VSmin: -0.1}

network:
  transformer: {X: 0.15}
  circuits:
    - {X: 0.5}
    - {X: 0.93}
  load: {P: 0.2, Q: 0.05}     # local load at the HV bus, constant impedance

events:
  - {t: 0.2, type: vref_step, dV: 0.05}
simulation: {t_end: 10, output_step: 0.01}
