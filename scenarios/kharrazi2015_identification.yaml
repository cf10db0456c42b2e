# Identification run of the neural identifier (NI): the study's operating
# point (the plant of scenario a, P = 0.9 pu); the identification signal
# (stabnet identify: a multisine 0.1-3 Hz within +/-0.05 pu by default) is
# added to UPSS for 200 s, giving 20,000 samples at the 10 ms exchange step.
#
# Disturbances during the record: a multisine alone moves the speed by a
# few 1e-3 pu, while the validation and training faults swing it by 2e-2
# pu; a network identified on the small range alone extrapolates there. So
# the record also holds faults and load steps of other sizes and times than
# the study's validation disturbance (a 500 ms fault at 0.2 s with a 10 %
# load step at 8 s), which stays unseen for an honest validation.
#
# Closed loop: without a PSS this plant is unstable (the high-gain static
# exciter gives the 1.3 Hz electromechanical mode zeta = -0.03; stabnet
# modal), so an open-loop excitation ends in a limit cycle set by the
# exciter's ceiling, not in a record of the plant near its operating point.
# The sampled CPSS therefore stays in the loop and the multisine is added to
# its output; the record holds the total UPSS, which is what the NARX model
# maps to speed.
name: kharrazi2015_identification
description: "NI identification run at the study's operating point: multisine added to the CPSS output, with faults and load steps"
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
pss:      {model: none}   # the sampled CPSS (cosim) plus the identification signal

network:
  transformer: {X: 0.15}
  circuits:
    - {X: 0.5}
    - {X: 0.93}
  load: {P: 0.2, Q: 0.05}     # local load at the HV bus, constant impedance

events:
  - {t: 20.0, type: fault, location: hv_bus, R: 0, X: 0.5}
  - {t: 20.15, type: clear_fault}
  - {t: 50.0, type: load_step, dP_percent: 5, dQ_percent: 5}
  - {t: 80.0, type: fault, location: hv_bus, R: 0, X: 0.5}
  - {t: 80.35, type: clear_fault}
  - {t: 110.0, type: load_step, dP_percent: -8, dQ_percent: -8}
  - {t: 140.0, type: fault, location: hv_bus, R: 0, X: 0.7}
  - {t: 140.8, type: clear_fault}
  - {t: 170.0, type: load_step, dP_percent: 12, dQ_percent: 12}
simulation: {t_end: 200, output_step: 0.01}

cosim:
  exchange_step: 0.01          # s: the networks' sample time
  # stabnet identify adds the excitation to this stabilizer's output
  stabilizer: {kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, T3: 0, T4: 0, VSmax: 0.1, VSmin: -0.1}
