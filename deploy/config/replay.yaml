# tonus-replay configuration (every field optional; these are the defaults). Flags override.
# Meant for deploy/config/replay.yaml (the lead places shipped configs there).
speed: 1.0             # recording s per wall-clock s in real-time mode, > 0 (2 = twice as fast)
max_speed: false       # true: as fast as the subscribers take it (tonus_replay_lossless writers)
start_s: 0.0           # s after the recording's first stamp where the window starts, >= 0
end_s: -1.0            # s after the first stamp where the window ends (exclusive); < 0 = the end
loops: 1               # passes over the window; 0 = until SIGINT/SIGTERM (stamps shifted per loop)
wait_subscribers: 0    # matched readers every topic needs before the first sample; 0 = no wait
wait_timeout_s: 30.0   # s to wait for them, then exit 1 naming the topics
settle_s: 0.3          # s after matching before the first sample (the reader may not yet have
                       # matched our writer: its first reliable samples would need a resend)
ack_timeout_s: 60.0    # s to wait at the end for every reliable reader's acknowledgement
read:
  # (orientation rows with | |q| - 1 | > 1e-3 are rejected: the one tolerance of spec §2.4,
  #  core/quaternion.hpp, not configurable)
  imu_join_tolerance_us: 10000     # accel/gyro row joined to an orientation row within this [us]
  max_issues_kept: 1000            # corrupt rows listed with file:line (all are counted)
