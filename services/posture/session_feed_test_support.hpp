// Test support: a synthesised session fed to a PostureNode over the in-memory transport.
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "dds/in_memory_transport.hpp"
#include "recording/myo_csv.hpp"
#include "recording/robot_state_csv.hpp"
#include "services/posture/posture_node.hpp"

namespace tonus::posture_service::testing {

// Every sample of the session in `dir` (upper_arm/, forearm/, robot_state.csv) in stamp order
// (robot states first at equal stamps, then the two armbands) through a node built from
// `config`; returns every posture published. `inspect(node)` runs after the final flush.
template <class Inspect>
std::vector<msg::ArmPosture> FeedSession(const std::filesystem::path& dir,
                                         const PostureNodeConfig& config, Inspect&& inspect) {
  const auto upper =
      recording::ReadMyoCsvSet(recording::FindMyoCsvSet((dir / "upper_arm").string()));
  const auto fore = recording::ReadMyoCsvSet(recording::FindMyoCsvSet((dir / "forearm").string()));
  const auto robot = recording::ReadRobotStateCsv((dir / "robot_state.csv").string());
  struct Item {
    int64_t stamp;
    int kind;  // 0 robot, 1 upper, 2 forearm
    std::size_t index;
  };
  std::vector<Item> items;
  for (std::size_t i = 0; i < robot.states.size(); ++i)
    items.push_back({robot.states[i].stamp_ns, 0, i});
  for (std::size_t i = 0; i < upper.imu.size(); ++i) items.push_back({upper.imu[i].stamp_ns, 1, i});
  for (std::size_t i = 0; i < fore.imu.size(); ++i) items.push_back({fore.imu[i].stamp_ns, 2, i});
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return a.stamp != b.stamp ? a.stamp < b.stamp : a.kind < b.kind;
  });
  dds::InMemoryTransport transport;
  dds::EndpointOptions big;
  big.queue_capacity = 20000;
  auto imu_pub = transport.CreatePublisher<msg::ImuSample>();
  auto robot_pub = transport.CreatePublisher<msg::RobotState>();
  auto sub = transport.CreateSubscriber<msg::ArmPosture>(big);
  PostureNode node(config, transport, big);
  std::vector<msg::ArmPosture> got;
  uint32_t seq = 0;
  for (std::size_t k = 0; k < items.size(); ++k) {
    const Item& it = items[k];
    if (it.kind == 0) {
      const auto& r = robot.states[it.index];
      msg::RobotState m;
      m.stamp_ns = m.source_stamp_ns = r.stamp_ns;
      m.position = {r.position.x(), r.position.y(), r.position.z()};
      m.orientation = {r.orientation.x(), r.orientation.y(), r.orientation.z(), r.orientation.w()};
      robot_pub->Publish(m);
    } else {
      const auto& r = (it.kind == 1 ? upper : fore).imu[it.index];
      msg::ImuSample m;
      m.stamp_ns = m.source_stamp_ns = r.stamp_ns;
      m.armband = static_cast<uint8_t>(it.kind - 1);
      m.seq = seq++;
      m.orientation = {r.orientation.x(), r.orientation.y(), r.orientation.z(), r.orientation.w()};
      m.accel = {r.accel.x(), r.accel.y(), r.accel.z()};
      imu_pub->Publish(m);
    }
    if (k % 16 == 15) node.ProcessPending();
    sub->Drain([&](const msg::ArmPosture& m) { got.push_back(m); });
  }
  node.ProcessPending();
  node.Flush();
  sub->Drain([&](const msg::ArmPosture& m) { got.push_back(m); });
  inspect(node);
  return got;
}

}  // namespace tonus::posture_service::testing
