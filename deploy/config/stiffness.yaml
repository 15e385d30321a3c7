# tonus-stiffness (services/stiffness, docs/services-control.md). Every field optional: these are
# the defaults. Units in the comments.

# replay: a posture waits until the coactivation stream has passed its stamp (deterministic) |
# live: estimated at once with the newest coactivation, within max_coactivation_age_s either way
# (docs/services-control.md "Replay and live mode"). --mode overrides it.
mode: replay
# Estimator: proposed (eq. 3.12, spec §2.6) or previous (eqs. 4.19-4.21, spec §2.7, for comparison;
# it uses the COC index of the coactivation message).
method: proposed
# Coefficients of the previous method (CSV as deploy/data/thesis_table_4_2.csv); "" = the
# thesis' Table 4.2 built in.
previous_table: ""
# Also publish the 6x6 stiffness (k6, has_6x6) from the 6x7 geometric Jacobian (spec §2.6 option).
compute_6x6: false
# f0 of G(q) (spec §2.3): false = 0 (the spec's default); true = the force of the latest
# robot/state at or before the posture stamp (handle on hand, rotated to the base frame when
# given in the sensor frame). A robot state older than max_wrench_age_s makes the estimate invalid.
use_robot_wrench: false
max_wrench_age_s: 0.05        # s (5 periods at 100 Hz)
# Robot base -> arm base (shoulder) rotation (x, y, z, w), v_arm = R v_robot: f0 is rotated by it.
# Must equal posture.yaml's robot_base_to_shoulder_rotation.
robot_base_to_shoulder_rotation: [0, 0, 0, 1]
# Calibration YAML to use instead of the `calibration` topic ("" = wait for the topic, which is
# transient local: a late-started service still gets it). --calibration FILE overrides this.
calibration_file: ""
pairing:
  # A posture is paired with the newest coactivation whose stamp is <= the posture's, and is
  # published once the coactivation stream has reached its stamp (then the choice is final and
  # does not depend on topic interleaving), or after max_hold_s of posture sensor time.
  max_hold_s: 0.2               # s, 10 posture periods at 50 Hz; bounds the added latency
  max_coactivation_age_s: 0.1   # s, an older paired coactivation (live: older or newer) makes the
                                # estimate invalid
  pending_capacity: 64          # postures held at most (50 Hz x 0.2 s = 10; room for bursts)
  coactivation_ring: 4096       # coactivation samples kept (20 s at 200 Hz: in a lossless replay
                                # ~5 s of them arrive at once after the MVC phase, ahead of postures)
  robot_state_ring: 512         # robot states kept for use_robot_wrench (0.5 s at 1 kHz)
