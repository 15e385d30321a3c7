#include "services/viz/view_model.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "arm/kinematics.hpp"
#include "services/common/calibration_arm.hpp"
#include "viz/scene.hpp"

namespace tonus::viz_service {

using nlohmann::json;

namespace {

json Time(int64_t ns) {
  int64_t sec = ns / 1'000'000'000, nsec = ns % 1'000'000'000;
  if (nsec < 0) {
    nsec += 1'000'000'000;
    --sec;
  }
  return {{"sec", sec}, {"nsec", nsec}};
}
json Vec(const Eigen::Vector3d& v) { return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; }
json Quat(const Eigen::Quaterniond& q) {
  return {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}};
}
json Colour(const viz::Rgba& c) { return {{"r", c.r}, {"g", c.g}, {"b", c.b}, {"a", c.a}}; }
json Pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  return {{"position", Vec(p)}, {"orientation", Quat(q)}};
}
json Matrix(const std::array<double, 9>& m) {
  json a = json::array();
  for (double v : m) a.push_back(std::isfinite(v) ? json(v) : json(nullptr));
  return a;
}
json Sphere(const Eigen::Vector3d& centre, const Eigen::Quaterniond& q, const Eigen::Vector3d& size,
            const viz::Rgba& colour) {
  return {{"pose", Pose(centre, q)}, {"size", Vec(size)}, {"color", Colour(colour)}};
}
json Entity(const std::string& id, const std::string& frame, int64_t stamp_ns) {
  return {{"timestamp", Time(stamp_ns)}, {"frame_id", frame},      {"id", id},
          {"lifetime", Time(0)},         {"frame_locked", false},  {"metadata", json::array()},
          {"arrows", json::array()},     {"cubes", json::array()}, {"spheres", json::array()},
          {"cylinders", json::array()},  {"lines", json::array()}, {"triangles", json::array()},
          {"texts", json::array()},      {"models", json::array()}};
}

}  // namespace

bool ViewConfig::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(stiffness_scale > 0.0) || !std::isfinite(stiffness_scale))
    return fail("viz.stiffness_scale = " + std::to_string(stiffness_scale) +
                " must be > 0 (m per N/m)");
  if (!(damping_scale > 0.0) || !std::isfinite(damping_scale))
    return fail("viz.damping_scale = " + std::to_string(damping_scale) +
                " must be > 0 (m per N s/m)");
  if (!(p_stiff > p_relaxed))
    return fail("viz.p_stiff = " + std::to_string(p_stiff) +
                " must be > viz.p_relaxed = " + std::to_string(p_relaxed));
  if (!(link_timeout_s > 0.0))
    return fail("viz.link_timeout_s = " + std::to_string(link_timeout_s) + " must be > 0 (s)");
  if (frame_id.empty() || world_frame_id.empty() || frame_id == world_frame_id)
    return fail("viz.frame_id = '" + frame_id + "' and viz.world_frame_id = '" + world_frame_id +
                "' must be non-empty and differ");
  for (double v : base_in_world)
    if (!std::isfinite(v)) return fail("viz.base_in_world has a non-finite entry (m)");
  return true;
}

ViewModel::ViewModel(ViewConfig config, ChannelIds ids) : config_(std::move(config)), ids_(ids) {}

void ViewModel::OnCalibration(const msg::Calibration& c) {
  const arm::ArmParameters a = service::ArmOfCalibration(arm_, c);
  std::string why;
  if (a.IsValid(&why)) arm_ = a;  // a malformed calibration keeps the previous arm
}

