# tonus-myo configuration (every field optional; these are the defaults). Flags override.
# docs/acquisition.md.
backend: bled112          # bled112 (the USB dongle); bluez is not in this version
port: /dev/ttyACM0        # the BLED112's serial device (or tonus-myo-emulator's --link)
upper_arm:
  address: "C0:FF:EE:00:00:01"   # armband 0; the default is the emulator's upper arm
forearm:
  address: "C0:FF:EE:00:00:02"   # armband 1; "none" = one armband only
bled112:
  connect_timeout_s: 3.0    # s for the link after connect_direct, then retry with backoff, > 0
  procedure_timeout_s: 2.0  # s for a response / procedure_completed, > 0
  backoff_initial_s: 0.25   # s before the first reconnection attempt, doubled per failure, > 0
  backoff_max_s: 5.0        # s, the backoff's bound, >= backoff_initial_s
stamps:                     # per-sample stamp reconstruction (myo/stamps.hpp)
  emg:
    window: 2000            # notifications in the drift fit (2 samples each: 20 s), 8..4096
    min_fit_points: 100     # notifications before the rate is fitted (nominal 200 Hz before)
    max_rate_error: 0.02    # fitted rate within nominal x (1 +- this)
    gap_periods: 3.0        # a notification later than this many periods is a gap
    slew: 0.02              # stamp offset change per sample, fraction of a period
  imu:
    window: 1000            # notifications (1 sample each: 20 s)
    min_fit_points: 50
    max_rate_error: 0.02
    gap_periods: 3.0
    slew: 0.02
status_period_s: 1.0        # s between status lines in the log
duration_s: 0.0             # s to run, 0 = until SIGINT/SIGTERM (--duration overrides)
