#pragma once
// What tonus-viz derives from the typed samples, as JSON messages of the derived channels
// (services/viz/protocol.hpp ChannelTable): the scene (foxglove.SceneUpdate: arm skeleton,
// stiffness ellipsoid at the palm coloured by p, the robot's damping ellipsoid), the base
// frame (foxglove.FrameTransforms), a log (foxglove.Log: retuner mode and reason changes, link
// events) and the dashboard summary (tonus.viz.Dashboard). No DDS, no sockets: unit-tested.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "arm/arm_parameters.hpp"
#include "messages/messages.hpp"
#include "viz/stats.hpp"

namespace tonus::viz_service {

struct ViewConfig {
  // Ellipsoid diameters along the principal axes = |eigenvalue| x scale.
  double stiffness_scale = 3e-4;        // m per N/m (1000 N/m -> 0.3 m)
  double damping_scale = 2e-3;          // m per N s/m (100 N s/m -> 0.2 m)
  double p_relaxed = 0.0;               // p at or below which the stiffness ellipsoid is blue
  double p_stiff = 1.0;                 // p at or above which it is red (both fractions of MVC)
  double link_timeout_s = 1.0;          // s without samples before an armband shows "silent"
  std::string frame_id = "tonus_base";  // the base frame (shoulder centre, z up)
  std::string world_frame_id = "world";
  std::array<double, 3> base_in_world{0.0, 0.0, 0.0};  // m, shoulder centre in the world frame
  bool IsValid(std::string* why) const;
};

struct ChannelIds {
  uint32_t scene = 0, transforms = 0, log = 0, dashboard = 0;
};

// One message for one derived channel.
struct Derived {
  uint32_t channel = 0;
  std::string json;
};

class ViewModel {
 public:
  ViewModel(ViewConfig config, ChannelIds ids);

  void OnCalibration(const msg::Calibration& c);  // arm lengths for the skeleton
  void OnPosture(const msg::ArmPosture& p) { posture_ = p; }
  // Scene and dashboard, one each per stiffness estimate.
  void OnStiffness(const msg::ArmStiffness& k, int64_t now_steady_ns, std::vector<Derived>* out);
  // A log line when the retuner's mode or reason changes.
  void OnAdmittance(const msg::AdmittanceCommand& a, int64_t now_system_ns,
                    std::vector<Derived>* out);
  // A log line when an armband's link state changes, and its battery/RSSI for the dashboard.
  void OnMyoStatus(const msg::MyoStatus& s, int64_t now_steady_ns, int64_t now_system_ns,
                   std::vector<Derived>* out);
  // A log line when a process appears and when it exits (with its exit code).
  void OnProcessStatus(const msg::ProcessStatus& s, int64_t now_system_ns,
                       std::vector<Derived>* out);
  // EMG / IMU arrivals per armband (rates on the dashboard).
  void OnSensor(uint8_t armband, bool emg, int64_t now_steady_ns);
  // The base frame transform (call periodically: Foxglove keeps the latest).
  void Transforms(int64_t now_system_ns, std::vector<Derived>* out) const;
  void set_dropped(uint64_t frames) { dropped_ = frames; }

  const arm::ArmParameters& arm() const { return arm_; }
  uint64_t scenes() const { return scenes_; }

 private:
  struct Band {
    viz::RateMeter emg, imu;
    std::optional<msg::MyoStatus> status;
    int64_t status_steady_ns = 0;
  };
  std::string Link(const Band& b, int64_t now_steady_ns) const;
  void Log(int level, const std::string& name, const std::string& message, int64_t now_system_ns,
           std::vector<Derived>* out) const;

  ViewConfig config_;
  ChannelIds ids_;
  arm::ArmParameters arm_ = arm::ArmParameters::ThesisSubject();
  std::optional<msg::ArmPosture> posture_;
  std::optional<msg::AdmittanceCommand> admittance_;
  std::array<Band, 2> bands_;
  std::map<std::string, uint32_t> processes_;  // "name pid" -> last seq
  std::map<int, std::string> myo_links_;       // armband -> last link name logged
  int64_t first_stamp_ns_ = 0;
  bool have_first_ = false;
  uint64_t dropped_ = 0, scenes_ = 0;
};

}  // namespace tonus::viz_service