void ViewModel::OnStiffness(const msg::ArmStiffness& k, int64_t now_steady_ns,
                            std::vector<Derived>* out) {
  if (!have_first_) {
    first_stamp_ns_ = k.stamp_ns;
    have_first_ = true;
  }
  // The skeleton of the newest posture (the one this estimate comes from, at posture rate), or
  // the thesis' initial configuration before any posture arrived.
  std::array<double, 7> q{};
  if (posture_) {
    q = posture_->q;
  } else {
    const arm::JointVector q0 = arm::InitialConfiguration();
    for (int i = 0; i < 7; ++i) q[static_cast<std::size_t>(i)] = q0(i);
  }
  const viz::Skeleton s = viz::ArmSkeleton(arm_, q);
  const viz::Ellipsoid ke = viz::PrincipalEllipsoid(k.k, s.palm, config_.stiffness_scale);
  const double alpha = k.valid ? 0.6 : 0.25;  // an invalid estimate is drawn faint
  const viz::Rgba kc = viz::ColourByActivation(k.p, config_.p_relaxed, config_.p_stiff, alpha);

  json arm = Entity("arm", config_.frame_id, k.stamp_ns);
  json points = json::array();
  for (const auto* p : {&s.shoulder, &s.elbow, &s.wrist, &s.palm}) points.push_back(Vec(*p));
  arm["lines"].push_back({{"type", 0},  // LINE_STRIP
                          {"pose", Pose(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity())},
                          {"thickness", 0.02},
                          {"scale_invariant", false},
                          {"points", points},
                          {"color", Colour({0.9, 0.9, 0.9, 1.0})},
                          {"colors", json::array()},
                          {"indices", json::array()}});
  for (const auto* p : {&s.shoulder, &s.elbow, &s.wrist, &s.palm})
    arm["spheres"].push_back(Sphere(*p, Eigen::Quaterniond::Identity(),
                                    Eigen::Vector3d::Constant(0.04), {1.0, 0.85, 0.3, 1.0}));
  json stiff = Entity("stiffness", config_.frame_id, k.stamp_ns);
  if (ke.finite) stiff["spheres"].push_back(Sphere(ke.centre, ke.orientation, ke.size, kc));
  json entities = json::array({arm, stiff});
  if (admittance_) {
    const viz::Ellipsoid de =
        viz::PrincipalEllipsoid(admittance_->d_d, s.palm, config_.damping_scale);
    json damp = Entity("damping", config_.frame_id, k.stamp_ns);
    const viz::Rgba dc =
        admittance_->mode == 0 ? viz::Rgba{0.3, 0.9, 0.4, 0.25} : viz::Rgba{1.0, 0.6, 0.0, 0.25};
    if (de.finite) damp["spheres"].push_back(Sphere(de.centre, de.orientation, de.size, dc));
    entities.push_back(damp);
  }
  out->push_back({ids_.scene, json{{"deletions", json::array()}, {"entities", entities}}.dump()});
  ++scenes_;

  const viz::Ellipse2d top = viz::TopViewEllipse(k.k, config_.stiffness_scale);
  json skeleton = json::array();
  for (const auto* p : {&s.shoulder, &s.elbow, &s.wrist, &s.palm})
    skeleton.push_back({p->x(), p->y(), p->z()});
  json bands = json::array();
  for (int b = 0; b < 2; ++b) {
    Band& band = bands_[static_cast<std::size_t>(b)];
    json j = {{"armband", b},
              {"link", Link(band, now_steady_ns)},
              {"emg_hz", band.emg.RateHz(now_steady_ns)},
              {"imu_hz", band.imu.RateHz(now_steady_ns)},
              {"battery", band.status ? json(band.status->battery) : json(nullptr)},
              {"rssi", band.status ? json(band.status->rssi) : json(nullptr)}};
    bands.push_back(j);
  }
  json d = {{"stamp_ns", std::to_string(k.stamp_ns)},
            {"t_s", static_cast<double>(k.stamp_ns - first_stamp_ns_) * 1e-9},
            {"p", std::isfinite(k.p) ? json(k.p) : json(nullptr)},
            {"k", Matrix(k.k)},
            {"valid", k.valid},
            {"ellipse", {{"major", top.major}, {"minor", top.minor}, {"angle_rad", top.angle_rad}}},
            {"skeleton", skeleton},
            {"d_d", admittance_ ? Matrix(admittance_->d_d) : json(nullptr)},
            {"mode", admittance_ ? json(admittance_->mode) : json(nullptr)},
            {"reason", admittance_ ? json(admittance_->reason.Str()) : json("")},
            {"armbands", bands},
            {"dropped", dropped_}};
  out->push_back({ids_.dashboard, d.dump()});
}

