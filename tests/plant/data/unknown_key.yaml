# Kundur, Power System Stability and Control, Example 12.3:
# field-circuit model, constant field voltage (no AVR), circuit 2 out of
# service so that XE = 0.15 + 0.5 = 0.65 pu; P = 0.9, Q = 0.3, Et = 1.0.
# Saturation is frozen at the operating point, as in Kundur's linearisation.
name: kundur_ex12_3
description: Kundur Ex. 12.3, field-circuit model, constant Efd, XE = 0.65 pu
frequency_Hz: 60

operating_point: {P: 0.9, Q: 0.3, Et: 1.0}   # pu on 2220 MVA

machine:
  model: FIELD_CIRCUIT
  MVA: 2220
  kV: 24
  H: 3.5        # s
  KD: 0         # pu
  Hh: 3
  Ra: 0.003     # pu
  Ladu: 1.65    # pu
  Laqu: 1.60    # pu
  Ll: 0.16      # pu
  Lfd: 0.153    # pu
  Rfd: 0.0006   # pu
  saturation: {Asat: 0.031, Bsat: 6.93, psiT1: 0.8, mode: frozen}

exciter:  {model: none}
governor: {model: constant}
pss:      {model: none}

network:
  transformer: {X: 0.15}
  circuits:
    - {X: 0.5}
    - {X: 0.93, in_service: false}

events:
  # a small mechanical power step to excite the electromechanical mode
  - {t: 1.0, type: pm_step, dP: 0.01}

simulation: {t_end: 10, output_step: 0.01, rtol: 1.0e-8, atol: 1.0e-10}
