#include "replay/replay_node.hpp"

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>
#include <type_traits>

namespace tonus::replay {
namespace {

constexpr int64_t kSliceNs = 20'000'000;         // ns, longest sleep between shutdown checks
constexpr int64_t kWarnEveryNs = 2'000'000'000;  // ns, rate limit of repeated warnings

void SleepNs(int64_t ns) {
  if (ns > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(ns));
}

}  // namespace

// Type-erased publisher of one stream.
class ReplayNode::StreamPublisher {
 public:
  virtual ~StreamPublisher() = default;
  // Publishes the entry's message shifted by `step`. False when the middleware refused it.
  // `retrying`: the caller retries a refused sample (not counted as lost; CountRefused() when
  // it gives up).
  virtual bool Publish(const Recording& rec, const ReplayPlan& plan, uint32_t stream,
                       const ReplayPlan::Step& step, bool retrying) = 0;
  virtual void CountRefused() = 0;
  virtual int32_t matched() const = 0;
  virtual bool WaitForAcknowledgments(std::chrono::nanoseconds timeout) = 0;
  virtual const std::string& profile() const = 0;
};

namespace {

template <class Msg>
class TypedPublisher final : public ReplayNode::StreamPublisher {
 public:
  explicit TypedPublisher(std::unique_ptr<dds::Publisher<Msg>> pub) : pub_(std::move(pub)) {}
  bool Publish(const Recording& rec, const ReplayPlan& plan, uint32_t stream,
               const ReplayPlan::Step& step, bool retrying) override {
    Msg m = rec.MessageOf<Msg>(rec.entries()[step.entry]);  // trivially copyable: no allocation
    if (step.shift_ns != 0) {
      m.stamp_ns += step.shift_ns;
      m.source_stamp_ns += step.shift_ns;
    }
    if (step.loop > 0) {
      if constexpr (std::is_same_v<Msg, msg::EmgSample> || std::is_same_v<Msg, msg::ImuSample>)
        m.seq += plan.SeqShift(stream, m.armband, step.loop);
    }
    return retrying ? pub_->TryPublish(m) : pub_->Publish(m);
  }
  void CountRefused() override { pub_->CountRefused(); }
  int32_t matched() const override { return pub_->matched(); }
  bool WaitForAcknowledgments(std::chrono::nanoseconds timeout) override {
    return pub_->WaitForAcknowledgments(timeout);
  }
  const std::string& profile() const override { return pub_->profile(); }

