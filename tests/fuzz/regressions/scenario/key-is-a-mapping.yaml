# The same with a mapping as a key, in a flow mapping of the network.
name: cosim_cpss_a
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
  load: {P: 0.2, {Q: 1}: 0.05}     # local load at the HV bus, constant impedance

events:
  - {t: 0.2, type: fault, location: hv_bus, R: 0, X: 0.5}
  - {t: 0.7, type: clear_fault}
  - {t: 8.0, type: load_step, dP_percent: 10, dQ_percent: 10}
simulation: {t_end: 15, output_step: 0.01}

# Lockstep co-simulation with the lead-lag CPSS as a separate stabilizer
# (stabnet run; docs/PROTOCOL.md). Same settings as Kundur Ex. 12.5.
cosim:
  exchange_step: 0.01          # s
  computation_delay_steps: 0
  output_limit: 1.0            # pu; |UPSS| beyond this is a bad value
  bad_value_policy: hold_zero
  timeout: 10                  # s without an answer aborts the run
  stabilizer: {kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, T3: 0, T4: 0, VSmax: 0.1, VSmin: -0.1}
