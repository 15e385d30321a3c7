#include "services/retuner/session_stream.hpp"

#include "calibration/calibration_file.hpp"
#include "config/yaml_config.hpp"
#include "damping/table.hpp"
#include "dds/in_memory_transport.hpp"
#include "replay/recording_source.hpp"
#include "services/coactivation/coactivation_node.hpp"
#include "services/damping/damping_node.hpp"
#include "services/posture/posture_node.hpp"
#include "services/stiffness/stiffness_node.hpp"

namespace tonus::retuner_service::testing {

std::vector<ArrivedImpedance> RunSessionChain(const std::string& session_dir,
                                              const std::string& config_dir, int64_t step_ns) {
  replay::MyoSources sources;
  sources.upper_dir = session_dir + "/upper_arm";
  sources.forearm_dir = session_dir + "/forearm";
  sources.robot_csv = session_dir + "/robot_state.csv";
  const replay::Recording rec = replay::LoadMyoRecording(sources);

  dds::InMemoryTransport transport;
  // Queues large enough that nothing is dropped between two chain steps.
  dds::EndpointOptions big;
  big.queue_capacity = 100000;
  auto emg_pub = transport.CreatePublisher<msg::EmgSample>();
  auto imu_pub = transport.CreatePublisher<msg::ImuSample>();
  auto robot_pub = transport.CreatePublisher<msg::RobotState>();
  auto out = transport.CreateSubscriber<msg::ArmImpedance>(big);

  auto posture_reader = config::ConfigReader::FromFile(config_dir + "/posture.yaml");
  posture_service::PostureNode posture(posture_service::ReadConfig(posture_reader), transport, big);
  auto coactivation_reader = config::ConfigReader::FromFile(config_dir + "/coactivation.yaml");
  coactivation_service::CoactivationNode coactivation(
      coactivation_service::ReadConfig(coactivation_reader), transport, big);
  // stiffness.yaml and damping.yaml ship the defaults of their node configs.
  stiffness_service::StiffnessNode stiffness(
      stiffness_service::StiffnessNodeConfig{}, transport, big,
      calibration::LoadCalibration(config_dir + "/calibration.yaml"));
  damping_service::DampingNode damping(
      damping_service::DampingNodeConfig{},
      damping::ReadDampingTable(config_dir + "/damping_table.yaml"), transport, big);

  std::vector<ArrivedImpedance> got;
  auto step = [&](int64_t now_ns) {
    posture.ProcessPending();
    coactivation.ProcessPending();
    stiffness.ProcessPending();
    damping.ProcessPending();
    out->Drain([&](const msg::ArmImpedance& m) { got.push_back({now_ns, m}); });
  };
  int64_t next_step = rec.first_stamp_ns() + step_ns;
  for (const replay::Entry& e : rec.entries()) {
    while (e.stamp_ns >= next_step) {
      step(next_step);
      next_step += step_ns;
    }
    switch (rec.streams[e.stream].type) {
      case replay::MsgType::kEmgSample:
        emg_pub->Publish(rec.MessageOf<msg::EmgSample>(e));
        break;
      case replay::MsgType::kImuSample:
        imu_pub->Publish(rec.MessageOf<msg::ImuSample>(e));
        break;
      case replay::MsgType::kRobotState:
        robot_pub->Publish(rec.MessageOf<msg::RobotState>(e));
        break;
      default:
        break;
    }
  }
  step(next_step);
  posture.Flush();
  step(next_step + step_ns);
  stiffness.Flush();
  damping.Flush();
  out->Drain([&](const msg::ArmImpedance& m) { got.push_back({next_step + step_ns, m}); });
  return got;
}

}  // namespace tonus::retuner_service::testing