void ViewModel::OnAdmittance(const msg::AdmittanceCommand& a, int64_t now_system_ns,
                             std::vector<Derived>* out) {
  const bool changed =
      !admittance_ || admittance_->mode != a.mode || admittance_->reason != a.reason;
  admittance_ = a;
  if (!changed) return;
  const std::string mode = a.mode == 0 ? "adaptive" : "fallback";
  const std::string reason = a.reason.Str();
  Log(a.mode == 0 ? 2 : 3, "retuner", "retuner " + mode + (reason.empty() ? "" : ": " + reason),
      now_system_ns, out);
}

std::string ViewModel::Link(const Band& b, int64_t now_steady_ns) const {
  const auto timeout = static_cast<int64_t>(config_.link_timeout_s * 1e9);
  // tonus-myo's own word first (a live session); else what arrives (a replay has no status).
  if (b.status && now_steady_ns - b.status_steady_ns <= 3 * timeout) {
    switch (b.status->link) {
      case static_cast<uint8_t>(msg::MyoLink::kStreaming):
        return "streaming";
      case static_cast<uint8_t>(msg::MyoLink::kConnecting):
        return "connecting";
      default:
        return "down";
    }
  }
  const int64_t last = std::max(b.emg.last_ns(), b.imu.last_ns());
  if (last < 0) return "none";
  return now_steady_ns - last <= timeout ? "streaming" : "silent";
}

void ViewModel::OnMyoStatus(const msg::MyoStatus& s, int64_t now_steady_ns, int64_t now_system_ns,
                            std::vector<Derived>* out) {
  if (s.armband > 1) return;
  Band& b = bands_[s.armband];
  b.status = s;
  b.status_steady_ns = now_steady_ns;
  const std::string link = Link(b, now_steady_ns);
  std::string& last = myo_links_[s.armband];
  if (link == last && !s.exiting) return;
  last = link;
  const std::string who = s.armband == 0 ? "upper-arm armband" : "forearm armband";
  Log(link == "streaming" ? 2 : 3, "myo",
      who + " " + s.address.Str() + ": " + (s.exiting ? "tonus-myo exiting" : link) +
          " (reconnects " + std::to_string(s.reconnects) + ", missing EMG " +
          std::to_string(s.emg_missing) + ")",
      now_system_ns, out);
}

void ViewModel::OnProcessStatus(const msg::ProcessStatus& s, int64_t now_system_ns,
                                std::vector<Derived>* out) {
  const std::string key = s.process.Str() + " " + std::to_string(s.pid);
  const bool known = processes_.count(key) != 0;
  processes_[key] = s.seq;
  if (s.exiting) {
    processes_.erase(key);
    Log(s.exit_code == 0 ? 2 : 4, s.process.Str(),
        s.process.Str() + " (pid " + std::to_string(s.pid) + ") exited with code " +
            std::to_string(s.exit_code),
        now_system_ns, out);
  } else if (!known) {
    Log(2, s.process.Str(), s.process.Str() + " (pid " + std::to_string(s.pid) + ") is up",
        now_system_ns, out);
  }
}

void ViewModel::OnSensor(uint8_t armband, bool emg, int64_t now_steady_ns) {
  if (armband > 1) return;
  Band& b = bands_[armband];
  (emg ? b.emg : b.imu).Add(now_steady_ns);
}

void ViewModel::Transforms(int64_t now_system_ns, std::vector<Derived>* out) const {
  const auto& t = config_.base_in_world;
  json tf = {{"timestamp", Time(now_system_ns)},
             {"parent_frame_id", config_.world_frame_id},
             {"child_frame_id", config_.frame_id},
             {"translation", {{"x", t[0]}, {"y", t[1]}, {"z", t[2]}}},
             {"rotation", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}}};
  out->push_back({ids_.transforms, json{{"transforms", json::array({tf})}}.dump()});
}

void ViewModel::Log(int level, const std::string& name, const std::string& message,
                    int64_t now_system_ns, std::vector<Derived>* out) const {
  out->push_back({ids_.log, json{{"timestamp", Time(now_system_ns)},
                                 {"level", level},
                                 {"message", message},
                                 {"name", name},
                                 {"file", ""},
                                 {"line", 0}}
                                .dump()});
}

}  // namespace tonus::viz_service
