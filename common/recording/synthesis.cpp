#include "recording/synthesis.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "arm/planar_ik.hpp"
#include "core/csv.hpp"
#include "core/text_file.hpp"
#include "recording/myo_csv.hpp"
#include "recording/robot_state_csv.hpp"

namespace tonus::recording {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr std::size_t kTrimSamples = 100;  // 0.5 s at 200 Hz dropped at each label change
constexpr int kFistLabel = 7;
constexpr double kDiffStep = 2e-3;  // s, central-difference step of the motion

using Sample = std::array<int8_t, kEmgChannels>;

// Reads a myo-readings text file: 8 int8 channels then a label per line, no header.
void ReadMyoReadings(const std::string& path, std::vector<Sample>* samples,
                     std::vector<int>* labels) {
  std::ifstream in = core::OpenForReading(path);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto values = core::ParseNumericFields(line, path, number);
    if (values.size() != kEmgChannels + 1)
      throw core::InputError(path, number, "",
                             "expected 9 fields, got " + std::to_string(values.size()));
    Sample s;
    for (std::size_t c = 0; c < kEmgChannels; ++c) {
      const double v = values[c];
      if (v != std::round(v) || v < -128 || v > 127)
        throw core::InputError(path, number, "emg" + std::to_string(c + 1),
                               "value " + core::FormatDouble(v) + " is not an int8");
      s[c] = static_cast<int8_t>(v);
    }
    samples->push_back(s);
    labels->push_back(static_cast<int>(values[kEmgChannels]));
  }
  if (samples->empty()) throw core::InputError(path, number, "", "no sample");
}

// Samples of runs with label == `label`, each run trimmed by kTrimSamples at both ends.
std::vector<Sample> Segments(const std::vector<Sample>& samples, const std::vector<int>& labels,
                             int label) {
  std::vector<Sample> out;
  std::size_t i = 0;
  while (i < samples.size()) {
    std::size_t j = i;
    while (j < samples.size() && labels[j] == labels[i]) ++j;
    if (labels[i] == label && j - i > 2 * kTrimSamples)
      out.insert(out.end(), samples.begin() + static_cast<long>(i + kTrimSamples),
                 samples.begin() + static_cast<long>(j - kTrimSamples));
    i = j;
  }
  return out;
}

std::array<double, kEmgChannels> Rms(const std::vector<Sample>& samples) {
  std::array<double, kEmgChannels> mean{}, rms{};
  for (const auto& s : samples)
    for (std::size_t c = 0; c < kEmgChannels; ++c) mean[c] += s[c];
  for (auto& m : mean) m /= static_cast<double>(samples.size());
  for (const auto& s : samples)
    for (std::size_t c = 0; c < kEmgChannels; ++c) rms[c] += (s[c] - mean[c]) * (s[c] - mean[c]);
  for (auto& r : rms) r = std::sqrt(r / static_cast<double>(samples.size()));
  return rms;
}

double Activation(const SynthesisOptions& o, ActivationLevel level) {
  switch (level) {
    case ActivationLevel::kMid:
      return o.mid_activation;
    case ActivationLevel::kHigh:
      return o.high_activation;
    case ActivationLevel::kMvc:
      return 1.0;
    default:
      return 0.0;
  }
}

const char* LevelName(ActivationLevel level) {
  switch (level) {
    case ActivationLevel::kMid:
      return "mid";
    case ActivationLevel::kHigh:
      return "high";
    case ActivationLevel::kMvc:
      return "mvc";
    default:
      return "rest";
  }
}

int64_t Period(double rate_hz) { return static_cast<int64_t>(std::llround(1e9 / rate_hz)); }

// Keeps consecutive quaternions in one hemisphere (q and -q are the same rotation).
void Continue(const Eigen::Quaterniond& previous, Eigen::Quaterniond* q) {
  if (previous.coeffs().dot(q->coeffs()) < 0.0) q->coeffs() *= -1.0;
}

