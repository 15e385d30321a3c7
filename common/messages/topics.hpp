// Topic names and type names of every Tonus message (spec §3), in one place.
//  - topic: ROS 2 form "rt/tonus/<topic>" (ROS 2 maps its topic "/tonus/<topic>" to the DDS
//    topic "rt/tonus/<topic>").
//  - dds_type: the type name on the wire, as fastddsgen -typeros2 and rosidl register it.
//  - ros_type: the ROS 2 interface name, as rosbag2's metadata.yaml and `ros2 topic` print it.
#pragma once

#include <string_view>

#include "messages/messages.hpp"

namespace tonus::msg {

inline constexpr char kTopicEmg[] = "rt/tonus/myo/emg";
inline constexpr char kTopicImu[] = "rt/tonus/myo/imu";
inline constexpr char kTopicRobotState[] = "rt/tonus/robot/state";
inline constexpr char kTopicPosture[] = "rt/tonus/arm/posture";
inline constexpr char kTopicCoactivation[] = "rt/tonus/arm/coactivation";
inline constexpr char kTopicStiffness[] = "rt/tonus/arm/stiffness";
inline constexpr char kTopicImpedance[] = "rt/tonus/arm/impedance";
inline constexpr char kTopicAdmittance[] = "rt/tonus/controller/admittance";
inline constexpr char kTopicCalibration[] = "rt/tonus/calibration";
inline constexpr char kTopicStatus[] = "rt/tonus/status";
inline constexpr char kTopicMyoStatus[] = "rt/tonus/myo/status";

// Compile-time facts about one message type: its default topic and its type names.
template <class Msg>
struct MessageTraits;

#define TONUS_MSG_TRAITS(T, TOPIC)                                            \
  template <>                                                                 \
  struct MessageTraits<T> {                                                   \
    static constexpr std::string_view kName = #T;                             \
    static constexpr std::string_view kTopic = TOPIC;                         \
    static constexpr std::string_view kDdsType = "tonus::msg::dds_::" #T "_"; \
    static constexpr std::string_view kRosType = "tonus/msg/" #T;             \
  };
TONUS_MSG_TRAITS(EmgSample, kTopicEmg)
TONUS_MSG_TRAITS(ImuSample, kTopicImu)
TONUS_MSG_TRAITS(RobotState, kTopicRobotState)
TONUS_MSG_TRAITS(ArmPosture, kTopicPosture)
TONUS_MSG_TRAITS(Coactivation, kTopicCoactivation)
TONUS_MSG_TRAITS(ArmStiffness, kTopicStiffness)
TONUS_MSG_TRAITS(ArmImpedance, kTopicImpedance)
TONUS_MSG_TRAITS(AdmittanceCommand, kTopicAdmittance)
TONUS_MSG_TRAITS(Calibration, kTopicCalibration)
TONUS_MSG_TRAITS(ProcessStatus, kTopicStatus)
TONUS_MSG_TRAITS(MyoStatus, kTopicMyoStatus)
#undef TONUS_MSG_TRAITS

// All data topics, in data-flow order (for recorders and tools that list them; the status topic
// rt/tonus/status and rt/tonus/myo/status are diagnostics and not among them).
struct TopicInfo {
  std::string_view topic;
  std::string_view dds_type;
  std::string_view ros_type;
};
inline constexpr TopicInfo kAllTopics[] = {
#define TONUS_MSG_TOPIC_INFO(T) \
  {MessageTraits<T>::kTopic, MessageTraits<T>::kDdsType, MessageTraits<T>::kRosType},
    TONUS_MSG_FOR_EACH_TYPE(TONUS_MSG_TOPIC_INFO)
#undef TONUS_MSG_TOPIC_INFO
};

}  // namespace tonus::msg
