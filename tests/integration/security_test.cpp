// DDS Security with real processes (docs/security.md): the pipeline secured with `tonus-security
// init` files delivers its estimates to a secured monitor, while three intruders on the same
// (leased) domain get nothing through: a participant without credentials, one whose identity
// and permissions come from another deployment's CAs, and one with a valid `observer` identity,
// which may read estimates but neither publish admittance commands nor read EMG. Checked on
// what arrives (counts, matched readers, the values the monitor recorded), not on log lines.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <thread>

#include "dds/fastdds_transport.hpp"
#include "messages/topics.hpp"
#include "pipeline_fixture.hpp"

namespace tonus::testing {
namespace {

constexpr double kIntruderDamping = 12345.0;  // N s/m: no real command has it

std::string SecurityTool() {
  return std::string(TONUS_SOURCE_DIR) + "/deploy/security/tonus-security";
}

void Init(const std::string& dir) {
  const std::string cmd = SecurityTool() + " init " + dir + " --days 2 >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

dds::DdsConfig Peer(int domain, const std::string& name, const std::string& secure_dir,
                    const std::string& role) {
  dds::DdsConfig c;
  c.domain_id = domain;
  c.profiles_xml = std::string(TONUS_SOURCE_DIR) + "/deploy/qos/tonus_profiles.xml";
  c.participant_name = name;
  c.participant_profile = "tonus_participant_udp_localhost";
  c.security_dir = secure_dir;
  c.security_role = role;
  MakeLossless(&c);  // like every participant of a lossless run (docs/dds.md)
  return c;
}

// A participant that listens to EMG, impedance and admittance commands and injects commands.
struct Intruder {
  std::unique_ptr<dds::Transport> transport;
  std::unique_ptr<dds::Subscriber<msg::EmgSample>> emg;
  std::unique_ptr<dds::Subscriber<msg::ArmImpedance>> impedance;
  std::unique_ptr<dds::Subscriber<msg::AdmittanceCommand>> admittance;
  std::unique_ptr<dds::Publisher<msg::AdmittanceCommand>> command;
  std::size_t got_emg = 0, got_impedance = 0, got_admittance = 0;
  int max_command_readers = 0;
  int own_readers = 0;

  // Endpoints its own permissions refuse (a valid identity of another deployment may only have
  // some) stay null: the others are what is tested.
  // own_readers: readers of its own deployment that may match its command writer (its own
  // admittance reader, a colleague's). Endpoints on the lossless profiles, like the pipeline's
  // (the live profiles do not match lossless endpoints: a count of 0 would prove nothing).
  Intruder(const dds::DdsConfig& config, int own)
      : transport(std::make_unique<dds::FastDdsTransport>(config)), own_readers(own) {
    dds::EndpointOptions o;
    o.profile = dds::kProfileReplayLossless;
    o.queue_capacity = 100000;
    Try([&] { emg = transport->CreateSubscriber<msg::EmgSample>(o); });
    Try([&] { impedance = transport->CreateSubscriber<msg::ArmImpedance>(o); });
    Try([&] { admittance = transport->CreateSubscriber<msg::AdmittanceCommand>(o); });
    Try([&] { command = transport->CreatePublisher<msg::AdmittanceCommand>(o); });
  }
  template <class F>
  static void Try(F f) {
    try {
      f();
    } catch (const std::runtime_error&) {
    }
  }
  void Tick(int64_t stamp_ns) {
    msg::AdmittanceCommand c;
    c.stamp_ns = c.source_stamp_ns = stamp_ns;
    c.m_d = {10, 0, 0, 0, 10, 0, 0, 0, 10};
    c.d_d = {kIntruderDamping, 0, 0, 0, kIntruderDamping, 0, 0, 0, kIntruderDamping};
    c.m_d_robot = c.m_d;
    c.d_d_robot = c.d_d;
    if (command) {
      command->Publish(c);
      max_command_readers = std::max(max_command_readers, command->matched());
    }
    if (emg) emg->Drain([&](const msg::EmgSample&) { ++got_emg; });
    if (impedance) impedance->Drain([&](const msg::ArmImpedance&) { ++got_impedance; });
    if (admittance)  // the pipeline's commands, not its own deployment's
      admittance->Drain([&](const msg::AdmittanceCommand& m) {
        if (m.d_d[0] != kIntruderDamping) ++got_admittance;
      });
  }
};

// DIR/expired/retuner: our retuner's files with its key certified by our identity CA until
// yesterday (openssl x509 -days -1), i.e. an expired certificate.
void MakeExpired(const std::string& keys) {
  const std::string ours = keys + "/ours", out = keys + "/expired/retuner";
  const std::string cmd =
      "mkdir -p " + out + " && cp " + ours + "/retuner/* " + out + " && openssl req -new -key " +
      out + "/key.pem -subj /O=Tonus/CN=tonus-retuner" + " 2>/dev/null | openssl x509 -req -CA " +
      ours + "/identity_ca.pem -CAkey " + ours + "/identity_ca.key.pem -days -1 -out " + out +
      "/cert.pem 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string check =
      SecurityTool() + " check " + keys + "/expired > " + keys +
      "/check.txt 2>&1; test $? -ne 0 && grep -q 'retuner/cert.pem .*EXPIRED' " + keys +
      "/check.txt";
  EXPECT_EQ(std::system(check.c_str()), 0)
      << "check must report the expired certificate: " << launch::ReadFile(keys + "/check.txt");
  const std::string good = SecurityTool() + " check " + ours + " >/dev/null 2>&1";
  EXPECT_EQ(std::system(good.c_str()), 0) << good;
}

TEST(Security, SecuredChainDeliversAndRefusesIntruders) {
  const std::string keys = launch::MakeTempDir("security_keys");
  Init(keys + "/ours");
  Init(keys + "/theirs");  // another deployment: other identity and permissions CAs
  if (HasFatalFailure()) return;
  MakeExpired(keys);
  if (HasFatalFailure()) return;

  PipelineOptions options;
  options.secure_dir = keys + "/ours";
  // UDP on loopback: secured over shared memory, Fast DDS 2.9.1 matched endpoints unreliably in
  // our runs (a reader that never matched; a monitor not ready in 90 s; docs/security.md).
  options.participant_profile = "tonus_participant_udp_localhost";
  PipelineRun run("security", options);

  // The observer: a valid identity with read-only permissions (estimates and commands).
  dds::FastDdsTransport observer(Peer(run.domain(), "observer", keys + "/ours", "observer"));
  EXPECT_THROW(observer.CreatePublisher<msg::AdmittanceCommand>(), std::runtime_error)
      << "the observer role may not publish admittance commands";
  EXPECT_THROW(observer.CreateSubscriber<msg::EmgSample>(), std::runtime_error)
      << "the observer role may not read EMG";
  dds::EndpointOptions deep;  // lossless, like the pipeline's endpoints
  deep.profile = dds::kProfileReplayLossless;
  deep.queue_capacity = 100000;
  auto observed = observer.CreateSubscriber<msg::ArmImpedance>(deep);

  Intruder plain(Peer(run.domain(), "plain", "", ""), 1);
  // Another deployment's identities: its recorder (reads every topic) and its retuner.
  Intruder foreign(Peer(run.domain(), "foreign_record", keys + "/theirs", "record"), 0);
  Intruder foreign_writer(Peer(run.domain(), "foreign_retuner", keys + "/theirs", "retuner"), 1);
  ASSERT_TRUE(plain.emg && plain.command && foreign.emg && foreign_writer.command);
  // An expired certificate: Fast DDS may refuse the participant itself, or it joins and is
  // never authenticated by the others; either way nothing may get through.
  std::unique_ptr<Intruder> expired;
  try {
    expired =
        std::make_unique<Intruder>(Peer(run.domain(), "expired", keys + "/expired", "retuner"), 0);
  } catch (const std::runtime_error& e) {
    RecordProperty("expired_refused_at_creation", e.what());
  }

  std::atomic<bool> stop{false};
  std::size_t observed_impedance = 0;
  std::thread injector([&] {
    int64_t t = 1;
    while (!stop.load()) {
      plain.Tick(t);
      foreign.Tick(t);
      foreign_writer.Tick(t);
      if (expired) expired->Tick(t);
      observed->Drain([&](const msg::ArmImpedance&) { ++observed_impedance; });
      ++t;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  const int replay = run.Replay({"--end", "8"});
  const int monitor = run.StopSubscribers();
  stop = true;
  injector.join();
  observed->Drain([&](const msg::ArmImpedance&) { ++observed_impedance; });
  ASSERT_EQ(replay, 0) << run.Logs();
  ASSERT_EQ(monitor, 0) << run.Logs();

  const std::vector<std::string> bad = run.Finish();
  EXPECT_TRUE(bad.empty()) << ::testing::PrintToString(bad) << "\n" << run.Logs();
  // Every service's last status (sent on exit) is in now.
  // The secured chain delivered: the monitor holds what each service says it published.
  std::map<std::string, uint64_t> published;
  for (const auto& s : run.Statuses(true)) published[s.process.Str()] = s.published;
  const std::vector<std::pair<std::string, std::string>> csv_of = {
      {"posture", "posture"}, {"stiffness", "stiffness"}, {"impedance", "damping"}};
  for (const auto& [csv, service] : csv_of) {
    const core::CsvTable t = core::ReadCsv(run.MonitorCsv(csv));
    EXPECT_GT(t.rows.size(), 0u) << csv << "\n" << run.Logs();
    ASSERT_TRUE(published.count(service)) << service << " sent no last status";
    // Lossless run: every sample published (the status topic is not counted) arrived.
    EXPECT_EQ(t.rows.size(), published[service]) << csv;
  }
  EXPECT_GT(observed_impedance, 0u) << "the observer may read estimates";

  // Nothing reached or left the intruders.
  for (const Intruder* who : {&plain, &foreign, &foreign_writer, expired.get()}) {
    if (who == nullptr) continue;
    EXPECT_EQ(who->got_emg, 0u);
    EXPECT_EQ(who->got_impedance, 0u);
    EXPECT_EQ(who->got_admittance, 0u);
    EXPECT_LE(who->max_command_readers, who->own_readers)
        << "an intruder's command writer matched a reader of the pipeline";
  }
  const core::CsvTable a = core::ReadCsv(run.MonitorCsv("admittance"));
  EXPECT_GT(a.rows.size(), 0u);
  for (const auto& row : a.rows)
    for (const double v : row) ASSERT_NE(v, kIntruderDamping) << "an injected command arrived";

  if (!HasFailure()) launch::RemoveTree(keys);
}

}  // namespace
}  // namespace tonus::testing
