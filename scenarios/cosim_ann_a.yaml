# Co-simulation version of study disturbance (a): 500 ms three-phase fault at 0.2 s, then a 10 % local load increase at 8 s
#
# Plant: Kundur's 2220 MVA, 24 kV, 60 Hz equivalent unit (four 555 MVA
# machines) as a subtransient GENROU model with saturation, a static exciter
# (KA = 200) and a TGOV1 governor, on the double-circuit SMIB network with a
# local load at the HV bus. The lead-lag CPSS (Kundur Ex. 12.5 settings) is
# embedded in the plant here; external stabilizers replace it with pss: none.
#
# Fault choice: a three-phase fault at the HV bus through a fault reactance
# Xf = 0.5 pu, applied at t = 0.2 s and removed without tripping a circuit.
# Why: with H = 3.5 s at P = 0.9-1.0 pu, a bolted fault at the HV bus lasting
# 500 ms or 1 s loses synchronism whatever the stabilizer (first swing; the
# critical clearing time of a bolted HV-bus fault is below 0.15 s), and a
# PSS cannot help the first swing. With Xf = 0.5 pu the faulted network still
# transfers most of the power, so the machine stays in synchronism with the
# CPSS in all three study disturbances (a, b, c) and the comparison is about
# damping, which is what the study compares. Checked by simulation: Xf = 0.3
# pu loses synchronism in (b) and (c); Xf = 0.5 pu keeps it in all three.
name: cosim_ann_a
description: "Study disturbance (a): 500 ms three-phase fault at 0.2 s, then a 10 % local load increase at 8 s"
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
pss:      {model: none}   # the CPSS runs as an external, sampled stabilizer (cosim)

network:
  transformer: {X: 0.15}
  circuits:
    - {X: 0.5}
    - {X: 0.93}
  load: {P: 0.2, Q: 0.05}     # local load at the HV bus, constant impedance

events:
  - {t: 0.2, type: fault, location: hv_bus, R: 0, X: 0.5}
  - {t: 0.7, type: clear_fault}
  - {t: 8.0, type: load_step, dP_percent: 10, dQ_percent: 10}
simulation: {t_end: 15, output_step: 0.01}

# Lockstep co-simulation with the neural PSS (docs/ANN.md). Train it first:
#   stabnet identify scenarios/kharrazi2015_identification.yaml --out out/identification.csv
#   stabnet train-identifier --data out/identification.csv --out out/model/identifier.json
#   stabnet train-controller --identifier out/model/identifier.json --scenario scenarios/cosim_cpss_a.yaml --out out/model
# then: stabnet run scenarios/cosim_ann_a.yaml (model is relative to this file).
cosim:
  exchange_step: 0.01          # s: must equal the networks' sample time
  computation_delay_steps: 0
  output_limit: 1.0
  bad_value_policy: hold_zero
  timeout: 10
  stabilizer:
    kind: ann
    model: ../out/model        # identifier.json + controller.json
    # The CPSS the supervisor hands over to (Kundur Ex. 12.5 settings).
    fallback: {K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, T3: 0, T4: 0, VSmax: 0.1, VSmin: -0.1}
    assurance:
      rate_limit: 5.0          # pu/s on UPSS
      supervisor: true
      residual_sigmas: 6       # hand over when |w - w^| > 6 sigma ...
      residual_hold: 0.5       # ... for 0.5 s
      envelope_margin: 1.0     # or w leaves the NI's training range widened by 100 % each side ...
      envelope_hold: 0.5       # ... for 0.5 s
      saturation_hold: 2.0     # or UPSS sits at a limit for 2 s
      transfer_time: 0.2       # s, bumpless transfer time constant