// Everything of the motion at one instant that the sensors need.
struct Kinematics {
  arm::ArmFrames frames;
  Eigen::Vector3d band_position[2];
};

// The band's reading: the shared model, or (mount_turn_rad != 0) the band turned about its
// segment's DH z axis before the mounting.
Eigen::Quaterniond BandOrientation(const arm::ArmFrames& frames, arm::Segment segment,
                                   const arm::ArmbandMounting& mounting, double turn_rad) {
  if (turn_rad == 0.0) return arm::ArmbandOrientation(frames, segment, mounting);
  return (Eigen::Quaterniond(Eigen::AngleAxisd(mounting.heading, Eigen::Vector3d::UnitZ())) *
          Eigen::Quaterniond(frames.rotation[arm::SegmentFrame(segment)]) *
          Eigen::Quaterniond(Eigen::AngleAxisd(turn_rad, Eigen::Vector3d::UnitZ())) *
          arm::MountingRotation(mounting.roll))
      .normalized();
}

Kinematics KinematicsAt(const SessionScenario& scenario, const SynthesisOptions& o, double t) {
  Kinematics k;
  const ScenarioState state = EvaluateScenario(scenario, o, t);
  arm::ForwardKinematics(o.arm, state.q, &k.frames);
  const Eigen::Vector3d shoulder = k.frames.origin[0];
  k.band_position[0] = shoulder + o.upper.position_fraction * (k.frames.elbow() - shoulder);
  k.band_position[1] =
      k.frames.elbow() + o.forearm.position_fraction * (k.frames.wrist() - k.frames.elbow());
  return k;
}

}  // namespace

bool SynthesisOptions::IsValid(std::string* why) const {
  std::ostringstream m;
  const auto positive = [&](const char* name, double v) {
    if (m.str().empty() && !(v > 0.0 && std::isfinite(v)))
      m << name << " = " << v << " must be > 0";
  };
  const auto non_negative = [&](const char* name, double v) {
    if (m.str().empty() && !(v >= 0.0 && std::isfinite(v)))
      m << name << " = " << v << " must be >= 0";
  };
  if (output_dir.empty()) m << "output_dir is empty";
  if (m.str().empty() && myo_readings_dir.empty()) m << "myo_readings_dir is empty";
  std::string arm_why;
  if (m.str().empty() && !arm.IsValid(&arm_why)) m << "arm: " << arm_why;
  positive("calibration_hold_s", calibration_hold_s);
  positive("mvc_s", mvc_s);
  non_negative("settle_s", settle_s);
  non_negative("check_hold_s", check_hold_s);
  if (m.str().empty() && !check_posture.allFinite()) m << "check_posture must be finite";
  for (const auto* band : {&upper, &forearm})
    if (m.str().empty() && !std::isfinite(band->mount_turn_rad))
      m << band->directory << ".mount_turn_rad = " << band->mount_turn_rad << " must be finite";
  positive("move_s", move_s);
  non_negative("hold_s", hold_s);
  if (m.str().empty() && repetitions < 0) m << "repetitions = " << repetitions << " must be >= 0";
  if (m.str().empty() && levels.empty()) m << "levels is empty";
  if (m.str().empty() && !(mid_activation >= 0 && mid_activation <= 1))
    m << "mid_activation = " << mid_activation << " must be in [0, 1]";
  if (m.str().empty() && !(high_activation >= 0 && high_activation <= 1))
    m << "high_activation = " << high_activation << " must be in [0, 1]";
  positive("mvc_gain", mvc_gain);
  for (int c : emg_channels)
    if (m.str().empty() && (c < -1 || c >= static_cast<int>(kEmgChannels)))
      m << "emg_channels entry " << c << " must be -1 (auto) or 0..7";
  if (m.str().empty() && (emg_channels[0] == -1) != (emg_channels[1] == -1))
    m << "emg_channels = (" << emg_channels[0] << ", " << emg_channels[1]
      << ") must be both -1 or both set";
  if (m.str().empty() && (emg_pod_shift < 0 || emg_pod_shift > 7))
    m << "emg_pod_shift = " << emg_pod_shift << " must be in 0..7";
  if (m.str().empty() && emg_channels[0] >= 0 && emg_channels[0] == emg_channels[1])
    m << "emg_channels = (" << emg_channels[0] << ", " << emg_channels[1] << ") must differ";
  positive("emg_rate_hz", emg_rate_hz);
  positive("imu_rate_hz", imu_rate_hz);
  if (m.str().empty() && !(robot_rate_hz >= 100.0 && robot_rate_hz <= 500.0))
    m << "robot_rate_hz = " << robot_rate_hz << " must be in [100, 500]";
  positive("truth_rate_hz", truth_rate_hz);
  if (m.str().empty() && start_stamp_ns < 0)
    m << "start_stamp_ns = " << start_stamp_ns << " must be >= 0";
  for (const auto* band : {&upper, &forearm})
    if (m.str().empty() && !(band->position_fraction >= 0 && band->position_fraction <= 1))
      m << band->directory << ".position_fraction = " << band->position_fraction
        << " must be in [0, 1]";
  if (m.str().empty() && (upper.directory.empty() || upper.directory == forearm.directory))
    m << "upper.directory = '" << upper.directory << "' and forearm.directory = '"
      << forearm.directory << "' must be set and differ";
  non_negative("orientation_noise_deg", orientation_noise_deg);
  if (m.str().empty() && !std::isfinite(heading_drift_deg_per_min))
    m << "heading_drift_deg_per_min = " << heading_drift_deg_per_min << " must be finite";
  non_negative("accel_noise_g", accel_noise_g);
  non_negative("gyro_noise_dps", gyro_noise_dps);
  non_negative("force_noise_n", force_noise_n);
  non_negative("torque_noise_nm", torque_noise_nm);
  if (m.str().empty()) return true;
  if (why) *why = m.str();
  return false;
}

