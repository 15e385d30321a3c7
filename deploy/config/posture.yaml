# tonus-posture (services/posture, docs/services-sensing.md): myo/imu + robot/state -> arm/posture.
# Every field is optional; the values here are the defaults. Unknown keys are errors.

# The arm (segment lengths, spec §2.2) is not configured here: it is the calibration file's
# arm: block (tonus-posture --calibration FILE, default the shipped calibration.yaml; written for
# a new subject by `tonus subject init`, docs/subject.md), the one the stiffness service uses.
# An old arm: block here must equal the calibration's (checked at start, warned as redundant).

# replay: each upper-arm sample waits for the forearm sample and robot state of its stamp
# (deterministic: the same output at any replay speed) | live: paired at once with the newest
# forearm sample and the robot pose interpolated at its stamp (else the newest), ages bounded
# below and flagged (docs/services-sensing.md "Replay and live mode"). --mode overrides it.
mode: replay

# posture::PostureConfig (common/posture/config.hpp, docs/posture.md).
posture:
  # rad, q1..q7 held during the hold calibration: q_init (upper arm along +x, elbow 90 deg,
  # forearm along +y, horizontal), the synthesiser's calibration hold.
  reference_posture: [1.5707963267948966, 0, 1.5707963267948966, -1.5707963267948966,
                      -1.5707963267948966, 1.5707963267948966, 0]
  max_imu_age_ns: 100000000    # ns, armband sample older than this (vs the upper stamp): stale,
                               # posture invalid (5 periods of the 50 Hz IMU)
  max_robot_age_ns: 100000000  # ns, older robot state: wrist held at the reference (flagged)
  max_wrist_residual_rad: 0.26         # rad (15 deg), wrist IK misfit above: flagged (not sent)
  max_calibration_residual_rad: 0.087  # rad (5 deg), calibration rejected above (armband tilted
                                       # on the segment or the arm not at the reference)
  longitude_min_radius: 1.0e-9           # |(r_y, r_z)| below: q1 held (joint-1 singularity)
  shoulder_near_singular_radius: 0.087   # sin 5 deg: flag kPostureShoulderSingular below
  straight_arm_min_sine: 0.02            # |f x r| below (1.15 deg from straight): plane held
  straight_arm_plane_from_upper_twist: true  # held plane from the upper armband's twist
  handle_to_palm_rotation: [0, 0, 0, 1]      # (x, y, z, w) palm axes in the EE frame; replaced
                                             # by the hold calibration when robot states arrive
  handle_to_palm_translation: [0, 0, 0]      # m, palm centre in the EE frame (idem)
  robot_base_to_shoulder_rotation: [0, 0, 0, 1]  # (x, y, z, w): p_arm = R p_robot + t
  robot_base_to_shoulder_translation: [0, 0, 0]  # m, arm base frame (synthesiser: identity)

calibration:
  mode: hold      # hold: the first hold_s of each armband at reference_posture | fixed: below
  hold_s: 2.5     # s from each armband's first sample (the synthesiser holds q_init for 3 s;
                  # 0.5 s margin for a late start of one armband)
  min_hold_samples: 10            # per armband in the window (2.5 s at 50 Hz = 125): fewer, retry
  handle_to_palm_from_hold: true  # robot states in the hold calibrate handle_to_palm
  max_gravity_tilt_rad: 0.035     # rad (2 deg): hold rejected when an armband's mean
                                  # accelerometer is further from the up its orientation claims
                                  # (tilted world frame); no accelerometer: unchecked, warned
  check:  # second reference posture (docs/posture.md "Checking the calibration")
    mode: off  # off: hold only (applied, warned: a reversed band is not excluded; the bundled
               # session has no check hold) | window: the check posture below must confirm it
    # rad, q1..q7: q_init, upper arm lowered 40 deg, turned so the forearm points ~43 deg up
    posture: [1.5707963267948966, -0.7, 2.6707963267948966, -1.5707963267948966,
              -1.5707963267948966, 1.5707963267948966, 0]
    start_s: 8.0    # s after the hold window's start: the check window (synthesiser
    end_s: 10.0     # --check-hold 3: held 7.5..10.5 s)
    min_samples: 10             # per armband in the window; fewer: unresolved, not applied
    max_axis_error_rad: 0.052   # rad (3 deg): segment axis error at the check posture; above:
                                # rejected (a reversed band shows twice the inclination)
    min_inclination_rad: 0.52   # rad (30 deg): the posture must incline both segments this much
    max_spread_rad: 0.087       # rad (5 deg): a sample further from the mean: the arm moved,
                                # unresolved, not applied
  upper_arm: {heading_rad: 0, roll_rad: 0}  # fixed mode only: armband world heading about base
  forearm: {heading_rad: 0, roll_rad: 0}    # z and roll about the segment (synthesiser: upper
                                            # 0.6 / 0.2, forearm -0.9 / -0.3)

rates:
  imu_hz: 50      # Hz per armband, nominal (sizes the hold buffers only)
  robot_hz: 1000  # Hz, highest expected robot rate (sizes the hold buffer only)

pairing:
  max_wait_s: 1.0  # s of sensor time an upper-arm sample waits for the forearm sample and robot
                   # state of its stamp (cross-topic delivery skew: up to ~0.3 s measured in
                   # as-fast-as-possible replay); a robot stream further behind counts as
                   # silent. Costs latency only while a stream lags or has just stopped; <= 1.2.
  live_max_robot_age_s: 0.05  # s, mode live: an older robot pose (the newest, when the stream has
                              # not reached the upper stamp) is stale: wrist held at the reference,
                              # flagged stale_robot_state (5 periods of 100 Hz; <= 1)