 private:
  std::unique_ptr<dds::Publisher<Msg>> pub_;
};

}  // namespace

ReplayNode::ReplayNode(const ReplayConfig& config, const Recording& recording,
                       dds::Transport& transport, const dds::EndpointOptions& endpoint)
    : config_(config), recording_(recording), transport_(transport), plan_(recording, config) {
  lossless_ = endpoint.profile == dds::kProfileReplayLossless;
  for (uint32_t s = 0; s < recording.streams.size(); ++s) {
    const Stream& stream = recording.streams[s];
    dds::EndpointOptions options = endpoint;
    options.topic = stream.topic;
    // The calibration stays transient local also under --lossless (late joiners must get it),
    // as the calibration service does.
    if (stream.type == MsgType::kCalibration) options.profile = dds::kProfileCalibration;
    publishers_.push_back(VisitType(stream.type, [&](auto* tag) {
      using Msg = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
      std::unique_ptr<StreamPublisher> p =
          std::make_unique<TypedPublisher<Msg>>(transport.CreatePublisher<Msg>(options));
      return p;
    }));
    TopicCounts c;
    c.topic = stream.topic;
    c.type = std::string(VisitType(stream.type, [](auto* tag) {
      using Msg = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
      return msg::MessageTraits<Msg>::kRosType;
    }));
    c.profile = publishers_.back()->profile();
    c.loaded = recording.CountOf(s);
    c.in_window = plan_.InWindow(s);
    c.skipped = stream.skipped;
    counts_.push_back(c);
  }
}

ReplayNode::~ReplayNode() = default;

bool ReplayNode::AllMatched(int n, std::string* missing) const {
  std::string m;
  for (std::size_t s = 0; s < publishers_.size(); ++s) {
    const int32_t got = publishers_[s]->matched();
    if (got < n) m += (m.empty() ? "" : ", ") + counts_[s].topic + " " + std::to_string(got);
  }
  if (missing) *missing = m;
  return m.empty();
}

bool ReplayNode::PublishStep(const ReplayPlan::Step& step, const service::ShutdownFlag* shutdown) {
  const uint32_t s = recording_.entries()[step.entry].stream;
  TopicCounts& c = counts_[s];
  ReplayPlan::Step shifted = step;
  shifted.shift_ns += restamp_offset_ns_;
  c.max_matched = std::max(c.max_matched, publishers_[s]->matched());
  const bool retrying = lossless_ && shutdown != nullptr;
  while (true) {
    if (publishers_[s]->Publish(recording_, plan_, s, shifted, retrying)) {
      ++c.sent;
      const Entry& e = recording_.entries()[step.entry];
      int armband = -1;
      if (recording_.streams[s].type == MsgType::kEmgSample)
        armband = recording_.MessageOf<msg::EmgSample>(e).armband;
      else if (recording_.streams[s].type == MsgType::kImuSample)
        armband = recording_.MessageOf<msg::ImuSample>(e).armband;
      if (armband == 0 || armband == 1) ++c.sent_by_armband[static_cast<std::size_t>(armband)];
      last_offset_ns_ = std::max(last_offset_ns_, step.offset_ns);
      return true;
    }
    // A lossless writer refuses only after its history stayed full for max_blocking_time (60 s):
    // a reader stalled; keep trying (nothing may be dropped) unless we are asked to stop.
    if (!retrying || shutdown->requested()) {
      if (retrying) publishers_[s]->CountRefused();  // given up: now it is lost
      ++c.failed;
      return false;
    }
    ++c.retries;
    const int64_t now = service::SteadyNowNs();
    if (now - last_warn_ns_ > kWarnEveryNs) {
      last_warn_ns_ = now;
      spdlog::warn(
          "{}: DDS refused a sample (a reader not taking samples for max_blocking_time, or the "
          "transport out of buffers); retrying it, nothing is dropped ({} retries)",
          c.topic, c.retries);
    }
    // A refusal can also be immediate (transport out of buffers): do not spin on it.
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

std::size_t ReplayNode::PublishPending(std::size_t max) {
  std::size_t n = 0;
  ReplayPlan::Step step;
  while (n < max && plan_.At(next_, &step)) {
    loops_started_ = std::max(loops_started_, step.loop + 1);
    PublishStep(step, nullptr);
    ++next_;
    ++n;
  }
  return n;
}

void ReplayNode::PollEvents() {
  dds::StatusEvent e;
  while (transport_.events().TryPop(&e)) {
    if (e.kind == dds::StatusKind::kIncompatibleQos)
      spdlog::warn("{}: a reader has incompatible QoS (profile {}); run it with --lossless too?",
                   e.topic.Str(), lossless_ ? dds::kProfileReplayLossless : "live");
    else
      spdlog::debug("{}: {} (total {}, current {})", e.topic.Str(), dds::ToString(e.kind),
                    e.total_count, e.current_count);
  }
}

int ReplayNode::Run(service::ShutdownFlag shutdown) {
  try {
    if (plan_.size() == 0) {
      spdlog::error("nothing to replay: no sample in the window [{} s, {} s) of {}",
                    config_.start_s, config_.end_s, recording_.source);
      return 3;
    }
    if (config_.wait_subscribers > 0) {
      const int64_t deadline =
          service::SteadyNowNs() + static_cast<int64_t>(config_.wait_timeout_s * 1e9);
      std::string missing;
      spdlog::info("waiting for {} matched reader(s) per topic", config_.wait_subscribers);
      while (!AllMatched(config_.wait_subscribers, &missing)) {
        if (shutdown.requested()) return 0;
        if (service::SteadyNowNs() > deadline) {
          spdlog::error("no {} matched reader(s) within {} s on: {} (matched now)",
                        config_.wait_subscribers, config_.wait_timeout_s, missing);
          return 1;
        }
        PollEvents();
        SleepNs(10'000'000);
      }
      SleepNs(static_cast<int64_t>(config_.settle_s * 1e9));
    }

    ProgressBar progress(progress_enabled_);
    const int64_t start = service::SteadyNowNs();
    start_steady_ns_ = start;
    if (config_.restamp) restamp_offset_ns_ = service::SystemNowNs() - plan_.window_start_ns();
    const double window_s = static_cast<double>(plan_.period_ns()) * 1e-9;
    uint64_t sent = 0;
    ReplayPlan::Step step;
    while (plan_.At(next_, &step)) {
      if (shutdown.requested()) {
        interrupted_ = true;
        break;
      }
      if (!config_.max_speed) {
        const int64_t due =
            start + static_cast<int64_t>(static_cast<double>(step.offset_ns) / config_.speed);
        bool stop = false;
        for (int64_t now = service::SteadyNowNs(); now < due; now = service::SteadyNowNs()) {
          if (shutdown.requested()) {
            stop = true;
            break;
          }
          PollEvents();
          progress.Update(static_cast<double>(step.offset_ns - step.shift_ns) * 1e-9 / window_s,
                          step.loop, config_.loops, window_s, sent);
          SleepNs(std::min(kSliceNs, due - now));
        }
        if (stop) {
          interrupted_ = true;
          break;
        }
      }
      loops_started_ = std::max(loops_started_, step.loop + 1);
      if (PublishStep(step, &shutdown)) ++sent;
      ++next_;
      if ((next_ & 255u) == 0) {
        PollEvents();
        progress.Update(static_cast<double>(step.offset_ns - step.shift_ns) * 1e-9 / window_s,
                        step.loop, config_.loops, window_s, sent);
      }
    }
    wall_s_ = static_cast<double>(service::SteadyNowNs() - start) * 1e-9;
    progress.Update(1.0, std::max<int64_t>(0, loops_started_ - 1), config_.loops, window_s, sent);
    progress.Finish();
    // Reliable writers: what is still in the history is lost when the writer goes away.
    // Interrupted: stop promptly (at most 1 s for the acknowledgements).
    const double ack_s =
        interrupted_ ? std::min(1.0, config_.ack_timeout_s) : config_.ack_timeout_s;
    const auto ack_timeout = std::chrono::nanoseconds(static_cast<int64_t>(ack_s * 1e9));
    for (std::size_t s = 0; s < publishers_.size(); ++s) {
      if (!publishers_[s]->WaitForAcknowledgments(ack_timeout)) {
        all_acknowledged_ = false;
        spdlog::warn("{}: not every sample acknowledged within {} s", counts_[s].topic, ack_s);
      }
    }
    PollEvents();
    for (std::size_t s = 0; s < publishers_.size(); ++s)
      counts_[s].matched = publishers_[s]->matched();
    uint64_t total = 0, failed = 0;
    std::string unread;
    bool anyone = false;
    for (auto& c : counts_) {
      total += c.sent;
      failed += c.failed;
      c.max_matched = std::max(c.max_matched, c.matched);
      if (c.max_matched > 0)
        anyone = true;
      else
        unread += (unread.empty() ? "" : ", ") + c.topic;
    }
    if (total == 0) {
      spdlog::error("nothing was replayed");
      return 3;
    }
    // Failures that speak: samples sent into nothing are not a successful replay.
    if (!anyone) {
      spdlog::error(
          "no subscriber matched any topic ({}): {} samples were sent into nothing (is the "
          "pipeline on this domain and transport? --transport udp on both sides?)",
          unread, total);
      return 1;
    }
    if (!unread.empty())
      spdlog::warn("no subscriber ever matched {}: those samples went nowhere", unread);
    if (failed > 0) {
      spdlog::error("{} sample(s) refused by the middleware and NOT delivered", failed);
      return 3;
    }
    return 0;
  } catch (const std::exception& e) {  // the loop never throws: report and stop
    spdlog::error("replay stopped: {}", e.what());
    return 3;
  }
}

ReplaySummary ReplayNode::summary() const {
  ReplaySummary s;
  s.source = recording_.source;
  s.mode = config_.max_speed ? "max_speed" : "real_time";
  s.speed = config_.speed;
  const double first = static_cast<double>(recording_.first_stamp_ns());
  s.window_start_s = (static_cast<double>(plan_.window_start_ns()) - first) * 1e-9;
  s.window_end_s = s.window_start_s + static_cast<double>(plan_.period_ns()) * 1e-9;
  s.period_s = static_cast<double>(plan_.period_ns()) * 1e-9;
  s.loops_started = loops_started_;
  s.interrupted = interrupted_;
  s.all_acknowledged = all_acknowledged_;
  s.wall_s = wall_s_;
  s.start_steady_ns = start_steady_ns_;
  s.recording_s = last_offset_ns_ < 0 ? 0.0 : static_cast<double>(last_offset_ns_) * 1e-9;
  s.topics = counts_;
  for (const auto& c : counts_) {
    s.sent += c.sent;
    s.skipped += c.skipped;
  }
  for (const auto& issue : recording_.report.issues) {
    if (s.issues.size() >= 100) break;
    s.issues.push_back(issue.ToString());
  }
  s.issue_count = recording_.report.issues.size() + recording_.report.issues_dropped;
  return s;
}

std::string SummaryToYaml(const ReplaySummary& s) {
  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "source" << YAML::Value << s.source;
  y << YAML::Key << "mode" << YAML::Value << s.mode;
  y << YAML::Key << "speed" << YAML::Value << s.speed;
  y << YAML::Key << "window" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
    << "start_s" << YAML::Value << s.window_start_s << YAML::Key << "end_s" << YAML::Value
    << s.window_end_s << YAML::Key << "period_s" << YAML::Value << s.period_s << YAML::EndMap;
  y << YAML::Key << "loops_started" << YAML::Value << s.loops_started;
  y << YAML::Key << "interrupted" << YAML::Value << s.interrupted;
  y << YAML::Key << "all_acknowledged" << YAML::Value << s.all_acknowledged;
  y << YAML::Key << "wall_s" << YAML::Value << s.wall_s;
  y << YAML::Key << "start_steady_ns" << YAML::Value << s.start_steady_ns;
  y << YAML::Key << "recording_duration_s" << YAML::Value << s.recording_s;
  y << YAML::Key << "sent_total" << YAML::Value << s.sent;
  y << YAML::Key << "skipped_total" << YAML::Value << s.skipped;
  // Sent per topic, and per armband for the Myo topics ("<topic>/upper_arm", "<topic>/forearm").
  y << YAML::Key << "sent" << YAML::Value << YAML::BeginMap;
  for (const auto& c : s.topics) {
    y << YAML::Key << c.topic << YAML::Value << c.sent;
    if (c.type == msg::MessageTraits<msg::EmgSample>::kRosType ||
        c.type == msg::MessageTraits<msg::ImuSample>::kRosType) {
      y << YAML::Key << c.topic + "/upper_arm" << YAML::Value << c.sent_by_armband[0];
      y << YAML::Key << c.topic + "/forearm" << YAML::Value << c.sent_by_armband[1];
    }
  }
  y << YAML::EndMap;
  y << YAML::Key << "topics" << YAML::Value << YAML::BeginMap;
  for (const auto& c : s.topics) {
    y << YAML::Key << c.topic << YAML::Value << YAML::Flow << YAML::BeginMap;
    y << YAML::Key << "type" << YAML::Value << c.type;
    y << YAML::Key << "profile" << YAML::Value << c.profile;
    y << YAML::Key << "loaded" << YAML::Value << c.loaded;
    y << YAML::Key << "in_window" << YAML::Value << c.in_window;
    y << YAML::Key << "sent" << YAML::Value << c.sent;
    y << YAML::Key << "skipped" << YAML::Value << c.skipped;
    y << YAML::Key << "failed" << YAML::Value << c.failed;
    y << YAML::Key << "retries" << YAML::Value << c.retries;
    y << YAML::Key << "matched" << YAML::Value << c.matched;
    y << YAML::Key << "max_matched" << YAML::Value << c.max_matched;
    y << YAML::EndMap;
  }
  y << YAML::EndMap;
  y << YAML::Key << "issue_count" << YAML::Value << s.issue_count;
  y << YAML::Key << "issues" << YAML::Value << YAML::BeginSeq;
  for (const auto& i : s.issues) y << i;
  y << YAML::EndSeq;
  y << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

std::string SummaryToText(const ReplaySummary& s) {
  std::ostringstream out;
  std::size_t width = 5;
  for (const auto& c : s.topics) width = std::max(width, c.topic.size());
  for (const auto& c : s.topics) {
    out << "replay: " << c.topic << std::string(width - c.topic.size(), ' ') << "  sent " << c.sent
        << "  skipped " << c.skipped;
    if (c.failed > 0) out << "  FAILED " << c.failed;
    if (c.retries > 0) out << "  retries " << c.retries;
    out << "\n";
  }
  out << "replay: total" << std::string(width - 5, ' ') << "  sent " << s.sent << "  skipped "
      << s.skipped << "  (" << s.loops_started << " loop(s), " << s.wall_s << " s"
      << (s.interrupted ? ", interrupted" : "")
      << (s.all_acknowledged ? "" : ", NOT all acknowledged") << ")\n";
  return out.str();
}

void ProgressBar::Update(double fraction, int64_t loop, int loops, double recording_s,
                         uint64_t sent) {
  if (!enabled_) return;
  const int64_t now = service::SteadyNowNs();
  if (drawn_ && now - last_draw_ns_ < 100'000'000 && fraction < 1.0) return;
  last_draw_ns_ = now;
  drawn_ = true;
  fraction = std::clamp(fraction, 0.0, 1.0);
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(std::lround(fraction * kWidth));
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::string loop_text;
  if (loops != 1)
    loop_text =
        " loop " + std::to_string(loop + 1) + (loops > 0 ? "/" + std::to_string(loops) : "");
  std::fprintf(out_, "\r[%s] %3d%% %7.2f/%.2f s%s  %llu sent ", bar.c_str(),
               static_cast<int>(std::lround(fraction * 100)), fraction * recording_s, recording_s,
               loop_text.c_str(), static_cast<unsigned long long>(sent));
  std::fflush(out_);
}

void ProgressBar::Finish() {
  if (enabled_ && drawn_) std::fprintf(out_, "\n");
  drawn_ = false;
}

}  // namespace tonus::replay
