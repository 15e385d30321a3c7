# tonus-damping (services/damping, docs/services-control.md). Every field optional: these are the
# defaults. Units in the comments.

# replay: a stiffness waits until posture and coactivation have passed its stamp (deterministic) |
# live: published at once with its posture and the newest coactivation, within
# max_coactivation_age_s either way (docs/services-control.md "Replay and live mode"). --mode
# overrides it.
mode: replay
# Damping table (spec §2.8, docs/identification.md). "" = deploy/config/damping_table.yaml of the
# source tree; --table FILE overrides this.
table: ""
lookup:
  space: hand       # hand: palm centre position (forward kinematics of the posture) [m];
                    # joint: joint vector [rad] (every table entry needs q_rad)
  k: 3              # nearest calibrated entries blended (3 span a triangle of the grid)
  power: 2.0        # inverse-distance weight exponent, w = 1 / d^power
  radius: 0.10      # m (rad in joint space): farther from every entry = outside the calibrated
                    # region: nearest entry, flagged extrapolated (one grid spacing)
arm:
  # Arm for the forward kinematics. from_calibration: take the lengths of the `calibration`
  # topic (the arm the stiffness was computed with) when one arrives; until then (or when
  # false) these, the spec §2.2 anthropometry of the thesis subject (1.635 m).
  from_calibration: true
  upper_arm_length: 0.30411   # m, l_u = 0.186 H
  forearm_length: 0.23871     # m, l_l = 0.146 H
  hand_length: 0.08829        # m, l_h = 0.5 x 0.108 H (wrist to palm centre)
pairing:
  # Each stiffness (stamped with its posture's stamp) is paired with the posture of the same
  # stamp and the newest coactivation at or before it (its level, hysteresis upstream), once both
  # streams have reached the stamp, or after max_hold_s of stiffness sensor time.
  max_hold_s: 0.2               # s
  max_coactivation_age_s: 0.1   # s, an older paired coactivation (live: older or newer) makes the
                                # impedance invalid
  pending_capacity: 64          # stiffness messages held at most
  posture_ring: 1024            # postures kept (20 s at 50 Hz: in a lossless replay the
                                # stiffness stream can lag the postures by the MVC phase, ~5 s)
  coactivation_ring: 4096       # coactivation samples kept (20 s at 200 Hz: in a lossless replay
                                # ~5 s of them arrive at once after the MVC phase, ahead of postures)
