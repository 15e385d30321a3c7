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
  rssi_period_s: 1.0        # s between RSSI reads of a streaming armband (rt/tonus/myo/status), > 0
stamps:                     # per-sample stamp reconstruction (myo/stamps.hpp)
  emg:
    window: 2000            # notifications in the drift fit (2 samples each: 20 s), 8..4096
    min_fit_points: 200     # notifications before the rate is fitted (nominal 200 Hz before)
    max_rate_error: 0.001   # fitted rate within nominal x (1 +- this): crystals are within
                            # a few 100 ppm, a tight bound keeps a burst from tilting it
    gap_periods: 3.0        # a notification later than this many periods is a gap
    slew: 0.02              # stamp offset change per sample, fraction of a period
    hold: 32                # late notifications held (320 ms) to tell a backlog from a loss
    loss_quantum: 8         # samples lost in multiples of 8 (smaller losses: the rotation of
                            # the 4 EMG characteristics shows them)
  imu:
    window: 1000            # notifications (1 sample each: 20 s)
    min_fit_points: 100
    max_rate_error: 0.001
    gap_periods: 3.0
    slew: 0.02
    hold: 16                # 320 ms
    loss_quantum: 1
status_period_s: 1.0        # s between status lines in the log
duration_s: 0.0             # s to run, 0 = until SIGINT/SIGTERM (--duration overrides)
hold_timeout_s: 0.5         # s a late stretch is held when nothing follows it, > 0
