# tonus-retuner (services/retuner, docs/services-control.md, law: docs/admittance.md). Every
# field optional: these are the defaults. Units in the comments.

servo_rate_hz: 1000.0       # Hz, Retuner::Step rate: the passivity condition is per step (1 kHz)
publish_every: 10           # steps per controller/admittance sample: 100 Hz; the robot interpolates
                            # linearly between samples (see docs/services-control.md)
# replay: a command every publish_every steps only | live: the loop also wakes on each arrival and
# publishes a step that took a new impedance at once (at most live_max_publish_hz), besides every
# publish_every-th step; the same exact check on every published set (docs/services-control.md
# "Replay and live mode"). --mode overrides it.
mode: replay
live_max_publish_hz: 250.0  # Hz, live mode: most commands per second for new impedances (<= servo)
robot_state_max_age_s: 0.1  # s, robot/state older than this is logged (monitoring only)
# Robot base -> arm base (shoulder) rotation (x, y, z, w), v_shoulder = R v_robot. Must equal
# posture.yaml's and stiffness.yaml's. The command is also published in the robot base frame
# (m_d_robot, d_d_robot, k_d_robot = R' A R; docs/admittance.md "Frames").
robot_base_to_shoulder_rotation: [0, 0, 0, 1]
# The measured link delay (docs/deployment-hosts.md): robot/state's age at arrival (system clock
# minus its stamp; hosts clock-synchronised) is added to retuner.stability.loop_delay_s by every
# stability check. The largest usable age of the last window counts; ages beyond max_plausible_s
# (recorded stamps, an unsynchronised clock) are ignored, and then the configured delay alone is used.
link_delay:
  enabled: true             # false: the configured loop delay only
  window_s: 1.0             # s, window of the largest age
  max_plausible_s: 0.2      # s, an older robot state is not a link delay
  clock_tolerance_s: 0.002  # s, ages down to -2 ms (clock offset) count as 0
  resolution_s: 0.0005      # s, the delay moves in 0.5 ms steps (each step re-runs the check)
retuner:
  # --- bounds of the published set (eigenvalues of the 3x3 matrices) ---
  d_min:                  10.0     # N s/m, least robot damping (relaxed arm: easy guiding)
  d_max:                  200.0    # N s/m, most robot damping; also the conservative (fallback) set
  m_min:                  2.0      # kg, least virtual mass (> 1.3 x arm endpoint mass)
  m_max:                  20.0     # kg, most virtual mass
  tau_min:                0.02     # s, least M_d/D_d (admittance bandwidth <= 50 rad/s)
  tau_max:                0.5      # s, most M_d/D_d (sluggish beyond)
  k_d:                    0.0      # N/m, constant isotropic virtual stiffness (0: hand guiding)
  # --- law (per principal axis of K_H) ---
  damping_ratio_target:   0.3      # 1, zeta of the coupled loop after the delay's damping loss
  tau_nominal:            0.05     # s, M_d = tau_nominal * D_d before the bounds
  mass_ratio_min:         1.3      # 1, M_d >= 1.3 M_H along each axis (neutral-type delay condition)
  human_damping_credit:   1.0      # 1, fraction of the arm's D_H counted in the law
  m_conservative:         8.0      # kg, M_d of the conservative set (tau = m / d_max)
  # --- smoothing and rate limits ---
  smoothing_tau_s:        0.03     # s, first-order smoothing of every parameter toward its target
  d_rate_max:             2000.0   # N s/m per s, max spectral-norm rate of D_d
  m_rate_max:             100.0    # kg/s, max spectral-norm rate of M_d (the passivity cap acts too)
  safety_rate_factor:     10.0     # 1, rate multiplier when stepping to safety
  passivity_fraction:     0.9      # 1, use at most this share of the passivity budget per step
  # --- fail-safe (staleness on the steady clock of arrival) ---
  stale_deadline_s:       0.1      # s, no valid estimate for longer -> fallback (10 estimate periods)
  resume_hold_s:          0.2      # s, valid estimates needed this long before adapting again
  max_future_stamp_s:     0.005    # s, (estimates are re-stamped on arrival: never triggers)
  # --- plausible estimate (outside: invalid -> fallback) ---
  k_h_max:                5000.0   # N/m, largest plausible stiffness eigenvalue
  k_h_min:                -50.0    # N/m, smallest tolerated eigenvalue (clamped to 0 in the law)
  d_h_max:                100.0    # N s/m, largest plausible damping eigenvalue
  m_h_max:                4.0      # kg, largest plausible mass eigenvalue
  asymmetry_max:          0.5      # 1, ||K - K'||_F / (2 ||K||_F) above this is invalid
  unmeasured_stiffness_floor: 2000.0  # N/m, least vertical (z) stiffness designed/checked for:
                                      # the planar calibration cannot see z (0 disables)
  unmeasured_stiffness_min: 300.0     # N/m, least vertical (z) stiffness checked for instead of the
                                      # estimate's unmeasured ~0 (an assumption; 0 keeps it)
  # --- the estimate's lag (docs/admittance.md §6): every set also passes for K_H grown by
  #     k_h_rate_max * estimate_lag_s = 475 N/m per eigenvalue (capped at k_h_max) ---
  k_h_rate_max:           2500.0   # N/m per s, bound on how fast the arm can stiffen (0 disables)
  estimate_lag_s:         0.19     # s, lag of the stiffness estimate behind the EMG
  # --- no chatter (docs/admittance.md §3): the law designs for an upper envelope of the checked
  #     arms (relaxing at k_h_release_rate) with headroom on the margin the check requires ---
  k_h_release_rate:       2500.0   # N/m per s, fastest relaxation of the design arm (0: no envelope)
  design_margin_headroom: 0.15     # 1, the law designs for T* >= (1 + 0.15) x 1.5 T
  stability:
    loop_delay_s: 0.03          # s, total actuation + measurement delay of the robot loop (per robot!)
    delay_margin_factor: 1.5    # 1, required delay margin T* >= 1.5 T (50 % delay uncertainty)
    max_hf_gain: 0.8            # 1, required M_H / M_d <= 0.8 along each axis