double MinimumJerk(double tau) {
  const double s = std::clamp(tau, 0.0, 1.0);
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

SessionScenario BuildScenario(const SynthesisOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("SynthesisOptions: " + why);
  for (const auto& [name, p] : {std::pair{"p5", o.p5}, std::pair{"p7", o.p7}}) {
    const auto ik = arm::SolvePlanarIk(o.arm, p);
    if (!ik.reachable)
      throw std::runtime_error(std::string("SynthesisOptions.") + name + ": " + ik.reason);
  }
  arm::ArmFrames frames;
  arm::ForwardKinematics(o.arm, arm::InitialConfiguration(), &frames);
  const Eigen::Vector2d reference = frames.palm().head<2>();

  SessionScenario s;
  double t = 0.0;
  const auto add = [&](const std::string& name, double duration, ActivationLevel level, int rep,
                       bool at_reference, const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
    if (duration <= 0.0) return;
    s.phases.push_back(SynthesisPhase{name, t, t + duration, level, rep, at_reference, from, to});
    t += duration;
  };
  using L = ActivationLevel;
  add("calibration", o.calibration_hold_s, L::kRest, -1, true, reference, reference);
  add("mvc", o.mvc_s, L::kMvc, -1, true, reference, reference);
  add("settle", o.settle_s, L::kRest, -1, true, reference, reference);
  if (o.check_hold_s > 0.0) {
    const arm::JointVector q_init = arm::InitialConfiguration();
    const auto joints = [&](const std::string& name, double duration, const arm::JointVector& from,
                            const arm::JointVector& to) {
      add(name, duration, L::kRest, -1, false, reference, reference);
      s.phases.back().joint_space = true;
      s.phases.back().q_from = from;
      s.phases.back().q_to = to;
    };
    joints("to_check", o.move_s, q_init, o.check_posture);
    joints("check", o.check_hold_s, o.check_posture, o.check_posture);
    joints("from_check", o.move_s, o.check_posture, q_init);
  }
  add("approach", o.move_s, L::kRest, -1, false, reference, o.p5);
  for (int r = 0; r < o.repetitions; ++r) {
    const L level = o.levels[static_cast<std::size_t>(r) % o.levels.size()];
    add("hold_p5", o.hold_s, level, r, false, o.p5, o.p5);
    add("to_p7", o.move_s, level, r, false, o.p5, o.p7);
    add("hold_p7", o.hold_s, level, r, false, o.p7, o.p7);
    add("to_p5", o.move_s, level, r, false, o.p7, o.p5);
  }
  add("final", o.hold_s, L::kRest, -1, false, o.p5, o.p5);
  s.duration_s = t;
  return s;
}

ScenarioState EvaluateScenario(const SessionScenario& scenario, const SynthesisOptions& o,
                               double t_s) {
  ScenarioState state;
  if (scenario.phases.empty()) return state;
  const double t = std::clamp(t_s, 0.0, scenario.duration_s);
  auto it = std::upper_bound(scenario.phases.begin(), scenario.phases.end(), t,
                             [](double v, const SynthesisPhase& p) { return v < p.end_s; });
  if (it == scenario.phases.end()) --it;
  const SynthesisPhase& phase = *it;
  state.phase = &phase;
  state.activation = Activation(o, phase.level);
  const double tau = (t - phase.start_s) / (phase.end_s - phase.start_s);
  state.palm = phase.from + MinimumJerk(tau) * (phase.to - phase.from);
  if (phase.joint_space) {
    state.q = phase.q_from + MinimumJerk(tau) * (phase.q_to - phase.q_from);
  } else if (phase.at_reference) {
    state.q = arm::InitialConfiguration();
  } else {
    state.q = arm::SolvePlanarIk(o.arm, state.palm).q;
  }
  return state;
}

EmgSource LoadEmgSource(const std::string& session_dir) {
  EmgSource source;
  std::vector<Sample> samples;
  std::vector<int> labels;
  ReadMyoReadings((fs::path(session_dir) / "0.txt").string(), &samples, &labels);
  source.rest = Segments(samples, labels, 0);
  samples.clear();
  labels.clear();
  const std::string fist_path = (fs::path(session_dir) / "7.txt").string();
  ReadMyoReadings(fist_path, &samples, &labels);
  source.active = Segments(samples, labels, kFistLabel);
  const auto fist_rest = Segments(samples, labels, 0);
  if (source.rest.empty() || source.active.empty() || fist_rest.empty())
    throw core::InputError(fist_path, 0, "label", "no rest or fist segment longer than 1 s");
  const auto active_rms = Rms(source.active);
  const auto rest_rms = Rms(fist_rest);
  std::array<int, kEmgChannels> order{};
  for (std::size_t c = 0; c < kEmgChannels; ++c) {
    source.contrast[c] = active_rms[c] / std::max(rest_rms[c], 1e-9);
    order[c] = static_cast<int>(c);
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return source.contrast[static_cast<std::size_t>(a)] >
           source.contrast[static_cast<std::size_t>(b)];
  });
  source.channels = {order[0], order[1]};
  // Stationary amplitude: gain = global RMS / RMS over the centred 1 s (cyclic: the material is
  // replayed in a loop), per channel, by a running sum of squares about the global mean.
  const std::size_t n = source.active.size();
  const std::size_t half = std::min<std::size_t>(100, (n - 1) / 2);  // 0.5 s at 200 Hz
  std::array<double, kEmgChannels> mean{};
  for (const auto& s : source.active)
    for (std::size_t c = 0; c < kEmgChannels; ++c) mean[c] += s[c] / static_cast<double>(n);
  source.active_gain.assign(n, {});
  for (std::size_t c = 0; c < kEmgChannels; ++c) {
    auto sq = [&](std::size_t i) {
      const double d = source.active[i % n][c] - mean[c];
      return d * d;
    };
    double window = 0.0;
    for (std::size_t k = n - half; k < n + half + 1; ++k) window += sq(k);  // around sample 0
    for (std::size_t i = 0; i < n; ++i) {
      const double local = std::sqrt(window / static_cast<double>(2 * half + 1));
      source.active_gain[i][c] = local > 1e-9 ? active_rms[c] / local : 1.0;
      window += sq(i + half + 1) - sq(i + n - half);
    }
  }
  return source;
}

