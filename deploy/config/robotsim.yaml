# tonus-robotsim (services/robotsim, docs/services-control.md). Every field optional: these are the
# defaults. Units in the comments.

scenario:
  name: default             # robotsim::DefaultScenario (docs/admittance.md §5): relaxed arm, two
                            # 0.3 m moves, stiffening at 3 s, a 3 cm excitation move at 3.8 s
  duration_s: 7.0           # s, scenario length (metric windows inside it)
  loop_delay_s: 0.03        # s, force-to-motion delay of the simulated robot (multiple of 1 ms);
                            # keep equal to the retuner's retuner.stability.loop_delay_s
  max_speed_m_s: 5.0        # m/s, safety stop: beyond it the run is flagged diverged and stops
  stiffen_at_s: 3.0         # s, start of the arm's co-contraction
  stiffen_ramp_s: 0.2       # s, relaxed -> stiff blend
  loop: false               # restart the arm's scenario after duration_s (the robot state is kept)
conservative:               # the set rendered before the first command (and fixed_high): must
  d_max: 200.0              # N s/m   match the retuner's retuner.d_max
  m_conservative: 8.0       # kg      and retuner.m_conservative
publish_rate_hz: 500.0      # Hz, robot/state rate (must divide the 1 kHz servo rate)
publish_true_impedance: false  # publish the simulated arm's TRUE M, D, K on arm/impedance, so the
                            # retuner loop runs without the estimation chain (never together with
                            # tonus-damping: two writers on one topic)
impedance_rate_hz: 100.0    # Hz, rate of the true impedance (the estimate rate of the scenario)
command_interpolation_s: 0.01  # s, linear ramp to each new command (= the retuner's 100 Hz period)
controller: command         # command: render controller/admittance; fixed_low / fixed_high: a fixed
                            # set for comparison runs without a retuner
start_on_adaptive: false    # true: scenario time starts at the first adaptive command (repeatable
                            # demo runs independent of discovery and the retuner's resume hold)
stop_at_end: false          # exit after duration_s of scenario time
trace_csv: ""               # write the run here at exit (--trace overrides); "" = none
