format: tonus-calibration/1
label: "Default calibration: thesis Table 4.1, shipped layout, thesis estimator"
source: |
  arm: spec §2.2 anthropometry of the thesis subject (female, 1.635 m, 59 kg).
  trials: deploy/data/thesis_table_4_1.csv (24 rows of 48; selection 'thesis', matrices as printed, planar 2x2).
  postures: planar IK (spec §2.9: arm horizontal at shoulder height, wrist straight, elbow outside) of the hand positions in deploy/data/thesis_positions.csv (the thesis' layout is an assumption: docs/calibration.md).
  p: p = 2 level (both muscles at level m of MVC, spec §2.5); COC: COC = 100 level (= 50 p).
  kbar_j: eq. 4.4 (Ceres, diag >= 0) over the 4 levels' minimum (0) trials, J = x, y rows of the palm position Jacobian, G(q) of the arm above with f0 = 0.
  c1, c2, p0: eq. 4.17 (Ceres, c1, c2 >= 0, p0 = p of the minimum level) on the per-level gains of eq. 4.11 (c >= 1).
  trials[].fit_residual: in-sample ||K_pred - K_meas||_F / ||K_meas||_F of this calibration; fit: the report of tonus calibrate (solves, gains, LOPO scores).
arm:
  upper_arm_length: 0.30410999999999999
  forearm_length: 0.23870999999999998
  hand_length: 0.088289999999999993
  upper_arm_mass: 1.6520000000000001
  upper_arm_com: 0.13259196000000001
  forearm_mass: 1.2979999999999998
  forearm_com: 0.16280022
endpoint: palm
kbar_j:
  - [0, -1.970261212581679, -3.7071410147454148e-16, -2.0250236857510324, -6.3184459735300342e-31, 1.8634085588177023e-30, -1.0318805353395224e-14]
  - [-1.9702612125816417, 315.98733333333342, 3.2261530153045177e-14, 248.15199754772743, -4.1026304182344363e-15, 7.9889225817988371e-15, -67.001039337886411]
  - [-3.707141014745472e-16, -8.7960907428299276e-15, 0, -0.098099586644771322, -4.058114029205611e-32, 8.4284585541151545e-31, -6.6274031533516613e-16]
  - [-2.0250236857510271, 142.52070886320922, -0.09809958664474934, 140.1533756502366, -2.3171181688767508e-15, 6.6796123019868433e-15, -37.841411425563876]
  - [-7.2162320027590862e-31, -2.3562566539408106e-15, -4.0309407444553141e-31, -2.3171181688767512e-15, 3.8308293208274822e-32, -1.1043223863984221e-31, 6.2562190559672284e-16]
  - [-1.4285898227338002e-31, -4.653037073595621e-15, 5.6260748081539186e-31, -8.3448292031695077e-16, 1.3796282303675409e-32, 2.1703420970686074e-31, 2.2531038848557657e-16]
  - [-1.1785001206524666e-14, -38.480591393066483, -6.5830258116247048e-15, -37.841411425563884, 6.2562190559672264e-16, -1.8034953215364477e-15, 10.217181084902247]
c1: 1.6003309349737864
c2: 0.75897752325294887
p0: 0
trials:
  - posture: 2
    level: 0
    p: 0
    q: [3.1415926535897931, -1.5377770460336599, 0, -1.9273001276034465, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.4525605547682339e-16
    fit_residual: 0.39567734275724725
  - posture: 2
    level: 0.25
    p: 0.5
    q: [3.1415926535897931, -1.5377770460336599, 0, -1.9273001276034465, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.4525605547682339e-16
    fit_residual: 0.36231084681870407
  - posture: 2
    level: 0.5
    p: 1
    q: [3.1415926535897931, -1.5377770460336599, 0, -1.9273001276034465, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.4525605547682339e-16
    fit_residual: 0.36064706756413484
  - posture: 2
    level: 0.75
    p: 1.5
    q: [3.1415926535897931, -1.5377770460336599, 0, -1.9273001276034465, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.4525605547682339e-16
    fit_residual: 0.2704112041392211
  - posture: 3
    level: 0
    p: 0
    q: [3.1415926535897931, -1.8578787848073004, 0, -1.5678393412831206, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.2997937067653057e-16
    fit_residual: 0.58547594489647525
  - posture: 3
    level: 0.25
    p: 0.5
    q: [3.1415926535897931, -1.8578787848073004, 0, -1.5678393412831206, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.2997937067653057e-16
    fit_residual: 0.41389155467200356
  - posture: 3
    level: 0.5
    p: 1
    q: [3.1415926535897931, -1.8578787848073004, 0, -1.5678393412831206, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.2997937067653057e-16
    fit_residual: 0.42434922938415237
  - posture: 3
    level: 0.75
    p: 1.5
    q: [3.1415926535897931, -1.8578787848073004, 0, -1.5678393412831206, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.2997937067653057e-16
    fit_residual: 0.39086307079284072
  - posture: 5
    level: 0
    p: 0
    q: [3.1415926535897931, -1.1429859263338986, 0, -1.9273001276034463, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.6276340343262137e-16
    fit_residual: 0.8577223020454261
  - posture: 5
    level: 0.25
    p: 0.5
    q: [3.1415926535897931, -1.1429859263338986, 0, -1.9273001276034463, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.6276340343262137e-16
    fit_residual: 0.68747978043771496
  - posture: 5
    level: 0.5
    p: 1
    q: [3.1415926535897931, -1.1429859263338986, 0, -1.9273001276034463, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.6276340343262137e-16
    fit_residual: 0.74493195753896557
  - posture: 5
    level: 0.75
    p: 1.5
    q: [3.1415926535897931, -1.1429859263338986, 0, -1.9273001276034463, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.6276340343262137e-16
    fit_residual: 1.187288743244868
  - posture: 6
    level: 0
    p: 0
    q: [3.1415926535897931, -1.4819383599697695, 0, -1.6685541152952579, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.4133691914176746e-16
    fit_residual: 0.36773420677047314
  - posture: 6
    level: 0.25
    p: 0.5
    q: [3.1415926535897931, -1.4819383599697695, 0, -1.6685541152952579, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.4133691914176746e-16
    fit_residual: 0.24465736137545593
  - posture: 6
    level: 0.5
    p: 1
    q: [3.1415926535897931, -1.4819383599697695, 0, -1.6685541152952579, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.4133691914176746e-16
    fit_residual: 0.26182637519942747
  - posture: 6
    level: 0.75
    p: 1.5
    q: [3.1415926535897931, -1.4819383599697695, 0, -1.6685541152952579, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.4133691914176746e-16
    fit_residual: 0.22473370524529859
  - posture: 7
    level: 0
    p: 0
    q: [3.1415926535897931, -1.8133271046069233, 0, -1.3136157941870183, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.4114974922604108e-16
    fit_residual: 0.31101251325091983
  - posture: 7
    level: 0.25
    p: 0.5
    q: [3.1415926535897931, -1.8133271046069233, 0, -1.3136157941870183, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.4114974922604108e-16
    fit_residual: 0.39176166300886406
  - posture: 7
    level: 0.5
    p: 1
    q: [3.1415926535897931, -1.8133271046069233, 0, -1.3136157941870183, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.4114974922604108e-16
    fit_residual: 0.38023103675440345
  - posture: 7
    level: 0.75
    p: 1.5
    q: [3.1415926535897931, -1.8133271046069233, 0, -1.3136157941870183, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.4114974922604108e-16
    fit_residual: 0.35655490019630187
  - posture: 10
    level: 0
    p: 0
    q: [3.1415926535897931, -1.5295329953985952, 0, -1.3136157941870183, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.5167313413256106e-16
    fit_residual: 0.36521150497947946
  - posture: 10
    level: 0.25
    p: 0.5
    q: [3.1415926535897931, -1.5295329953985952, 0, -1.3136157941870183, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.5167313413256106e-16
    fit_residual: 0.36893157054818626
  - posture: 10
    level: 0.5
    p: 1
    q: [3.1415926535897931, -1.5295329953985952, 0, -1.3136157941870183, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.5167313413256106e-16
    fit_residual: 0.34812821907790442
  - posture: 10
    level: 0.75
    p: 1.5
    q: [3.1415926535897931, -1.5295329953985952, 0, -1.3136157941870183, -1.5707963267948966, 1.5707963267948966, 0]
    reach_residual: 1.5167313413256106e-16
    fit_residual: 0.34948105869061136
fit:
  options: {postures: thesis, duplicates: keep, symmetrise: false, fit_p0: false, cartesian_ridge: 1}
  positions:
    0: [-0.1, 0.2, 0]
    1: [-0.2, 0.2, 0]
    2: [-0.3, 0.2, 0]
    3: [-0.4, 0.2, 0]
    4: [-0.1, 0.3, 0]
    5: [-0.2, 0.3, 0]
    6: [-0.3, 0.3, 0]
    7: [-0.4, 0.3, 0]
    8: [-0.1, 0.4, 0]
    9: [-0.2, 0.4, 0]
    10: [-0.3, 0.4, 0]
    11: [-0.4, 0.4, 0]
  warnings:
    - "identical stiffness matrices (kxx = 1102.9) at deploy/data/thesis_table_4_1.csv:15 (posture 2, level 0.25) deploy/data/thesis_table_4_1.csv:19 (posture 3, level 0.25): a copy in the source table, at most one of them is that posture's measurement; kept as printed (--duplicates keep, the thesis used them)"
    - "identical stiffness matrices (kxx = 1538.8) at deploy/data/thesis_table_4_1.csv:16 (posture 2, level 0.5) deploy/data/thesis_table_4_1.csv:20 (posture 3, level 0.5): a copy in the source table, at most one of them is that posture's measurement; kept as printed (--duplicates keep, the thesis used them)"
    - "identical stiffness matrices (kxx = 1776.8) at deploy/data/thesis_table_4_1.csv:17 (posture 2, level 0.75) deploy/data/thesis_table_4_1.csv:21 (posture 3, level 0.75): a copy in the source table, at most one of them is that posture's measurement; kept as printed (--duplicates keep, the thesis used them)"
    - "identical stiffness matrices (kxx = 407.7) at deploy/data/thesis_table_4_1.csv:22 (posture 4, level 0, not selected) deploy/data/thesis_table_4_1.csv:26 (posture 5, level 0): a copy in the source table, at most one of them is that posture's measurement; kept as printed (--duplicates keep, the thesis used them)"
  excluded:
    - "deploy/data/thesis_table_4_1.csv:6: used_in_thesis = 0 (the thesis judged posture 0 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:7: used_in_thesis = 0 (the thesis judged posture 0 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:8: used_in_thesis = 0 (the thesis judged posture 0 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:9: used_in_thesis = 0 (the thesis judged posture 0 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:10: used_in_thesis = 0 (the thesis judged posture 1 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:11: used_in_thesis = 0 (the thesis judged posture 1 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:12: used_in_thesis = 0 (the thesis judged posture 1 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:13: used_in_thesis = 0 (the thesis judged posture 1 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:22: used_in_thesis = 0 (the thesis judged posture 4 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:23: used_in_thesis = 0 (the thesis judged posture 4 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:24: used_in_thesis = 0 (the thesis judged posture 4 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:25: used_in_thesis = 0 (the thesis judged posture 4 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:38: used_in_thesis = 0 (the thesis judged posture 8 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:39: used_in_thesis = 0 (the thesis judged posture 8 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:40: used_in_thesis = 0 (the thesis judged posture 8 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:41: used_in_thesis = 0 (the thesis judged posture 8 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:42: used_in_thesis = 0 (the thesis judged posture 9 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:43: used_in_thesis = 0 (the thesis judged posture 9 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:44: used_in_thesis = 0 (the thesis judged posture 9 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:45: used_in_thesis = 0 (the thesis judged posture 9 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:50: used_in_thesis = 0 (the thesis judged posture 11 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:51: used_in_thesis = 0 (the thesis judged posture 11 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:52: used_in_thesis = 0 (the thesis judged posture 11 unreliable)"
    - "deploy/data/thesis_table_4_1.csv:53: used_in_thesis = 0 (the thesis judged posture 11 unreliable)"
  antisymmetry_rms: 0.39859668
  kbar_j:
    relative_residual: 0.30178177
    diag_at_bound: 4
    solve:
      problem: kbar_j (eq. 4.4)
      termination: CONVERGENCE
      iterations: 1
      initial_cost: 63225.611
      final_cost: 63225.611
      usable: true
  level_gains:
    - {level: 0.25, p: 0.5, coc: 25, c: 1.331541, at_bound: false, joint_relative_residual: 0.29380987}
    - {level: 0.5, p: 1, coc: 50, c: 1.5523502, at_bound: false, joint_relative_residual: 0.26948816}
    - {level: 0.75, p: 1.5, coc: 75, c: 1.8316534, at_bound: false, joint_relative_residual: 0.30280311}
  level_gain_solves:
    - problem: c(level 0.25) (eq. 4.11)
      termination: CONVERGENCE
      iterations: 1
      initial_cost: 105702.72
      final_cost: 105702.72
      usable: true
    - problem: c(level 0.5) (eq. 4.11)
      termination: CONVERGENCE
      iterations: 1
      initial_cost: 119080.13
      final_cost: 119080.13
      usable: true
    - problem: c(level 0.75) (eq. 4.11)
      termination: CONVERGENCE
      iterations: 1
      initial_cost: 213702.41
      final_cost: 213702.41
      usable: true
  size_index:
    c1: 1.6003309
    c2: 0.75897752
    p0: 0
    rms: 0.024510063
    warnings: []
    solve:
      problem: c1, c2 (eq. 4.17)
      termination: CONVERGENCE
      iterations: 10
      initial_cost: 0.0031836845
      final_cost: 0.00090111482
      usable: true
  cartesian_alternative:
    level_gains:
      - {level: 0, p: 0, coc: 0, c: 1, at_bound: false, cartesian_relative_residual: 0.60017964}
      - {level: 0.25, p: 0.5, coc: 25, c: 1.3442231, at_bound: false, cartesian_relative_residual: 0.56327212}
      - {level: 0.5, p: 1, coc: 50, c: 1.613018, at_bound: false, cartesian_relative_residual: 0.55856707}
      - {level: 0.75, p: 1.5, coc: 75, c: 1.8441605, at_bound: false, cartesian_relative_residual: 0.58352518}
    size_index:
      c1: 1.2299179
      c2: 1.1150905
      p0: 0
      rms: 0.008150562
      warnings: []
      solve:
        problem: c1, c2 (eq. 4.17)
        termination: CONVERGENCE
        iterations: 6
        initial_cost: 0.00042416384
        final_cost: 9.9647492e-05
        usable: true
    solve:
      problem: kbar_j (PSD) + c(m), Cartesian
      termination: CONVERGENCE
      iterations: 6
      initial_cost: 38096016
      final_cost: 36017556
      usable: true
    kbar_j:
      - [9.8187007e-17, 8.1863713e-09, 2.1863769e-10, -1.1505059e-08, -1.2180372e-16, 4.1261564e-17, 2.4471034e-09]
      - [8.1863713e-09, 265.48731, -1.6722706e-05, 166.45575, 7.0754843e-13, 1.0786223e-12, -44.943071]
      - [2.1863769e-10, -1.6722706e-05, 0.0022924317, -0.0002414589, 1.4609919e-12, -5.0195512e-13, -0.0015166901]
      - [-1.1505059e-08, 166.45575, -0.0002414589, 124.35804, -8.1917397e-13, -1.4672841e-12, -33.576635]
      - [-1.2180372e-16, 7.0754843e-13, 1.4609919e-12, -8.1917397e-13, 0.00044141764, -6.9598446e-17, 4.7433134e-10]
      - [4.1261564e-17, 1.0786223e-12, -5.0195512e-13, -1.4672841e-12, -6.9598446e-17, 0.00044141764, -1.6336317e-10]
      - [2.4471034e-09, -44.943071, -0.0015166901, -33.576635, 4.7433134e-10, -1.6336317e-10, 9.0708654]
  quality:
    - estimator: thesis
      description: proposed model, eq. 4.4 + 4.11 + 4.17 (the default)
      in_sample: 0.4337889
      lopo: 0.53198328
      lopo_per_posture: {2: 0.39004978, 3: 0.56065935, 5: 1.0922161, 6: 0.33803463, 7: 0.4241803, 10: 0.42646253}
    - estimator: cartesian-psd
      description: proposed model, Kbar = L L^T (symmetric PSD) and c(m) fitted to the Cartesian prediction, ridge on Kbar, then eq. 4.17
      in_sample: 0.57450037
      lopo: 0.64354924
      lopo_per_posture: {2: 0.51483287, 3: 0.68483029, 5: 0.98837946, 6: 0.53289979, 7: 0.62490466, 10: 0.61272395}
    - estimator: cartesian-general
      description: proposed model, general Kbar (diag >= 0) and c(m) fitted to the Cartesian prediction, ridge on Kbar, then eq. 4.17
      in_sample: 0.41310781
      lopo: 0.50736829
      lopo_per_posture: {2: 0.28855061, 3: 0.5477078, 5: 0.94348678, 6: 0.3238962, 7: 0.51586221, 10: 0.46790436}
    - estimator: previous-table-4.2
      description: previous method with the thesis' Table 4.2 (not refitted)
      in_sample: 0.64047702
      lopo: 0.64047702
      lopo_per_posture: {2: 0.67422551, 3: 0.67261371, 5: 0.66647697, 6: 0.61241391, 7: 0.66205824, 10: 0.56993579}
    - estimator: previous-quadratic
      description: previous method refitted, full quadratic + m COC (7 per axis; minimum-norm LS when underdetermined)
      in_sample: 0.61510982
      lopo: 0.69966639
      lopo_per_posture: {2: 0.70742925, 3: 0.71660202, 5: 0.92863667, 6: 0.61439954, 7: 0.71877862, 10: 0.60629177}
    - estimator: previous-linear
      description: previous method refitted, p00 + p10 x + p01 y + m COC (4 per axis)
      in_sample: 0.62309535
      lopo: 0.65139728
      lopo_per_posture: {2: 0.67769837, 3: 0.67200353, 5: 0.74763481, 6: 0.60951595, 7: 0.69127772, 10: 0.56011705}
