generator: tonus::recording::SynthesizeSession
seed: 12345
start_stamp_ns: 1700000000000000000
duration_s: 23.5
myo_tag: 1700000000
rates_hz: {emg: 200, imu: 50, robot: 100, truth: 100}
emg_channels:  # 0-based; CSV column emg<c+1>
  {biceps: 7, triceps: 0}
fist_rest_contrast: [8.3041084293486307, 1.8982024127691988, 0.63498057597687341, 0.78085045215234572, 1.181651823627208, 1.0560936256449396, 2.0622221451607379, 14.322600447108437]
activation: {mid: 0.29999999999999999, high: 0.69999999999999996, mvc_gain: 1}
armbands:
  upper_arm: {heading_rad: 0.59999999999999998, roll_rad: 0.20000000000000001, position_fraction: 0.5}
  forearm: {heading_rad: -0.90000000000000002, roll_rad: -0.29999999999999999, position_fraction: 0.29999999999999999}
heading_drift_deg_per_min: 0
orientation_noise_deg: 0.29999999999999999
phases:
  - {name: calibration, start_s: 0, end_s: 3, level: rest, repetition: -1, from: [0.30410999999999999, 0.32700000000000001], to: [0.30410999999999999, 0.32700000000000001]}
  - {name: mvc, start_s: 3, end_s: 5, level: mvc, repetition: -1, from: [0.30410999999999999, 0.32700000000000001], to: [0.30410999999999999, 0.32700000000000001]}
  - {name: settle, start_s: 5, end_s: 6, level: rest, repetition: -1, from: [0.30410999999999999, 0.32700000000000001], to: [0.30410999999999999, 0.32700000000000001]}
  - {name: approach, start_s: 6, end_s: 7.5, level: rest, repetition: -1, from: [0.30410999999999999, 0.32700000000000001], to: [-0.20000000000000001, 0.29999999999999999]}
  - {name: hold_p5, start_s: 7.5, end_s: 8.5, level: rest, repetition: 0, from: [-0.20000000000000001, 0.29999999999999999], to: [-0.20000000000000001, 0.29999999999999999]}
  - {name: to_p7, start_s: 8.5, end_s: 10, level: rest, repetition: 0, from: [-0.20000000000000001, 0.29999999999999999], to: [-0.40000000000000002, 0.29999999999999999]}
  - {name: hold_p7, start_s: 10, end_s: 11, level: rest, repetition: 0, from: [-0.40000000000000002, 0.29999999999999999], to: [-0.40000000000000002, 0.29999999999999999]}
  - {name: to_p5, start_s: 11, end_s: 12.5, level: rest, repetition: 0, from: [-0.40000000000000002, 0.29999999999999999], to: [-0.20000000000000001, 0.29999999999999999]}
  - {name: hold_p5, start_s: 12.5, end_s: 13.5, level: mid, repetition: 1, from: [-0.20000000000000001, 0.29999999999999999], to: [-0.20000000000000001, 0.29999999999999999]}
  - {name: to_p7, start_s: 13.5, end_s: 15, level: mid, repetition: 1, from: [-0.20000000000000001, 0.29999999999999999], to: [-0.40000000000000002, 0.29999999999999999]}
  - {name: hold_p7, start_s: 15, end_s: 16, level: mid, repetition: 1, from: [-0.40000000000000002, 0.29999999999999999], to: [-0.40000000000000002, 0.29999999999999999]}
  - {name: to_p5, start_s: 16, end_s: 17.5, level: mid, repetition: 1, from: [-0.40000000000000002, 0.29999999999999999], to: [-0.20000000000000001, 0.29999999999999999]}
  - {name: hold_p5, start_s: 17.5, end_s: 18.5, level: high, repetition: 2, from: [-0.20000000000000001, 0.29999999999999999], to: [-0.20000000000000001, 0.29999999999999999]}
  - {name: to_p7, start_s: 18.5, end_s: 20, level: high, repetition: 2, from: [-0.20000000000000001, 0.29999999999999999], to: [-0.40000000000000002, 0.29999999999999999]}
  - {name: hold_p7, start_s: 20, end_s: 21, level: high, repetition: 2, from: [-0.40000000000000002, 0.29999999999999999], to: [-0.40000000000000002, 0.29999999999999999]}
  - {name: to_p5, start_s: 21, end_s: 22.5, level: high, repetition: 2, from: [-0.40000000000000002, 0.29999999999999999], to: [-0.20000000000000001, 0.29999999999999999]}
  - {name: final, start_s: 22.5, end_s: 23.5, level: rest, repetition: -1, from: [-0.20000000000000001, 0.29999999999999999], to: [-0.20000000000000001, 0.29999999999999999]}
