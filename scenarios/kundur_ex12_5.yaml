# Kundur, Power System Stability and Control, Example 12.5 (as 12.4 with the lead-lag PSS):
# field-circuit model, thyristor exciter KA = 200, TR = 0.02 s; circuit 2 out of
# service so that XE = 0.15 + 0.5 = 0.65 pu; P = 0.9, Q = 0.3, Et = 1.0.
# Saturation is frozen at the operating point, as in Kundur's linearisation.
name: kundur_ex12_5
description: Kundur Ex. 12.5, field-circuit model with AVR and lead-lag PSS, XE = 0.65 pu
frequency_Hz: 60

operating_point: {P: 0.9, Q: 0.3, Et: 1.0}   # pu on 2220 MVA

machine:
  model: FIELD_CIRCUIT
  MVA: 2220
  kV: 24
  H: 3.5        # s
  KD: 0         # pu
  Ra: 0.003     # pu
  Ladu: 1.65    # pu
  Laqu: 1.60    # pu
  Ll: 0.16      # pu
  Lfd: 0.153    # pu
  Rfd: 0.0006   # pu
  saturation: {Asat: 0.031, Bsat: 6.93, psiT1: 0.8, mode: frozen}

exciter:  {model: STATIC, KA: 200, TR: 0.02, Efd_max: 7.0, Efd_min: -6.4}
governor: {model: constant}
pss:      {model: CPSS, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, T3: 0, T4: 0, VSmax: 0.1, VSmin: -0.1}

network:
  transformer: {X: 0.15}
  circuits:
    - {X: 0.5}
    - {X: 0.93, in_service: false}

events:
  # a small mechanical power step to excite the electromechanical mode
  - {t: 1.0, type: pm_step, dP: 0.01}

simulation: {t_end: 10, output_step: 0.01, rtol: 1.0e-8, atol: 1.0e-10}
