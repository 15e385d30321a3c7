#include "tools/bench/lossless_run.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "dds/fastdds_transport.hpp"

namespace tonus::bench {
namespace {

// One lossless reader of a pipeline output, counting what arrives and when the last one did.
class Counter {
 public:
  virtual ~Counter() = default;
  virtual std::size_t Drain() = 0;  // samples taken now
  virtual int32_t matched() const = 0;
};

template <class Msg>
class TypedCounter final : public Counter {
 public:
  TypedCounter(dds::Transport& transport, const dds::EndpointOptions& options)
      : sub_(transport.CreateSubscriber<Msg>(options)) {}
  std::size_t Drain() override {
    return sub_->Drain([this](const Msg& m) { stamps_.push_back(m.stamp_ns); });
  }
  int32_t matched() const override { return sub_->status().matched_writers; }
  const std::vector<int64_t>& stamps() const { return stamps_; }

 private:
  std::unique_ptr<dds::Subscriber<Msg>> sub_;
  std::vector<int64_t> stamps_;  // stamp_ns of every sample taken, in arrival order
};

// The retuner publishes on its own 100 Hz clock from its start, also before this benchmark's
// reader matched its writer, so its total is not what this reader could receive. Counted instead
// from a status of the retuner taken after the match: sent = published at exit - published in
// that status, received = commands stamped after that status (both stamps on the host's clocks:
// the command's is the retuner's steady clock, the status' the system clock, shifted by the
// offset measured here). A command stamped just before the status may be counted or not yet
// (the tick publishes after taking its stamp), so a status with a command stamped within 5 ms
// before it is not used.
struct RetunerBaseline {
  int64_t steady_ns = 0;
  uint64_t published = 0;
};
bool PickBaseline(const std::vector<RetunerBaseline>& statuses, const std::vector<int64_t>& stamps,
                  RetunerBaseline* out) {
  constexpr int64_t kTickNs = 5'000'000;
  for (const auto& b : statuses) {
    bool clear = true;
    for (const int64_t t : stamps)
      clear = clear && !(t > b.steady_ns - kTickNs && t <= b.steady_ns);
    if (clear) {
      *out = b;
      return true;
    }
  }
  return false;
}

struct Output {
  LosslessTopic counts;
  std::unique_ptr<Counter> reader;
  bool replay_driven;  // ends with the replay (admittance is on the retuner's 100 Hz clock)
};

template <class Msg>
Output MakeOutput(dds::Transport& transport, const char* producer, bool replay_driven) {
  dds::EndpointOptions o;
  o.profile = dds::kProfileReplayLossless;
  o.overflow = dds::Overflow::kBackpressure;
  o.queue_capacity = 4096;
  Output out;
  out.counts.topic = std::string(msg::MessageTraits<Msg>::kTopic);
  out.counts.producer = producer;
  out.reader = std::make_unique<TypedCounter<Msg>>(transport, o);
  out.replay_driven = replay_driven;
  return out;
}

}  // namespace

std::string LosslessFigures::Text() const {
  std::ostringstream s;
  for (const auto& t : topics)
    s << "max speed: " << t.topic << " (" << t.producer << ") sent " << t.sent << " received "
      << t.received << (t.sent == t.received ? "" : "  LOST " + std::to_string(t.sent - t.received))
      << "\n";
  s << "max speed: cpu s";
  for (const auto& [name, cpu] : cpu_s) s << " " << name << " " << cpu;
  s << ", total " << cpu_total_s << " (load average " << load_average << ")\n";
  s << "max speed: " << sensor_samples << " sensor samples, " << recording_s
    << " s of recording; replay sent them in " << replay_s << " s, the chain was done after "
    << chain_s << " s: " << realtime_factor() << "x real time\n";
  return s.str();
}

LosslessFigures RunLosslessMaxSpeed(const PipelineArgs& args, const std::string& dir) {
  LosslessFigures f;
  Pipeline pipeline(args, true, dir);
  dds::DdsConfig config = BenchDdsConfig(args);
  dds::MakeLossless(&config);  // a lossless run's participants all are (docs/dds.md)
  dds::FastDdsTransport transport(config);
  std::vector<Output> outputs;
  outputs.push_back(MakeOutput<msg::ArmPosture>(transport, "posture", true));
  outputs.push_back(MakeOutput<msg::Coactivation>(transport, "coactivation", true));
  outputs.push_back(MakeOutput<msg::ArmStiffness>(transport, "stiffness", true));
  outputs.push_back(MakeOutput<msg::ArmImpedance>(transport, "damping", true));
  outputs.push_back(MakeOutput<msg::AdmittanceCommand>(transport, "retuner", false));
  dds::EndpointOptions status_options;
  status_options.queue_capacity = 8192;
  status_options.counted = false;
  auto status = transport.CreateSubscriber<msg::ProcessStatus>(status_options);
  std::map<std::string, msg::ProcessStatus> last_status;  // by process name (one pid each)
  const int64_t system_minus_steady = dds::SystemNowNs() - dds::SteadyNowNs();
  int64_t matched_system_ns = std::numeric_limits<int64_t>::max();
  std::vector<RetunerBaseline> retuner_statuses;  // taken after our readers matched
  const auto drain = [&] {
    bool replay_driven = false;
    for (auto& o : outputs) {
      const std::size_t n = o.reader->Drain();
      o.counts.received += n;
      replay_driven = replay_driven || (n > 0 && o.replay_driven);
    }
    status->Drain([&](const msg::ProcessStatus& s) {
      last_status[s.process.Str()] = s;
      if (s.process.Str() == "retuner" && !s.exiting && s.stamp_ns > matched_system_ns)
        retuner_statuses.push_back({s.stamp_ns - system_minus_steady, s.published});
    });
    return replay_driven;
  };
  // Wired before data: our readers must have matched the services' writers.
  if (!launch::WaitUntil(
          [&] {
            for (auto& o : outputs)
              if (o.reader->matched() < 1) return false;
            return true;
          },
          std::chrono::seconds(60)))
    throw std::runtime_error("the benchmark's readers did not match the pipeline within 60 s");
  matched_system_ns = dds::SystemNowNs();
  // Two retuner statuses after the match (1 Hz), so one of them can serve as the baseline.
  launch::WaitUntil(
      [&] {
        drain();
        return retuner_statuses.size() >= 2;
      },
      std::chrono::seconds(5));

  auto argv = ReplayArgs(args);
  const std::string summary = dir + "/replay_max.yaml";
  argv.insert(argv.end(), {"--max-speed", "--lossless", "--wait-subscribers", "1", "--wait-timeout",
                           "90", "--summary", summary});
  const auto& names = Pipeline::Names();
  std::map<std::string, double> cpu_before;
  for (const auto& n : names) cpu_before[n] = CpuSeconds(pipeline.Pid(n));
  launch::ChildProcess replay(argv, dir + "/replay_max.log");
  double replay_cpu = 0.0;  // the last figure seen while it ran
  std::map<std::string, double> cpu_at_last_arrival = cpu_before;  // the chain's end
  int64_t last_arrival_ns = 0;  // steady clock: the last replay-driven output here
  int64_t idle_since = 0;
  while (true) {
    transport.activity().WaitFor(std::chrono::milliseconds(20));
    const int64_t now = dds::SteadyNowNs();
    if (drain()) {
      last_arrival_ns = now;
      idle_since = 0;
      for (const auto& n : names) cpu_at_last_arrival[n] = CpuSeconds(pipeline.Pid(n));
    }
    if (replay.Running()) {
      replay_cpu = std::max(replay_cpu, CpuSeconds(replay.pid()));
      continue;
    }
    if (idle_since == 0) idle_since = now;
    if (now - idle_since > 2'000'000'000) break;  // 2 s with nothing more: the chain is done
  }
  f.cpu_s.emplace_back("replay", replay_cpu);
  for (const auto& n : names) f.cpu_s.emplace_back(n, cpu_at_last_arrival[n] - cpu_before[n]);
  for (const auto& c : f.cpu_s) f.cpu_total_s += c.second;
  {
    std::ifstream load("/proc/loadavg");
    std::getline(load, f.load_average);
  }
  const int code = replay.Stop();
  if (code != 0)
    throw std::runtime_error("replay exited " + std::to_string(code) + ":\n" + replay.Log());
  // Downstream first; each service's last status (sent on exit, after its writers' samples were
  // acknowledged) carries what it published.
  for (auto it = names.rbegin(); it != names.rend(); ++it) {
    const int service_code = pipeline.Stop(*it);
    drain();
    if (service_code != 0)
      throw std::runtime_error("tonus-" + *it + " exited " + std::to_string(service_code) +
                               " (see " + dir + "/" + *it + ".log)");
  }
  launch::WaitUntil(
      [&] {
        drain();
        for (auto& o : outputs) {
          const auto s = last_status.find(o.counts.producer);
          if (s == last_status.end() || !s->second.exiting) return false;
          // (admittance: its acknowledged samples are in our reader's history; drained below)
          if (o.replay_driven && o.counts.received < s->second.published) return false;
        }
        return true;
      },
      std::chrono::seconds(10));
  drain();
  auto* admittance =
      static_cast<TypedCounter<msg::AdmittanceCommand>*>(outputs.back().reader.get());
  RetunerBaseline baseline;
  if (!PickBaseline(retuner_statuses, admittance->stamps(), &baseline))
    throw std::runtime_error("no usable status of tonus-retuner after the benchmark matched");
  for (auto& o : outputs) {
    const auto s = last_status.find(o.counts.producer);
    if (s == last_status.end() || !s->second.exiting)
      throw std::runtime_error("no exit status from tonus-" + o.counts.producer);
    o.counts.sent = s->second.published;
    if (o.reader.get() == admittance) {
      o.counts.sent -= baseline.published;
      o.counts.received = static_cast<uint64_t>(
          std::count_if(admittance->stamps().begin(), admittance->stamps().end(),
                        [&](int64_t t) { return t > baseline.steady_ns; }));
    }
    f.sent += o.counts.sent;
    f.received += o.counts.received;
    f.topics.push_back(o.counts);
  }
  const YAML::Node s = YAML::LoadFile(summary);
  f.sensor_samples = s["sent_total"].as<uint64_t>();
  f.recording_s = s["recording_duration_s"].as<double>();
  f.replay_s = s["wall_s"].as<double>();
  const auto start_ns = s["start_steady_ns"].as<int64_t>();
  f.chain_s = static_cast<double>(last_arrival_ns - start_ns) * 1e-9;
  return f;
}

}  // namespace tonus::bench
