#include "tools/monitor/monitor_node.hpp"

#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <cmath>
#include <sstream>
#include <thread>

#include "core/csv.hpp"
#include "messages/cell.hpp"

namespace tonus::monitor {
namespace {

using core::FormatDouble;

template <std::size_t N>
void WriteArray(std::ofstream& out, const std::array<double, N>& values) {
  for (double v : values) out << ',' << FormatDouble(v);
}

std::string Columns(const std::string& prefix, const char* const* names, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += "," + prefix + names[i];
  return s;
}

// The service's endpoint options for Msg (lossless or live), in `cell` when it is set.
template <class Msg>
dds::EndpointOptions CellEndpoint(const service::ServiceContext& context,
                                  const std::optional<std::string>& cell, std::size_t depth) {
  dds::EndpointOptions o = context.Endpoint<Msg>(depth);
  o.cell = cell;
  return o;
}

const char* const kMatrixNames[9] = {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"};

void Open(std::ofstream* out, const std::string& path, const std::string& header) {
  out->open(path, std::ios::trunc);
  if (!*out) throw std::runtime_error("cannot write '" + path + "'");
  *out << header << '\n';
}

}  // namespace

MonitorNode::MonitorNode(std::string output_dir, dds::Transport& transport,
                         const service::ServiceContext& context, std::optional<std::string> cell)
    : output_dir_(std::move(output_dir)), cell_(cell ? *cell : transport.cell()) {
  ::mkdir(output_dir_.c_str(), 0755);
  const std::string dir = output_dir_ + "/";
  const std::string stamps = "stamp_ns,source_stamp_ns,arrival_ns";
  Open(&posture_csv_, dir + "posture.csv",
       stamps + ",q1,q2,q3,q4,q5,q6,q7,alpha,wx,wy,wz,flags,valid");
  Open(&coactivation_csv_, dir + "coactivation.csv",
       stamps + ",p,coc,envelope_biceps,envelope_triceps,level,valid");
  Open(&stiffness_csv_, dir + "stiffness.csv",
       stamps + Columns("k", kMatrixNames, 9) + ",c,p,manipulability,method,valid,degraded");
  Open(&impedance_csv_, dir + "impedance.csv",
       stamps + Columns("m", kMatrixNames, 9) + Columns("d", kMatrixNames, 9) +
           Columns("k", kMatrixNames, 9) + ",level,extrapolated,valid");
  Open(&admittance_csv_, dir + "admittance.csv",
       stamps + Columns("md", kMatrixNames, 9) + Columns("dd", kMatrixNames, 9) +
           ",mode,stability_margin,passivity_margin");
  Open(&reasons_csv_, dir + "admittance_reasons.txt", "# stamp_ns mode reason (on every change)");
  Open(&events_csv_, dir + "events.csv", "steady_ns,kind,topic,total_count,current_count");
  Open(&status_csv_, dir + "status.csv",
       "arrival_ns,stamp_ns,process,pid,seq,uptime_s,exiting,exit_code,published,publish_failed,"
       "received,dropped,sample_lost,unmatched,listener_errors,events_dropped,inputs,outputs,"
       "invalid,failures");
  const std::size_t depth = 4096;
  posture_ = transport.CreateSubscriber<msg::ArmPosture>(
      CellEndpoint<msg::ArmPosture>(context, cell, depth));
  coactivation_ = transport.CreateSubscriber<msg::Coactivation>(
      CellEndpoint<msg::Coactivation>(context, cell, depth));
  stiffness_ = transport.CreateSubscriber<msg::ArmStiffness>(
      CellEndpoint<msg::ArmStiffness>(context, cell, depth));
  impedance_ = transport.CreateSubscriber<msg::ArmImpedance>(
      CellEndpoint<msg::ArmImpedance>(context, cell, depth));
  admittance_ = transport.CreateSubscriber<msg::AdmittanceCommand>(
      CellEndpoint<msg::AdmittanceCommand>(context, cell, depth));
  dds::EndpointOptions status;  // its own profile also under --lossless (diagnostics)
  status.queue_capacity = 1024;
  status.counted = false;
  status.cell = cell;
  status_ = transport.CreateSubscriber<msg::ProcessStatus>(status);
}

// Every status to status.csv; a process whose status shows lost or refused samples is warned
// about once per change of those counts.
void MonitorNode::DrainStatus() {
  const int64_t now = service::SystemNowNs();
  status_->Drain([&](const msg::ProcessStatus& m) {
    ++statuses_;
    status_csv_ << now << ',' << m.stamp_ns << ',' << m.process.View() << ',' << m.pid << ','
                << m.seq << ',' << FormatDouble(m.uptime_s) << ',' << int(m.exiting) << ','
                << m.exit_code << ',' << m.published << ',' << m.publish_failed << ',' << m.received
                << ',' << m.dropped << ',' << m.sample_lost << ',' << m.unmatched << ','
                << m.listener_errors << ',' << m.events_dropped << ',' << m.inputs << ','
                << m.outputs << ',' << m.invalid << ',' << m.failures << '\n';
    const std::string key = m.process.Str() + " " + std::to_string(m.pid);
    const auto it = last_status_.find(key);
    const auto losses = [](const msg::ProcessStatus& x) {
      return x.publish_failed + x.dropped + x.sample_lost + x.listener_errors + x.events_dropped;
    };
    if (losses(m) > 0 && (it == last_status_.end() || losses(it->second) != losses(m)))
      spdlog::warn(
          "monitor: {} (pid {}) reports publish failed {}, dropped {}, lost on the wire {}, "
          "listener errors {}, events dropped {}",
          m.process.View(), m.pid, m.publish_failed, m.dropped, m.sample_lost, m.listener_errors,
          m.events_dropped);
    if (m.exiting && m.exit_code != 0)
      spdlog::warn("monitor: {} (pid {}) exited with code {}", m.process.View(), m.pid,
                   m.exit_code);
    last_status_[key] = m;
  });
  status_csv_.flush();
}

bool MonitorNode::Drain() {
  const int64_t now = service::SystemNowNs();
  auto stamps = [now](std::ofstream& out, const auto& m) {
    out << m.stamp_ns << ',' << m.source_stamp_ns << ',' << now;
  };
  bool any = false;
  posture_->Drain([&](const msg::ArmPosture& m) {
    any = true;
    ++counts_.posture;
    stamps(posture_csv_, m);
    for (double q : m.q) posture_csv_ << ',' << FormatDouble(q);
    posture_csv_ << ',' << FormatDouble(m.alpha);
    WriteArray(posture_csv_, m.wrist);
    posture_csv_ << ',' << m.flags << ',' << int(m.valid) << '\n';
  });
  coactivation_->Drain([&](const msg::Coactivation& m) {
    any = true;
    ++counts_.coactivation;
    stamps(coactivation_csv_, m);
    coactivation_csv_ << ',' << FormatDouble(m.p) << ',' << FormatDouble(m.coc) << ','
                      << FormatDouble(m.envelope_biceps) << ',' << FormatDouble(m.envelope_triceps)
                      << ',' << int(m.level) << ',' << int(m.valid) << '\n';
    if (m.valid) stats_["p"].Add(m.p);
  });
  stiffness_->Drain([&](const msg::ArmStiffness& m) {
    any = true;
    ++counts_.stiffness;
    stamps(stiffness_csv_, m);
    WriteArray(stiffness_csv_, m.k);
    stiffness_csv_ << ',' << FormatDouble(m.c) << ',' << FormatDouble(m.p) << ','
                   << FormatDouble(m.manipulability) << ',' << int(m.method) << ',' << int(m.valid)
                   << ',' << int(m.degraded) << '\n';
    if (m.valid) {
      ++counts_.stiffness_valid;
      stats_["kxx"].Add(m.k[0]);
      stats_["kyy"].Add(m.k[4]);
      stats_["kzz"].Add(m.k[8]);
      stats_["kxy"].Add(m.k[1]);
      stats_["c"].Add(m.c);
    }
  });
  impedance_->Drain([&](const msg::ArmImpedance& m) {
    any = true;
    ++counts_.impedance;
    stamps(impedance_csv_, m);
    WriteArray(impedance_csv_, m.m);
    WriteArray(impedance_csv_, m.d);
    WriteArray(impedance_csv_, m.k);
    impedance_csv_ << ',' << int(m.level) << ',' << int(m.extrapolated) << ',' << int(m.valid)
                   << '\n';
    if (m.valid) stats_["D_H trace"].Add(m.d[0] + m.d[4] + m.d[8]);
  });
  admittance_->Drain([&](const msg::AdmittanceCommand& m) {
    any = true;
    ++counts_.admittance;
    stamps(admittance_csv_, m);
    WriteArray(admittance_csv_, m.m_d);
    WriteArray(admittance_csv_, m.d_d);
    admittance_csv_ << ',' << int(m.mode) << ',' << FormatDouble(m.stability_margin) << ','
                    << FormatDouble(m.passivity_margin) << '\n';
    const std::string reason(m.reason.View());
    if (reason != last_reason_ || m.mode != last_mode_) {
      reasons_csv_ << m.stamp_ns << ' ' << int(m.mode) << ' ' << reason << '\n';
      last_reason_ = reason;
      last_mode_ = m.mode;
    }
    if (m.mode == static_cast<uint8_t>(msg::AdmittanceMode::kFallback))
      ++counts_.admittance_fallback;
    stats_["D_d xx"].Add(m.d_d[0]);
    stats_["D_d yy"].Add(m.d_d[4]);
    stats_["M_d xx"].Add(m.m_d[0]);
  });
  if (any)  // files grow as samples arrive (a script can watch them; nothing waits in a buffer)
    for (auto* out : {&posture_csv_, &coactivation_csv_, &stiffness_csv_, &impedance_csv_,
                      &admittance_csv_, &reasons_csv_})
      out->flush();
  return any;
}

// Transport events: every one written to events.csv and counted by kind; the ones that mean
// lost or unmatched data are also logged as warnings.
void MonitorNode::RecordEvent(const dds::StatusEvent& e) {
  const char* kind = dds::ToString(e.kind);
  ++event_counts_[kind];
  events_csv_ << e.steady_ns << ',' << kind << ',' << e.topic.View() << ',' << e.total_count << ','
              << e.current_count << '\n';
  if (e.kind == dds::StatusKind::kSampleLost || e.kind == dds::StatusKind::kQueueOverflow ||
      e.kind == dds::StatusKind::kIncompatibleQos ||
      (e.kind == dds::StatusKind::kUnmatched && e.current_count == 0))
    spdlog::warn("monitor: {} on {} (total {}, now {})", kind, e.topic.View(), e.total_count,
                 e.current_count);
}

void MonitorNode::Finish() {
  Drain();
  DrainStatus();
  for (auto* out : {&posture_csv_, &coactivation_csv_, &stiffness_csv_, &impedance_csv_,
                    &admittance_csv_, &reasons_csv_, &events_csv_, &status_csv_})
    out->flush();
  std::ofstream summary(output_dir_ + "/summary.yaml");
  summary << "counts:\n  posture: " << counts_.posture
          << "\n  coactivation: " << counts_.coactivation << "\n  stiffness: " << counts_.stiffness
          << "\n  stiffness_valid: " << counts_.stiffness_valid
          << "\n  impedance: " << counts_.impedance << "\n  admittance: " << counts_.admittance
          << "\n  admittance_fallback: " << counts_.admittance_fallback << "\n";
  summary << "events:\n";
  for (const auto& [kind, n] : event_counts_) summary << "  " << kind << ": " << n << "\n";
  summary << "status:\n  messages: " << statuses_ << "\n  processes: " << last_status_.size()
          << "\n";
}

Monitor::Monitor(const MonitorOptions& options, dds::Transport& transport,
                 const service::ServiceContext& context)
    : options_(options),
      transport_(transport),
      node_counts_(&context.node_counts()),
      domain_(context.MakeDdsConfig().domain_id) {
  if (options_.cells.empty()) {
    nodes_.push_back(
        std::make_unique<MonitorNode>(options_.output_dir, transport, context, std::nullopt));
    return;
  }
  ::mkdir(options_.output_dir.c_str(), 0755);
  for (const auto& cell : options_.cells)
    nodes_.push_back(
        std::make_unique<MonitorNode>(options_.output_dir + "/" + cell, transport, context, cell));
}

uint64_t Monitor::Total() const {
  uint64_t total = 0;
  for (const auto& n : nodes_) total += n->total();
  return total;
}

bool Monitor::DrainAll() {
  bool any = false;
  for (auto& n : nodes_) any = n->Drain() || any;
  if (any) {
    const uint64_t total = Total();
    node_counts_->Set(total, total, 0, 0);  // rows written = samples taken (status topic)
    last_arrival_ns_ = service::SteadyNowNs();
  }
  return any;
}

// One transport, one event queue: each event goes to the node of its topic's cell.
void Monitor::DrainEvents() {
  dds::StatusEvent e;
  while (transport_.events().TryPop(&e)) {
    MonitorNode* target = nodes_.front().get();
    if (nodes_.size() > 1) {
      const std::string cell = msg::CellOfTopic(e.topic.View());
      for (auto& n : nodes_)
        if (n->cell() == cell) target = n.get();
    }
    target->RecordEvent(e);
  }
}

bool Monitor::CountsReached() const {
  if (!options_.until_stiffness && !options_.until_admittance) return false;
  for (const auto& n : nodes_) {
    if (options_.until_stiffness && n->counts().stiffness < options_.until_stiffness) return false;
    if (options_.until_admittance && n->counts().admittance < options_.until_admittance)
      return false;
  }
  return true;
}

int Monitor::Run(service::ShutdownFlag shutdown) {
  // The first report says the monitor is set up: --ready-file (services/common) is written once
  // every topic then has a matched writer (start the replay after it: nothing is missed).
  node_counts_->Set(0, 0, 0, 0);
  const int64_t start = service::SteadyNowNs();
  while (!shutdown.requested()) {
    transport_.activity().WaitFor(std::chrono::milliseconds(20));
    DrainAll();
    DrainEvents();
    for (auto& n : nodes_) n->DrainStatus();
    const int64_t now = service::SteadyNowNs();
    if (options_.duration_s > 0 && now - start > static_cast<int64_t>(options_.duration_s * 1e9))
      break;
    if (options_.idle_timeout_s > 0 && last_arrival_ns_ > 0 &&
        now - last_arrival_ns_ > static_cast<int64_t>(options_.idle_timeout_s * 1e9))
      break;
    if (CountsReached()) break;
  }
  DrainEvents();
  for (auto& n : nodes_) n->Finish();
  const uint64_t total = Total();
  node_counts_->Set(total, total, 0, 0);  // rows written = samples taken
  int code = 0;
  for (const auto& n : nodes_) {
    const std::string where = n->cell().empty() ? "" : " of cell " + n->cell();
    if (n->total() == 0) {
      spdlog::error(
          "monitor: received nothing on any topic{} (no publisher on domain {}? a transport "
          "mismatch, e.g. the pipeline on --transport udp and the monitor on shared memory?)",
          where, domain_);
      code = 1;
      continue;
    }
    const TopicCounts& c = n->counts();
    if ((options_.until_stiffness && c.stiffness < options_.until_stiffness) ||
        (options_.until_admittance && c.admittance < options_.until_admittance)) {
      spdlog::error(
          "monitor: stopped before the requested count{} (stiffness {} of {}, admittance "
          "{} of {})",
          where, c.stiffness, options_.until_stiffness, c.admittance, options_.until_admittance);
      code = 1;
    }
  }
  return code;
}

std::string Monitor::Summary() const {
  if (options_.cells.empty()) return nodes_.front()->Summary();
  std::string s;
  for (const auto& n : nodes_)
    s += "cell " + n->cell() + " (" + n->output_dir() + ")\n" + n->Summary();
  return s;
}

std::string MonitorNode::Summary() const {
  std::ostringstream s;
  s << "received: posture " << counts_.posture << ", coactivation " << counts_.coactivation
    << ", stiffness " << counts_.stiffness << " (" << counts_.stiffness_valid << " valid)"
    << ", impedance " << counts_.impedance << ", admittance " << counts_.admittance << " ("
    << counts_.admittance_fallback << " fallback)\n";
  for (const auto& [name, st] : stats_) {
    if (!st.n) continue;
    char line[160];
    std::snprintf(line, sizeof line, "  %-10s min %10.2f  mean %10.2f  max %10.2f  (n = %llu)\n",
                  name.c_str(), st.min, st.sum / static_cast<double>(st.n), st.max,
                  static_cast<unsigned long long>(st.n));
    s << line;
  }
  s << "  (stiffness N/m, damping N s/m, inertia kg, p index)\n";
  s << "  status: " << statuses_ << " messages from " << last_status_.size() << " processes\n";
  if (!event_counts_.empty()) {
    s << "  transport events:";
    for (const auto& [kind, n] : event_counts_) s << ' ' << kind << ' ' << n;
    s << "\n";
  }
  return s.str();
}

}  // namespace tonus::monitor
