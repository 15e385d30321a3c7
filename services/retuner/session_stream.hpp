#pragma once
// The bundled session (replay/data/session-p5p7) through the estimation chain in one process, no
// DDS: posture, co-activation, stiffness and damping nodes over an InMemoryTransport with the
// shipped configs (deploy/config), fed in sensor-time order. The output is the arm/impedance
// stream the retuner receives in the main job, each sample with the sensor time at which the
// chain emitted it (its "arrival"). Used by the retuner's session test (chatter, issue 12).

#include <cstdint>
#include <string>
#include <vector>

#include "messages/messages.hpp"

namespace tonus::retuner_service::testing {

struct ArrivedImpedance {
  int64_t arrival_ns = 0;  // ns, sensor time of the chain step that emitted it
  msg::ArmImpedance impedance;
};

// Runs the chain over the session in `session_dir` with the configs of `config_dir`; the nodes
// are stepped every `step_ns` of sensor time (10 ms: the services' worker wake-ups are of this
// order). Throws (with the file named) when an input cannot be read.
std::vector<ArrivedImpedance> RunSessionChain(const std::string& session_dir,
                                              const std::string& config_dir,
                                              int64_t step_ns = 10'000'000);

}  // namespace tonus::retuner_service::testing
