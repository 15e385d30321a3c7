#include "replay/record_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <type_traits>

#include "replay/bag_io.hpp"
#include "replay/recording_source.hpp"

namespace tonus::replay {
bool RecordConfig::IsValid(std::string* why) const {
  std::ostringstream m;
  if (output.empty())
    m << "output = '' must name the bag directory";
  else if (!(std::isfinite(duration_s) && duration_s >= 0.0))
    m << "duration_s = " << duration_s << " must be >= 0 (0 = until SIGINT/SIGTERM)";
  else if (queue_capacity < 1)
    m << "queue_capacity = " << queue_capacity << " must be >= 1";
  else {
    for (const auto& t : topics)
      if (!TonusTopic(t, nullptr, nullptr)) {
        std::string all;
        for (const auto& info : msg::kAllTopics)
          all += (all.empty() ? "" : ", ") + std::string(info.topic);
        m << "topics: '" << t << "' is not a Tonus topic (" << all << ")";
        break;
      }
    std::string bag_why;
    if (m.str().empty() && !bag.IsValid(&bag_why)) m << "bag." << bag_why;
  }
  if (m.str().empty()) return true;
  if (why) *why = m.str();
  return false;
}

void BagRecorder::Record(const dds::RecordedSample& sample) noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    const std::string topic(sample.topic);
    auto it = index_.find(topic);
    if (it == index_.end()) {
      recording::BagTopic t;
      t.name = recording::RosTopicName(topic);
      t.type = std::string(sample.ros_type);
      t.serialization_format = "cdr";
      t.offered_qos_profiles = recording::SerializeOfferedQos({OfferedQosOf(sample.profile)});
      const int64_t id = writer_->AddTopic(t);
      it = index_.emplace(topic, counts_.size()).first;
      counts_.push_back({topic, 0});
      ids_.push_back(id);
    }
    writer_->Write(ids_[it->second], sample.stamp_ns, sample.cdr, sample.cdr_size);
    ++counts_[it->second].recorded;
  } catch (const std::exception& e) {
    if (errors_++ == 0) first_error_ = e.what();
  } catch (...) {
    if (errors_++ == 0) first_error_ = "unknown error";
  }
}

std::vector<BagRecorder::TopicCount> BagRecorder::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}
uint64_t BagRecorder::errors() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return errors_;
}
std::string BagRecorder::first_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return first_error_;
}

class RecordNode::TopicSubscriber {
 public:
  virtual ~TopicSubscriber() = default;
  virtual std::size_t Drain() = 0;  // the tap records every taken sample
  virtual dds::SubscriberStatus status() const = 0;
  virtual const std::string& topic() const = 0;
  virtual const std::string& profile() const = 0;
};

namespace {

template <class Msg>
class TypedSubscriber final : public RecordNode::TopicSubscriber {
 public:
  explicit TypedSubscriber(std::unique_ptr<dds::Subscriber<Msg>> sub) : sub_(std::move(sub)) {}
  std::size_t Drain() override {
    return sub_->Drain([](const Msg&) {});
  }
  dds::SubscriberStatus status() const override { return sub_->status(); }
  const std::string& topic() const override { return sub_->topic(); }
  const std::string& profile() const override { return sub_->profile(); }

 private:
  std::unique_ptr<dds::Subscriber<Msg>> sub_;
};

}  // namespace

