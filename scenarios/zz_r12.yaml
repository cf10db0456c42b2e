# The published experiment end to end (stabnet run, with no argument, runs
# this file): neural identifier and controller trained at the study's
# operating point, then the neural PSS compared with no PSS and the lead-lag
# CPSS on the study's three validation disturbances. docs/EXPERIMENTS.md
# explains every key.
experiment: kharrazi2015
description: >-
  Neural-network PSS (NARX identifier, time-delay controller trained through it) against the lead-lag CPSS
  on a SMIB (GENROU, static exciter KA = 200, TGOV1): (a) 500 ms fault at 0.2 s and +10 % load at 8 s,
  (b) 1 s fault, (c) 500 ms fault at full load.

identification:
  scenario: kharrazi2015_identification.yaml   # multisine added to the CPSS, faults and load steps, 200 s
  signal: {kind: multisine, band_low_Hz: 0.1, band_high_Hz: 3.0, min: -0.05, max: 0.05, sinusoids: 30, trials: 10}

identifier: {delays: 2, hidden: 10, restarts: 1, max_epochs: 1000}

controller:
  training: [kharrazi2015_training.yaml]
  # The operating points of every training run (the horizon-trained
  # controller's identification and training, the CPSS tuning): none of them
  # is a validation point (the study's cases are at P = 0.9 and 1.0, the
  # held-out ones at 0.7, 0.9 and 1.0; the report lists them).
  training_points: [{label: P0.8, set: {operating_point.P: 0.8}}, {label: P0.95, set: {operating_point.P: 0.95}}]
  episodes: 3
  umax: 0.1                 # pu, the NC's output limits +/- umax
  variants:
    # The neural PSS trained to work (docs/ANN.md "Trained over a horizon"):
    # networks at Ts = 20 ms, an identifier of speed, Pe and Vt increments
    # refined in free run, a controller on the washed-out speed (Tw = 1.4 s,
    # the CPSS's) that first imitates the tuned CPSS, also on its responses
    # to the training disturbances, and is then trained by the gradient of
    # the plant's own training-set ITAE along its recorded trajectories, the
    # identifier giving the derivatives (gradient: plant_trajectory) over
    # windows of 0.5 s (trajectory_window: 25 samples), each update kept only
    # if the plant's training-set ITAE falls and the loop keeps every mode
    # damped >= 0.1 (min_damping, the tuned CPSS's own constraint). An
    # imitation is tried again (up to 8 attempts) while its loop is damped
    # less, or its fit of the tuned CPSS on the imitation records' own
    # held-out block has an NRMSE above 0.1 (docs/ANN.md "A bound on the
    # imitation's fit": over nine seeds the three worst had started from
    # fits of 0.29-0.32).
    - {name: neural_horizon, method: horizon, sample_time: 0.02, horizon: 60, discount: 0.985, effort_weight: 0.01,
       imitate: cpss_tuned, epochs_per_round: 2, rounds: 12, backtracks: 3, max_epochs: 60, free_run_epochs: 20,
       speed_washout: 1.4, imitate_on_training_runs: true, gradient: plant_trajectory, trajectory_damping: 1,
       trajectory_window: 25, min_damping: 0.1, imitation_restarts: 7, imitation_max_u_nrmse: 0.1}

validation:
  scenarios: [kharrazi2015_a.yaml, kharrazi2015_b.yaml, kharrazi2015_c.yaml]   # the study's (a), (b), (c)
  # Held out: disturbances and operating points no identification or training
  # run has (the loader rejects a file that is also one of those).
  held_out:
    - kharrazi2015_heldout_trip.yaml   # bolted fault at the middle of circuit 2, cleared by tripping it
    - kharrazi2015_heldout_p07.yaml    # disturbance (a) at P = 0.7 pu
    - kharrazi2015_heldout_p10.yaml    # disturbance (a) at P = 1.0 pu
    - kharrazi2015_heldout_weak.yaml   # weak line (circuit reactances doubled), 200 ms fault
    - kharrazi2015_heldout_vref.yaml   # +0.05 pu Vref step
  stabilizers:
    - {name: none, kind: none}
    - {name: cpss, kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, T3: 0, T4: 0, VSmax: 0.1, VSmin: -0.1}
    - {name: cpss_tuned, kind: cpss, tune: {from: cpss, min_damping: 0.1, max_evaluations: 60}}   # K, T1, T2 tuned on controller.training
    # The industry's dual-input PSS2B (speed and electrical power), with the
    # CPSS's gain and lead-lag on its synthesised speed (scenarios/pss2b_a.yaml
    # says where each setting comes from).
    # A fault is not an input of the identifier: its residual is large while
    # a fault is on. The hold must outlast the longest fault to ride through
    # (1 s in (b)), else the supervisor hands over at every fault.
    - {name: neural_horizon, kind: ann, variant: neural_horizon, assurance: {residual_hold: 1.5}}

# What the report compares: ratios over the Kundur CPSS and the tuned CPSS,
# and the targets for the candidate (a name not among the stabilizers above
# gives no column).
report: {baseline: cpss, tuned_baseline: cpss_tuned, candidate: neural_horizon}

seeds: [1, 2, 3]