SynthesisSummary SynthesizeSession(const SynthesisOptions& o) {
  const SessionScenario scenario = BuildScenario(o);
  const EmgSource source = LoadEmgSource((fs::path(o.myo_readings_dir) / o.myo_session).string());
  SynthesisSummary summary;
  summary.scenario = scenario;
  summary.contrast = source.contrast;
  summary.emg_channels = o.emg_channels[0] >= 0 ? o.emg_channels : source.channels;
  const auto shifted = [&](std::size_t c, int band) {
    return band == 0 ? (c + static_cast<std::size_t>(o.emg_pod_shift)) % kEmgChannels : c;
  };
  if (o.emg_channels[0] < 0)
    for (int& c : summary.emg_channels)
      c = static_cast<int>(shifted(static_cast<std::size_t>(c), 0));
  for (std::size_t c = 0; c < kEmgChannels; ++c)
    summary.contrast[shifted(c, 0)] = source.contrast[c];

  std::error_code ec;
  fs::create_directories(o.output_dir, ec);
  if (ec) throw std::runtime_error(o.output_dir + ": cannot create: " + ec.message());
  const ArmbandSynthesis* bands[2] = {&o.upper, &o.forearm};
  const arm::Segment segments[2] = {arm::Segment::kUpperArm, arm::Segment::kForearm};
  const int64_t t0 = o.start_stamp_ns;
  const double duration = scenario.duration_s;
  const auto count = [&](double rate) {
    return static_cast<std::size_t>(std::floor(duration * rate + 1e-9)) + 1;
  };
  const std::string tag = std::to_string(t0 / 1000000000);

  // Independent random streams so that changing one sensor's noise leaves the others alone.
  std::mt19937_64 rng_emg(o.seed * 0x9E3779B97F4A7C15ull + 1);
  std::mt19937_64 rng_imu(o.seed * 0x9E3779B97F4A7C15ull + 2);
  std::mt19937_64 rng_robot(o.seed * 0x9E3779B97F4A7C15ull + 3);
  std::normal_distribution<double> normal(0.0, 1.0);

  for (int b = 0; b < 2; ++b) {
    const ArmbandSynthesis& band = *bands[b];
    const std::string dir = (fs::path(o.output_dir) / band.directory).string();
    fs::create_directories(dir, ec);
    if (ec) throw std::runtime_error(dir + ": cannot create: " + ec.message());
    (b == 0 ? summary.upper_dir : summary.forearm_dir) = dir;

    // EMG: consecutive real samples from seeded start offsets.
    std::vector<EmgRecord> emg(count(o.emg_rate_hz));
    std::size_t rest_i =
        std::uniform_int_distribution<std::size_t>(0, source.rest.size() - 1)(rng_emg);
    std::size_t active_i =
        std::uniform_int_distribution<std::size_t>(0, source.active.size() - 1)(rng_emg);
    const int64_t emg_period = Period(o.emg_rate_hz);
    for (std::size_t k = 0; k < emg.size(); ++k) {
      emg[k].stamp_ns = t0 + static_cast<int64_t>(k) * emg_period;
      const double m =
          EvaluateScenario(scenario, o,
                           static_cast<double>(static_cast<int64_t>(k) * emg_period) * 1e-9)
              .activation;
      const Sample& rest = source.rest[rest_i];
      const Sample& active = source.active[active_i];
      const auto& gain = source.active_gain[active_i];
      rest_i = (rest_i + 1) % source.rest.size();
      active_i = (active_i + 1) % source.active.size();
      for (std::size_t c = 0; c < kEmgChannels; ++c) {
        const double v = rest[c] + std::round(m * o.mvc_gain * gain[c] * active[c]);
        emg[k].emg[shifted(c, b)] = static_cast<int8_t>(std::clamp(v, -128.0, 127.0));
      }
    }

    // IMU.
    std::vector<ImuRecord> imu(count(o.imu_rate_hz));
    const int64_t imu_period = Period(o.imu_rate_hz);
    const double sigma_rot = o.orientation_noise_deg * kDeg / std::sqrt(3.0);
    Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
    for (std::size_t k = 0; k < imu.size(); ++k) {
      const double t = static_cast<double>(k) * static_cast<double>(imu_period) * 1e-9;
      arm::ArmbandMounting mounting = band.mounting;
      mounting.heading += o.heading_drift_deg_per_min * kDeg * t / 60.0;
      const Kinematics now = KinematicsAt(scenario, o, t);
      const Kinematics before = KinematicsAt(scenario, o, t - kDiffStep);
      const Kinematics after = KinematicsAt(scenario, o, t + kDiffStep);
      // Model orientation (sensor -> armband world), exactly the posture estimator's model.
      const Eigen::Quaterniond q_model =
          BandOrientation(now.frames, segments[b], mounting, band.mount_turn_rad);
      // Gyro: body rate of the drift-free model (the drift is a fusion artefact, not a rotation).
      const Eigen::Quaterniond q_before =
          BandOrientation(before.frames, segments[b], band.mounting, band.mount_turn_rad);
      const Eigen::Quaterniond q_after =
          BandOrientation(after.frames, segments[b], band.mounting, band.mount_turn_rad);
      Eigen::Quaterniond q_rel = q_before.conjugate() * q_after;
      if (q_rel.w() < 0) q_rel.coeffs() *= -1.0;
      const Eigen::AngleAxisd rel(q_rel);
      Eigen::Vector3d gyro = rel.axis() * rel.angle() / (2.0 * kDiffStep);  // rad/s, sensor frame
      // Accelerometer: specific force a - g in the sensor frame; the armband world is gravity
      // aligned and only turned about z by its heading, so the vertical is the base's.
      const Eigen::Vector3d a_base =
          (after.band_position[b] - 2.0 * now.band_position[b] + before.band_position[b]) /
          (kDiffStep * kDiffStep);
      const Eigen::Vector3d gravity(0.0, 0.0, -kStandardGravity);
      const Eigen::Vector3d f_base = a_base - gravity;
      const Eigen::Vector3d f_world =
          Eigen::AngleAxisd(mounting.heading, Eigen::Vector3d::UnitZ()) * f_base;
      Eigen::Vector3d accel = q_model.conjugate() * f_world;  // m/s^2, sensor frame
      // Noise.
      const Eigen::Vector3d n(normal(rng_imu), normal(rng_imu), normal(rng_imu));
      const Eigen::Vector3d rot = sigma_rot * n;
      Eigen::Quaterniond q = q_model;
      if (rot.norm() > 0.0)
        q = q_model * Eigen::Quaterniond(Eigen::AngleAxisd(rot.norm(), rot.normalized()));
      q.normalize();
      if (k > 0) Continue(previous, &q);
      previous = q;
      for (int i = 0; i < 3; ++i) {
        accel[i] += o.accel_noise_g * kStandardGravity * normal(rng_imu);
        gyro[i] += o.gyro_noise_dps * kDeg * normal(rng_imu);
      }
      imu[k].stamp_ns = t0 + static_cast<int64_t>(k) * imu_period;
      imu[k].orientation = q;
      imu[k].accel = accel;
      imu[k].gyro = gyro;
      imu[k].has_accel = imu[k].has_gyro = true;
    }
    WriteMyoCsvSet(MyoCsvSetPaths(dir, "", tag), emg, imu);
    summary.emg_samples = emg.size();
    summary.imu_samples = imu.size();
  }

  // Robot state.
  {
    std::vector<RobotStateRecord> states(count(o.robot_rate_hz));
    const int64_t period = Period(o.robot_rate_hz);
    const Eigen::Isometry3d base_from_shoulder = o.robot_base_in_shoulder.inverse();
    const auto handle = [&](double t) {
      const Kinematics k = KinematicsAt(scenario, o, t);
      Eigen::Isometry3d palm = Eigen::Isometry3d::Identity();
      palm.linear() = k.frames.rotation[7];
      palm.translation() = k.frames.palm();
      return Eigen::Isometry3d(base_from_shoulder * palm * o.handle_in_palm);
    };
    Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
    for (std::size_t k = 0; k < states.size(); ++k) {
      const double t = static_cast<double>(k) * static_cast<double>(period) * 1e-9;
      const Eigen::Isometry3d pose = handle(t);
      RobotStateRecord& s = states[k];
      s.stamp_ns = t0 + static_cast<int64_t>(k) * period;
      s.position = pose.translation();
      s.orientation = Eigen::Quaterniond(pose.rotation()).normalized();
      if (k > 0) Continue(previous, &s.orientation);
      previous = s.orientation;
      s.linear_velocity =
          (handle(t + kDiffStep).translation() - handle(t - kDiffStep).translation()) /
          (2.0 * kDiffStep);
      for (int i = 0; i < 3; ++i) {
        s.force[i] = o.force_noise_n * normal(rng_robot);
        s.torque[i] = o.torque_noise_nm * normal(rng_robot);
      }
    }
    summary.robot_state_csv = (fs::path(o.output_dir) / "robot_state.csv").string();
    WriteRobotStateCsv(summary.robot_state_csv, states);
    summary.robot_samples = states.size();
  }

  // Truth.
  {
    const std::size_t n = count(o.truth_rate_hz);
    const int64_t period = Period(o.truth_rate_hz);
    std::string out = "t,q1,q2,q3,q4,q5,q6,q7,p,level\n";
    for (std::size_t k = 0; k < n; ++k) {
      const double t = static_cast<double>(static_cast<int64_t>(k) * period) * 1e-9;
      const ScenarioState state = EvaluateScenario(scenario, o, t);
      out += core::FormatDouble(t);
      for (int j = 0; j < arm::kNumJoints; ++j) out += "," + core::FormatDouble(state.q[j]);
      out += "," + core::FormatDouble(2.0 * state.activation);
      out += "," + std::to_string(static_cast<int>(state.phase->level)) + "\n";
    }
    summary.truth_csv = (fs::path(o.output_dir) / "truth.csv").string();
    core::WriteFileAtomically(summary.truth_csv, out);
    summary.truth_samples = n;
  }

  // Licence of the EMG material (MIT: the notice travels with the derived data).
  {
    const std::string license_in = (fs::path(o.myo_readings_dir) / "LICENSE").string();
    std::ifstream in(license_in);
    if (!in) throw std::runtime_error(license_in + ": cannot read the myo-readings licence");
    std::stringstream text;
    text << in.rdbuf();
    summary.license = (fs::path(o.output_dir) / "LICENSE.myo-readings").string();
    core::WriteFileAtomically(
        summary.license,
        "The EMG samples in */emg-*.csv are derived (offset, scaled, clamped to int8) from the\n"
        "myo-readings dataset, session " +
            o.myo_session +
            " (files 0.txt and 7.txt), under the\n"
            "following licence:\n\n" +
            text.str());
  }

  // session.yaml: what was synthesised, for downstream calibration and for people.
  {
    YAML::Emitter y;
    y << YAML::BeginMap;
    y << YAML::Key << "generator" << YAML::Value << "tonus::recording::SynthesizeSession";
    y << YAML::Key << "seed" << YAML::Value << o.seed;
    y << YAML::Key << "start_stamp_ns" << YAML::Value << o.start_stamp_ns;
    y << YAML::Key << "duration_s" << YAML::Value << duration;
    y << YAML::Key << "myo_tag" << YAML::Value << tag;
    y << YAML::Key << "rates_hz" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
      << "emg" << YAML::Value << o.emg_rate_hz << YAML::Key << "imu" << YAML::Value << o.imu_rate_hz
      << YAML::Key << "robot" << YAML::Value << o.robot_rate_hz << YAML::Key << "truth"
      << YAML::Value << o.truth_rate_hz << YAML::EndMap;
    y << YAML::Key << "emg_channels" << YAML::Value << YAML::Comment("0-based; CSV column emg<c+1>")
      << YAML::Flow << YAML::BeginMap << YAML::Key << "biceps" << YAML::Value
      << summary.emg_channels[0] << YAML::Key << "triceps" << YAML::Value << summary.emg_channels[1]
      << YAML::EndMap;
    y << YAML::Key << "fist_rest_contrast" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double c : summary.contrast) y << c;  // upper_arm channel order (pod shift applied)
    y << YAML::EndSeq;
    y << YAML::Key << "activation" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
      << "mid" << YAML::Value << o.mid_activation << YAML::Key << "high" << YAML::Value
      << o.high_activation << YAML::Key << "mvc_gain" << YAML::Value << o.mvc_gain << YAML::EndMap;
    y << YAML::Key << "armbands" << YAML::Value << YAML::BeginMap;
    for (const auto* band : bands) {
      y << YAML::Key << band->directory << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
        << "heading_rad" << YAML::Value << band->mounting.heading << YAML::Key << "roll_rad"
        << YAML::Value << band->mounting.roll << YAML::Key << "position_fraction" << YAML::Value
        << band->position_fraction;
      // Written only when set, so the default session's file is unchanged.
      if (band->mount_turn_rad != 0.0)
        y << YAML::Key << "mount_turn_rad" << YAML::Value << band->mount_turn_rad;
      y << YAML::EndMap;
    }
    y << YAML::EndMap;
    if (o.check_hold_s > 0.0) {
      y << YAML::Key << "check_posture" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (int i = 0; i < 7; ++i) y << o.check_posture[i];
      y << YAML::EndSeq;
    }
    y << YAML::Key << "heading_drift_deg_per_min" << YAML::Value << o.heading_drift_deg_per_min;
    y << YAML::Key << "orientation_noise_deg" << YAML::Value << o.orientation_noise_deg;
    y << YAML::Key << "phases" << YAML::Value << YAML::BeginSeq;
    for (const auto& p : scenario.phases) {
      y << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << p.name << YAML::Key
        << "start_s" << YAML::Value << p.start_s << YAML::Key << "end_s" << YAML::Value << p.end_s
        << YAML::Key << "level" << YAML::Value << LevelName(p.level) << YAML::Key << "repetition"
        << YAML::Value << p.repetition << YAML::Key << "from" << YAML::Value << YAML::Flow
        << YAML::BeginSeq << p.from.x() << p.from.y() << YAML::EndSeq << YAML::Key << "to"
        << YAML::Value << YAML::Flow << YAML::BeginSeq << p.to.x() << p.to.y() << YAML::EndSeq
        << YAML::EndMap;
    }
    y << YAML::EndSeq << YAML::EndMap;
    summary.session_yaml = (fs::path(o.output_dir) / "session.yaml").string();
    core::WriteFileAtomically(summary.session_yaml, std::string(y.c_str()) + "\n");
  }
  return summary;
}

}  // namespace tonus::recording