RecordNode::RecordNode(const RecordConfig& config, dds::Transport& transport,
                       const dds::EndpointOptions& endpoint)
    : config_(config), transport_(transport) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument("record: " + why);
  std::vector<std::string> wanted;
  for (const auto& t : config.topics) {
    std::string dds_name;
    TonusTopic(t, nullptr, &dds_name);
    wanted.push_back(dds_name);
  }
  writer_ = std::make_unique<recording::BagWriter>(config.output, config.bag);
  recorder_ = std::make_unique<BagRecorder>(writer_.get());
  // The tap serialises every sample the worker takes (Direction::kTaken) into the bag.
  transport.set_recorder(recorder_.get());
  try {
#define TONUS_RECORD_SUBSCRIBE(T)                                                                  \
  {                                                                                                \
    const std::string topic(msg::MessageTraits<msg::T>::kTopic);                                   \
    if (wanted.empty() || std::find(wanted.begin(), wanted.end(), topic) != wanted.end()) {        \
      dds::EndpointOptions options = endpoint;                                                     \
      options.topic = topic;                                                                       \
      options.queue_capacity = config.queue_capacity;                                              \
      /* transient local also under --lossless: late joiners get the current calibration */        \
      if (std::is_same_v<msg::T, msg::Calibration>) options.profile = dds::kProfileCalibration;    \
      subscribers_.push_back(                                                                      \
          std::make_unique<TypedSubscriber<msg::T>>(transport.CreateSubscriber<msg::T>(options))); \
    }                                                                                              \
  }
    TONUS_MSG_FOR_EACH_TYPE(TONUS_RECORD_SUBSCRIBE)
#undef TONUS_RECORD_SUBSCRIBE
  } catch (...) {
    transport.set_recorder(nullptr);
    throw;
  }
  transport.set_recorder(nullptr);  // only our subscribers record
}

RecordNode::~RecordNode() {
  try {
    Close();
  } catch (const std::exception& e) {
    spdlog::error("record: closing {}: {}", config_.output, e.what());
  }
}

std::size_t RecordNode::ProcessPending() {
  std::size_t n = 0;
  for (auto& s : subscribers_) n += s->Drain();
  return n;
}

void RecordNode::Close() {
  if (!writer_) return;
  ProcessPending();
  writer_->Close();
}

int RecordNode::Run(service::ShutdownFlag shutdown) {
  const int64_t start = service::SteadyNowNs();
  const int64_t stop =
      config_.duration_s > 0.0 ? start + static_cast<int64_t>(config_.duration_s * 1e9) : 0;
  try {
    spdlog::info("recording {} topic(s) into {}", subscribers_.size(), config_.output);
    while (!shutdown.requested() && (stop == 0 || service::SteadyNowNs() < stop)) {
      transport_.activity().WaitFor(std::chrono::milliseconds(20));
      ProcessPending();
      dds::StatusEvent e;
      while (transport_.events().TryPop(&e)) {
        if (e.kind == dds::StatusKind::kIncompatibleQos)
          spdlog::warn("{}: a writer offers incompatible QoS (use --lossless on both sides?)",
                       e.topic.Str());
        else if (e.kind == dds::StatusKind::kQueueOverflow)
          spdlog::warn("{}: recorder queue overflow: samples dropped", e.topic.Str());
      }
    }
    wall_s_ = static_cast<double>(service::SteadyNowNs() - start) * 1e-9;
    Close();
  } catch (const std::exception& e) {
    spdlog::error("record: {}", e.what());
    return 3;
  }
  return recorder_->errors() == 0 ? 0 : 3;
}

RecordSummary RecordNode::summary() const {
  RecordSummary s;
  s.output = config_.output;
  const auto counts = recorder_->counts();
  for (const auto& sub : subscribers_) {
    RecordSummary::Topic t;
    t.topic = sub->topic();
    t.profile = sub->profile();
    t.dropped = sub->status().dropped;
    for (const auto& c : counts)
      if (c.topic == t.topic) t.recorded = c.recorded;
    s.recorded += t.recorded;
    s.topics.push_back(t);
  }
  s.write_errors = recorder_->errors();
  s.first_error = recorder_->first_error();
  s.wall_s = wall_s_;
  return s;
}

std::string RecordSummaryToText(const RecordSummary& s) {
  std::ostringstream out;
  std::size_t width = 5;
  for (const auto& t : s.topics) width = std::max(width, t.topic.size());
  for (const auto& t : s.topics) {
    out << "record: " << t.topic << std::string(width - t.topic.size(), ' ') << "  recorded "
        << t.recorded;
    if (t.dropped > 0) out << "  DROPPED " << t.dropped;
    out << "\n";
  }
  out << "record: total" << std::string(width - 5, ' ') << "  recorded " << s.recorded << "  ("
      << s.wall_s << " s) -> " << s.output << "\n";
  if (s.write_errors > 0)
    out << "record: " << s.write_errors << " write error(s), first: " << s.first_error << "\n";
  return out.str();
}

}  // namespace tonus::replay
