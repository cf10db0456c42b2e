# Training disturbance of the neural controller and of the tuned CPSS: a
# fault on a circuit (the held-out case faults circuit 2 at its middle and
# trips it), and a load decrease (the validation cases increase the load).
# The orchestrator replaces the embedded CPSS with the learning controller.
name: kharrazi2015_training_circuit
description: "Neural controller training disturbance: 150 ms bolted fault at 30 % of circuit 1 at 0.5 s, cleared without tripping, then a 5 % load decrease at 7 s"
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
  - {t: 0.5, type: fault, location: circuit, circuit: 1, position: 0.3}
  - {t: 0.65, type: clear_fault}
  - {t: 7.0, type: load_step, dP_percent: -5, dQ_percent: -5}
simulation: {t_end: 12, output_step: 0.01}
